"""Backstepping maneuvering law: derivation, closed loop and Lyapunov decrease (ch. 8.2)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from autovoyage.control import BacksteppingGains
from autovoyage.pathgen import generate_path
from autovoyage.sim.tracking import TrackingConfig, simulate_tracking
from autovoyage.symbolic import backstepping as bs

ALPHA1_DOT = bs.alpha1_derivative()
CLOSED_LOOP = bs.closed_loop_check()
LYAPUNOV = bs.lyapunov()
THESIS = BacksteppingGains()
CURVED = np.array([[0, 0], [4, 1], [7, 4], [8, 8], [7, 12]], float)


def _point(seed):
    rng = np.random.default_rng(seed)
    eta = rng.normal(size=3) * [5, 5, 2]
    nu = rng.normal(size=3) * [0.2, 0.1, 0.05]
    path = [rng.normal(size=3) * 5, rng.normal(size=3) * 3, rng.normal(size=3) * 3,
            rng.uniform(0, 0.2), rng.normal() * 0.01, rng.normal() * 0.1]  # fmt: skip
    return eta, nu, path, rng


@given(seed=st.integers(0, 2**32 - 1), kappa1=st.floats(0.0, 2.0), mu=st.floats(0.0, 1.0))
def test_sigma1_and_alpha1_s_equal_the_chain_rule_derivative(seed, kappa1, mu):
    eta, nu, path, rng = _point(seed)
    k1 = rng.uniform(0.01, 1.0, 3)
    out = [np.array(v).ravel() for v in ALPHA1_DOT(eta, nu, *path, k1, kappa1, mu)]
    scale = 1.0 + np.max(np.abs(out[2]))
    np.testing.assert_allclose(out[0], out[2], atol=1e-12 * scale)  # eq. 8.28
    np.testing.assert_allclose(out[1], out[3], atol=1e-12 * (1.0 + np.max(np.abs(out[3]))))


def _closed_loop(seed, kappa1, gains=THESIS):
    eta, nu, path, rng = _point(seed)
    b = rng.normal(size=3)
    out = CLOSED_LOOP(eta, nu, *path, b, gains.K1, gains.K2, kappa1, gains.mu)
    return [np.array(v).ravel() for v in out]


@given(seed=st.integers(0, 2**32 - 1), kappa1=st.floats(0.0, 2.0))
def test_closed_loop_z2_dynamics_are_eq_8_39_identically(seed, kappa1):
    residual = _closed_loop(seed, kappa1)[0]  # M z2' + (D + K2) z2 with the exact bias
    assert np.max(np.abs(residual)) < 1e-9


@given(seed=st.integers(0, 2**32 - 1), kappa1=st.floats(0.01, 2.0))
def test_v2_dot_is_below_the_bound_8_35_for_kappa1_positive(seed, kappa1):
    _, v2_dot, bound, _ = _closed_loop(seed, kappa1)
    assert v2_dot[0] <= bound[0] + 1e-9 * (1 + abs(bound[0]))


@given(seed=st.integers(0, 2**32 - 1))
def test_kappa1_zero_v2_decreases_by_the_quadratic_bound(seed):
    # With kappa1 = 0 the bound 8.35 is undefined (1/(4 kappa1)). Without Young's inequality,
    # V2' <= -[z1; z2]' Q [z1; z2], Q = [[K1, -I/2], [-I/2, sym(D) + K2]], positive definite
    # for the thesis' gains: V2 decreases strictly, so the cascade 8.38-8.39 is stable.
    assert bs.kappa0_margin(np.array(THESIS.K1), np.array(THESIS.K2)) > 0.02
    _, v2_dot, _, bound0 = _closed_loop(seed, 0.0)
    assert v2_dot[0] <= bound0[0] + 1e-9 * (1 + abs(bound0[0]))


@pytest.fixture(scope="module")
def design_run():
    path = generate_path(CURVED, lam=1.0, heading=0.2)
    cfg = TrackingConfig(duration=120.0, dt=0.05)  # exact state and bias, design plant
    return simulate_tracking(path, [0.3, -0.3, 0.4, 0.0, 0.0, 0.0], cfg)


def test_errors_converge_and_s_dot_converges_to_v_s_on_a_curved_path(design_run):
    r = design_run
    z1, z2 = np.linalg.norm(r.z1, axis=0), np.linalg.norm(r.z2, axis=0)
    assert z1[-1] < 0.05 * z1[0] and z2[-1] < 0.05 * max(z2[0], 1e-3)
    assert abs(r.s_dot[-1] - r.v_s[-1]) < 1e-4  # dynamic task, eq. 3.17
    assert r.s[-1] > 1.5  # it really moved along the curved path


def test_v2_is_non_increasing_along_the_trajectory(design_run):
    r = design_run
    V2 = np.array([float(LYAPUNOV(r.z1[:, k], r.z2[:, k])[1]) for k in range(r.t.size)])
    assert np.max(np.diff(V2)) <= 1e-10 * V2[0]
    assert V2[-1] < 0.01 * V2[0]


def test_gains_round_trip_through_toml(tmp_path):
    from autovoyage.control import PIDGains, read_gains, write_gains

    g = BacksteppingGains(K1=(0.1, 0.1, 0.05), kappa1=0.5)
    write_gains(tmp_path / "gains.toml", g, PIDGains())
    assert BacksteppingGains.from_toml(tmp_path / "gains.toml") == g
    assert read_gains(tmp_path / "gains.toml", PIDGains) == PIDGains()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"K1": (0.1, -0.1, 0.1)}, r"gain `K1` must be positive definite"),
        ({"K2": (1.0, 2.0)}, r"gain `K2` must be 3 finite numbers"),
        ({"mu": -1.0}, r"gain `mu` must be >= 0"),
    ],
)
def test_bad_gains_raise_input_error(kwargs, match):
    from autovoyage import InputError

    with pytest.raises(InputError, match=match):
        BacksteppingGains(**kwargs)


def test_unknown_gain_key_in_toml_is_named(tmp_path):
    from autovoyage import InputError

    (tmp_path / "g.toml").write_text("[backstepping]\nK3 = [1, 2, 3]\n")
    with pytest.raises(InputError, match=r"unknown key\(s\) \['K3'\] in \[backstepping\]"):
        BacksteppingGains.from_toml(tmp_path / "g.toml")
