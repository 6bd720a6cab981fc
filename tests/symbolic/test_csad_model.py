"""Behaviour of the symbolic CSAD models (evaluated through CasADi, no generated C)."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import brentq

from autovoyage import CSADParameters
from autovoyage.symbolic import csad
from autovoyage.vessel import Damping


def _rollout(x0, U, v_c, dt):
    X = np.array(csad.rollout(steps=U.shape[1])(x0, U, v_c, dt))
    return np.column_stack([x0, X])


def _ned_velocity(x):
    psi, u, v = x[2], x[3], x[4]
    return np.array([np.cos(psi) * u - np.sin(psi) * v, np.sin(psi) * u + np.cos(psi) * v])


def test_full_surge_force_settles_at_speed_where_damping_balances_thrust():
    # 9 N = six azimuths at 1.5 N, all ahead: a pure surge force with no yaw moment.
    d = CSADParameters().damping
    u_ss = brentq(lambda u: -d.X_u * u - d.X_uuu * u**3 - 9.0, 0.0, 5.0)
    U = np.zeros((12, 3000))
    U[:6] = 1.5
    X = _rollout(np.zeros(6), U, [0.0, 0.0], 0.1)
    assert X[3, -1] == pytest.approx(u_ss, rel=1e-6)
    np.testing.assert_allclose(X[[1, 2, 4, 5], -1], 0.0, atol=1e-12)
    # Plausible at model scale: about 0.93 m/s, 8.8 m/s (17 kn) at full scale (Froude, 1:90).
    assert 0.5 < u_ss < 1.2


@pytest.mark.parametrize("psi", [0.0, 0.7, -2.5])
def test_hull_moving_with_current_is_an_equilibrium(psi):
    v_c = np.array([0.01, 0.05])
    R = np.array([[np.cos(psi), np.sin(psi)], [-np.sin(psi), np.cos(psi)]])  # R(psi)^T
    nu = np.r_[R @ v_c, 0.0]
    eta_dot, nu_dot = csad.maneuvering_rhs()([1.0, 2.0, psi], nu, np.zeros(6), np.zeros(6), v_c)
    np.testing.assert_allclose(np.array(nu_dot).ravel(), 0.0, atol=1e-15)
    np.testing.assert_allclose(np.array(eta_dot).ravel()[:2], v_c, atol=1e-15)


def test_beam_current_without_thrust_drifts_hull_at_current_speed():
    # From rest in an abeam current of 0.05 m/s the hull's velocity relative to the water
    # decays monotonically, and over the last 2000 s of a 3000 s drift its mean NED velocity
    # equals the current to 5 %. The decay is slow because the identified yaw damping is
    # weak and the hull keeps yawing (README, "Model notes"); the exact steady state is the
    # equilibrium tested above.
    v_c = np.array([0.0, 0.05])
    dt, n = 0.2, 15000
    X = _rollout(np.zeros(6), np.zeros((12, n)), v_c, dt)
    k0 = 5000
    mean_velocity = (X[:2, -1] - X[:2, k0]) / ((n - k0) * dt)
    np.testing.assert_allclose(mean_velocity, v_c, atol=0.05 * 0.05)
    samples = range(1000, n + 1, 1000)
    relative_speed = [np.linalg.norm(_ned_velocity(X[:, k]) - v_c) for k in samples]
    assert np.all(np.diff(relative_speed) < 0), relative_speed
    assert relative_speed[-1] < 0.05 * 0.05


def test_rk4_converges_at_fourth_order():
    # A turning manoeuvre in a current; errors against a step 16x finer.
    T, v_c = 20.0, np.array([0.02, -0.01])
    x0 = np.array([0.0, 0.0, 0.3, 0.2, 0.05, 0.02])

    def final_state(dt):
        n = int(round(T / dt))
        U = np.zeros((12, n))
        U[:6] = 1.0
        U[6:9], U[9:12] = 0.8, -0.8
        return _rollout(x0, U, v_c, dt)[:, -1]

    reference = final_state(0.0125)
    e1 = np.linalg.norm(final_state(0.4) - reference)
    e2 = np.linalg.norm(final_state(0.2) - reference)
    assert 13.0 < e1 / e2 < 19.0, f"halving dt shrank the error {e1 / e2:.1f} times"


def test_design_model_is_eq_3_6_and_3_7():
    p = CSADParameters()
    rng = np.random.default_rng(3)
    eta, nu, tau, b = rng.normal(size=(4, 3))
    eta_dot, nu_dot = csad.design_model()(eta, nu, tau, b)
    c, s = np.cos(eta[2]), np.sin(eta[2])
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    np.testing.assert_allclose(np.array(eta_dot).ravel(), R @ nu, rtol=1e-14)
    expected = np.linalg.solve(p.M(), tau + R.T @ b - p.D() @ nu)
    np.testing.assert_allclose(np.array(nu_dot).ravel(), expected, rtol=1e-12)


def test_thrust_force_matches_configuration_matrix():
    p = CSADParameters()
    rng = np.random.default_rng(4)
    thrust, alpha = rng.uniform(-1.5, 1.5, 6), rng.uniform(-np.pi, np.pi, 6)
    tau = np.array(csad.thrust_force()(thrust, alpha)).ravel()
    np.testing.assert_allclose(tau, p.thrusters.configuration(alpha) @ thrust, rtol=1e-13)


@pytest.mark.parametrize("sym", [ca.SX, ca.MX])
def test_builders_accept_sx_and_mx(sym):
    f = csad.maneuvering_rhs(sym=sym)
    g = csad.maneuvering_rhs()
    args = ([1.0, 2.0, 0.3], [0.1, 0.02, 0.01], np.ones(6) * 0.5, np.ones(6) * 0.2, [0.01, 0.0])
    for a, b in zip(f(*args), g(*args), strict=True):
        np.testing.assert_allclose(np.array(a), np.array(b), rtol=1e-14)


def test_rollout_rejects_zero_steps():
    with pytest.raises(ValueError, match="`steps` must be at least 1"):
        csad.rollout(steps=0)


def _power_dissipated(damping):
    from dataclasses import replace

    p = replace(CSADParameters(), damping=damping)
    nu = ca.SX.sym("nu", 3)
    return ca.Function("P", [nu], [ca.dot(nu, csad._damping_force(p, nu))])


@given(u=st.floats(-1.0, 1.0), v=st.floats(-1.0, 1.0), r=st.floats(-5.0, 5.0))
def test_default_damping_is_dissipative(u, v, r):
    # nu^T D(nu) nu >= 0: the damping never feeds energy into the hull.
    assert float(_power_dissipated(Damping())([u, v, r])) >= 0.0


def test_full_brorby_set_is_not_dissipative():
    # Why the five CyberShip II terms are not in the default (see `Damping`).
    assert float(_power_dissipated(Damping.brorby_2022())([0.0, -0.33, 3.0])) < -12.0


def test_kinetic_energy_never_grows_without_thrust_or_current():
    # C_RB and C_A are skew-symmetric and D(nu) dissipative, so 1/2 nu^T M nu decreases.
    M = CSADParameters().M()
    x0 = np.array([0.0, 0.0, 0.0, 0.4, -0.3, 1.5])
    X = _rollout(x0, np.zeros((12, 2000)), [0.0, 0.0], 0.05)
    energy = 0.5 * np.einsum("in,ij,jn->n", X[3:], M, X[3:])
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    assert energy[-1] < 0.9 * energy[0]  # slowly: yaw carries most of it, weakly damped


@given(a=st.floats(-1e3, 1e3, allow_nan=False))
def test_wrap_angle_equals_atan2_of_sine_and_cosine(a):
    w = float(csad.wrap_angle(ca.DM(a)))
    assert -np.pi < w <= np.pi
    ref = np.arctan2(np.sin(a), np.cos(a))
    # the same angle (mod 2 pi) to rounding of a; at the ends of the range the two may pick
    # -pi and pi, which are the same angle
    diff = abs(np.angle(np.exp(1j * (w - ref))))
    assert diff <= 4e-16 * (1 + abs(a)) * 8
