"""Passive observer with bias estimation and dead reckoning; PID tracking (ch. 8.1, 8.4)."""

import numpy as np
import pytest

from autovoyage.control import ObserverGains, PIDGains
from autovoyage.pathgen import generate_path
from autovoyage.sim.tracking import TrackingConfig, simulate_tracking
from autovoyage.symbolic import observer

TURN = np.array([[0, 0], [4, 0], [8, 0], [10, 3], [10, 7], [10, 11]], float)
EARLY_TURN = np.array([[0, 0], [3, 0], [5, 2], [5, 6], [5, 10], [5, 14]], float)


@pytest.fixture(scope="module")
def path():
    return generate_path(TURN, lam=1.0, lam_rule="fixed", heading=0.0)


def test_bias_estimate_converges_to_the_constant_load(path):
    # On the straight first leg the estimate settles to the load within 1 % (the 1/T leak
    # of eq. 8.2 keeps it 0.7 % short); in the turn that follows, the yaw estimate moves
    # while the hull accelerates in yaw, and settles again after it.
    b = np.array([0.3, -0.2, 0.02])  # N, N, N m in NED: a current load on the design model
    cfg = TrackingConfig(duration=60.0, observer=ObserverGains(), bias=tuple(b))
    r = simulate_tracking(path, [0.2, -0.2, 0.1, 0, 0, 0], cfg)
    np.testing.assert_allclose(r.b_hat[:, -1], b, rtol=0.01)
    cross = np.linalg.norm(r.z1[:2], axis=0)
    assert cross[-1] < 0.2 * cross[0]  # converging at K1's rate (0.05 1/s) despite the load


@pytest.fixture(scope="module")
def current_runs():
    """Nonlinear plant, current [0.01, 0.01] m/s, allocation: without and with a dropout."""
    path = generate_path(EARLY_TURN, lam=1.0, lam_rule="fixed", heading=0.0)
    base = dict(duration=140.0, observer=ObserverGains(), plant="maneuvering",
                current=(0.01, 0.01))  # fmt: skip
    clean = simulate_tracking(path, np.zeros(6), TrackingConfig(**base))
    k = int(np.argmax(np.abs(np.diff(clean.eta_d[2]))))  # fastest turn of the path point
    t_turn = clean.t[k]
    drop = simulate_tracking(
        path, np.zeros(6), TrackingConfig(**base, dropouts=((t_turn - 5.0, t_turn + 5.0),))
    )
    return clean, drop, t_turn


def test_path_error_stays_small_with_current_and_observer(current_runs):
    clean, _, _ = current_runs
    # Measured: 0.004 m on the straight leg; 0.21 m and 0.30 rad in and after the turns,
    # where yaw is weakly damped and K1's yaw gain (0.035 1/s) is slow, as the thesis found.
    cross = np.linalg.norm(clean.z1[:2], axis=0)
    straight = (clean.t > 10.0) & (clean.t < 30.0)
    assert np.max(cross[straight]) < 0.01
    assert np.max(cross[clean.t > 10.0]) < 0.3 and np.max(np.abs(clean.z1[2, clean.t > 10])) < 0.45
    assert np.all(np.isfinite(clean.b_hat))
    assert clean.s[-1] > 3.5


def test_ten_second_dropout_in_a_turn_keeps_the_estimate_within_bound(current_runs):
    _, drop, t_turn = current_runs
    window = (drop.t >= t_turn - 5.0) & (drop.t < t_turn + 5.0)
    assert np.all(drop.dropout[window] == 1.0) and np.all(drop.dropout[~window] == 0.0)
    err = np.linalg.norm(drop.eta_hat[:2] - drop.eta[:2], axis=0)
    assert np.max(err[window]) < 0.3  # m; measured below 0.2 m (dead reckoning: model + tau)
    after = drop.t > t_turn + 30.0
    assert np.max(err[after]) < 0.03  # measurements back: the estimate has converged again
    steps = np.linalg.norm(np.diff(drop.eta_hat[:2, drop.t > t_turn + 4.0], axis=1), axis=0)
    assert np.max(steps) < 0.02  # m per 0.05 s: a smooth return, no jump onto the measurement


def test_nan_measurement_is_a_dropout_and_never_a_nan_estimate():
    step = observer.observer_step()
    g = ObserverGains()
    x_hat = np.r_[1.0, 2.0, 0.1, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    args = (g.K2, g.K3, g.K4, g.T, g.t_resume, 0.05)
    x_next, dropout = step(x_hat, [np.nan, 2.0, 0.1], 1.0, np.zeros(3), *args)
    x_pred, _ = step(x_hat, [5.0, 5.0, 5.0], 0.0, np.zeros(3), *args)  # flagged dropout
    assert float(dropout) == 1.0
    np.testing.assert_allclose(np.array(x_next).ravel()[:9], np.array(x_pred).ravel()[:9])
    assert np.all(np.isfinite(np.array(x_next)))


def test_wrapped_heading_measurement_does_not_kick_the_observer():
    step = observer.observer_step()
    g = ObserverGains()
    args = (np.zeros(3), g.K2, g.K3, g.K4, g.T, g.t_resume, 0.05)
    x_hat = np.r_[0.0, 0.0, np.pi - 0.01, np.zeros(6), 1.0]
    a, _ = step(x_hat, [0.0, 0.0, np.pi - 0.005], 1.0, *args)
    b, _ = step(x_hat, [0.0, 0.0, -np.pi - 0.005 + 2 * np.pi - 2 * np.pi], 1.0, *args)
    # -pi - 0.005 is the same heading as pi - 0.005 + ... wrapped: the innovation is 0.005 rad
    b2, _ = step(x_hat, [0.0, 0.0, (np.pi - 0.005) - 2 * np.pi], 1.0, *args)
    np.testing.assert_allclose(np.array(a), np.array(b2), atol=1e-12)
    assert np.all(np.isfinite(np.array(b)))


def test_observer_gains_meet_the_passivity_conditions_of_fossen_and_strand():
    g = ObserverGains()
    K2, K3, K4, T = (np.array(v) for v in (g.K2, g.K3, g.K4, g.T))
    assert np.all(1.0 / T < 0.1 * K3 / K4) and np.all(K3 / K4 < K2)


def test_pid_tracks_the_same_path(path):
    cfg = TrackingConfig(law="pid", pid=PIDGains(), duration=120.0, bias=(0.2, 0.1, 0.0))
    r = simulate_tracking(path, [0.2, -0.2, 0.1, 0, 0, 0], cfg)
    err = np.linalg.norm(r.eta[:2] - r.eta_d[:2], axis=0)
    # m: the tuned defaults hold b mostly by Kp (0.018 m at 120 s); their integral action is
    # slow (Ki = 4e-4, tuning/README.md) and takes the rest off over some hundred seconds
    assert err[-1] < 0.02 and np.max(err[r.t > 60]) < 0.05
    assert r.s[-1] > 3.0
