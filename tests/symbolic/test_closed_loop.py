"""The one closed-loop step: which tau the observer gets, the variants, the event freeze."""

import casadi as ca
import numpy as np
import pytest

from autovoyage.control.gains import pack_gains
from autovoyage.pathgen import StepwisePath
from autovoyage.symbolic import observer
from autovoyage.symbolic.closed_loop import EVERYWHERE, LoopOptions, step
from autovoyage.symbolic.layout import GAINS, LOG, STATE


def _path():
    path = StepwisePath([0.0, 0.0], lam=0.5, heading=0.0)
    for q in ([5.0, 1.0], [9.0, 5.0], [12.0, 4.0]):
        path.extend(q)
    return path


def _args(X, q_target=(1e12, 1e12), R=0.0, b=(0.0, 0.0, 0.0), gains=None):
    path = _path()
    return [X, np.zeros(3), 1.0, np.ones(6), path.window(0, 3), 0.0, path.s_max,
            np.array(q_target), R, 0.1, np.array([0.01, 0.0]), np.array(b), 0.05,
            pack_gains() if gains is None else gains, np.array(EVERYWHERE)]  # fmt: skip


def _eval(f, args):
    out = f(*[ca.DM(np.asarray(a, dtype=float)) for a in args])
    return [np.asarray(o).ravel() for o in out]


def test_observer_is_fed_the_produced_force_under_saturation():
    # 1 m off the path with a stiff K1: the demand is far beyond the thrusters' capacity.
    gains = pack_gains()
    gains[GAINS.slice("K1")] = 5.0
    X = STATE.pack(eta=[1.0, -1.0, 0.5], eta_hat=[1.0, -1.0, 0.5], conf=1.0)
    f = step()
    X_next, log = _eval(f, _args(X, gains=gains))
    tau_cmd, tau_prod = LOG.get(log, "tau_commanded"), LOG.get(log, "tau_produced")
    assert LOG.get(log, "unmet") > 0.5
    assert np.linalg.norm(tau_prod) < 0.5 * np.linalg.norm(tau_cmd)
    obs = observer.observer_step()
    o = [GAINS.get(gains, k) for k in ("obs_K2", "obs_K3", "obs_K4", "obs_T", "obs_t_resume")]
    x_hat = STATE.get(X, "x_hat")
    y = STATE.get(X, "eta")
    fed_produced = np.asarray(obs(x_hat, y, 1.0, tau_prod, *o, 0.05)[0]).ravel()
    fed_commanded = np.asarray(obs(x_hat, y, 1.0, tau_cmd, *o, 0.05)[0]).ravel()
    np.testing.assert_allclose(STATE.get(X_next, "x_hat"), fed_produced, rtol=0, atol=1e-14)
    assert np.max(np.abs(fed_commanded - fed_produced)) > 1e-3


@pytest.mark.parametrize("actuators", ["smooth", "ideal"])
def test_actuator_variants(actuators):
    gains = pack_gains()
    gains[GAINS.slice("K1")] = 5.0
    X = STATE.pack(eta=[1.0, -1.0, 0.5], eta_hat=[1.0, -1.0, 0.5], conf=1.0)
    _, log = _eval(step(LoopOptions(actuators=actuators)), _args(X, gains=gains))
    tau_cmd, tau_prod = LOG.get(log, "tau_commanded"), LOG.get(log, "tau_produced")
    if actuators == "ideal":
        np.testing.assert_array_equal(tau_prod, tau_cmd)
    else:  # same direction, cut to about the capacity (about 9 N, 9 N m per axis)
        cos = tau_prod @ tau_cmd / np.linalg.norm(tau_prod) / np.linalg.norm(tau_cmd)
        assert cos == pytest.approx(1.0, abs=1e-12)
        assert np.linalg.norm(tau_prod) < 16.0
        assert 0.0 < LOG.get(log, "unmet") < 1.0


def test_exact_feedback_uses_the_true_state_and_bias():
    X = STATE.pack(eta=[0.3, 0.1, 0.2], eta_hat=[5.0, 5.0, 1.0], conf=1.0)  # a wrong estimate
    b = [0.5, -0.2, 0.1]
    f = step(LoopOptions(actuators="ideal", plant="design", feedback="exact"))
    X1, log1 = _eval(f, _args(X, b=b))
    X_true = STATE.pack(eta=[0.3, 0.1, 0.2], eta_hat=[0.3, 0.1, 0.2], conf=1.0)
    X2, log2 = _eval(f, _args(X_true, b=b))
    np.testing.assert_array_equal(log1, log2)  # the estimate in X plays no part
    np.testing.assert_array_equal(STATE.get(X1, "b_hat"), b)


def test_event_freezes_the_step():
    X = STATE.pack(eta=[0.0, 0.0, 0.0], eta_hat=[0.0, 0.0, 0.0], conf=1.0)
    f = step()
    X1, log = _eval(f, _args(X, q_target=(0.1, 0.0), R=0.3))
    assert LOG.get(log, "event") == 1.0
    np.testing.assert_array_equal(X1, X + STATE.pack(done=1.0))
    X2, _ = _eval(f, _args(X1))  # frozen stays frozen, even with the event gone
    np.testing.assert_array_equal(X2, X1)


def test_options_are_checked():
    with pytest.raises(ValueError, match="hold=False"):
        LoopOptions(hold=False)
    with pytest.raises(ValueError, match="law"):
        LoopOptions("lqr")
    assert LoopOptions().name == "voyage_step_backstepping"


@pytest.mark.parametrize("n_segments", [1, 2, 3, 5])
def test_window_reference_equals_the_path_up_to_its_end(n_segments):
    """The windowed reference is the path's own at every s in [0, s_end], s_end included.

    A window is padded with copies of the last segment while the path has fewer segments
    than the window has columns; those copies must never be selected (issue 12: at s = s_end
    the copy's start was picked and p_d jumped back a whole segment).
    """
    from autovoyage.symbolic import pathgen

    path = StepwisePath([0.0, 0.0], lam=0.5, heading=0.0)
    for q in ([5.0, 1.0], [9.0, 5.0], [12.0, 4.0], [16.0, 6.0], [20.0, 5.0])[:n_segments]:
        path.extend(q)
    i0 = max(n_segments - 3, 0)
    C, s = ca.MX.sym("C", pathgen.SEGMENT_SIZE, 3), ca.MX.sym("s")
    out = pathgen.window_reference(C, float(i0), s, path.s_max, 0.1)
    f = ca.Function("w", [C, s], [out[0], out[1]])
    for s_k in np.linspace(i0, path.s_max, 41):
        eta_d, eta_d_s = (np.asarray(v).ravel() for v in f(path.window(i0, 3), s_k))
        ref = path.reference(s_k, 0.1)
        np.testing.assert_allclose(eta_d, ref.eta_d, rtol=0, atol=1e-12)
        np.testing.assert_allclose(eta_d_s, ref.eta_d_s, rtol=0, atol=1e-12)


def test_no_feedforward_of_omega_once_s_is_frozen_at_the_end_of_the_path():
    # At s = s_end the path point stops and s is frozen (s' = 0), so the law must not feed
    # forward M alpha1^s omega: its demand is the same for every update gain mu. Off the path,
    # omega = mu (eta_d^s)' (eta - eta_d) / |eta_d^s| is nonzero, so a law that kept the term
    # would differ between mu = 0 and mu = 4 (three of four thesis voyages diverged with it).
    path = _path()
    end = path.reference(path.s_max).eta_d
    pose = end + np.array([-0.4, 0.3, 0.2])
    X = STATE.pack(eta=pose, eta_hat=pose, conf=1.0, s=path.s_max)
    taus = []
    for mu in (0.0, 4.0):
        gains = pack_gains()
        gains[GAINS.index("mu")] = mu
        _, log = _eval(step(LoopOptions(actuators="ideal")), _args(X, gains=gains))
        taus.append(LOG.get(log, "tau_commanded"))
        assert LOG.get(log, "s_dot") == 0.0
    assert np.linalg.norm(taus[0]) > 0.01  # the law does act: it pulls the hull back
    np.testing.assert_allclose(taus[1], taus[0], rtol=0, atol=1e-12)


def test_no_pose_measurement_outside_the_coverage_of_the_position_reference():
    # MC-Lab's cameras lose the ship past about 4.5 m north (thesis ch. 9.5): outside the
    # coverage box the observer dead-reckons, exactly as in a flagged dropout.
    f = step()
    args = _args(STATE.pack(eta=[5.0, 0.0, 0.0], eta_hat=[5.0, 0.0, 0.0], conf=1.0))
    inside = args[:-1] + [np.array([-10.0, 6.0, -3.0, 3.0])]
    outside = args[:-1] + [np.array([-10.0, 4.5, -3.0, 3.0])]
    flagged = list(outside)
    flagged[2], flagged[-1] = 0.0, np.array(EVERYWHERE)
    (x_in, log_in), (x_out, log_out), (x_flag, _) = (_eval(f, a) for a in (inside, outside,
                                                                               flagged))
    assert LOG.get(log_in, "dropout") == 0.0 and LOG.get(log_out, "dropout") == 1.0
    np.testing.assert_array_equal(x_out, x_flag)


# --- the damping set (issue 12, item 8): plant and design models alike -----------------------


def _yaw_rate_under_a_yaw_moment(damping, t_end=100.0, dt=0.5):
    # PID with zero gains and u_d = 0 demands tau = 0 exactly, so only the NED moment b_N
    # = 0.5 N m (rotation-invariant about z) turns the hull from rest: a step response.
    gains = pack_gains()
    for k in ("Kp", "Ki", "Kd"):
        gains[GAINS.slice(k)] = 0.0
    f = step(LoopOptions("pid", actuators="ideal", feedback="exact", damping=damping))
    X = STATE.pack(conf=1.0)
    for _ in range(int(t_end / dt)):
        args = _args(X, b=(0.0, 0.0, 0.5), gains=gains)
        args[9], args[10], args[12] = 0.0, np.zeros(2), dt  # u_d, v_c, dt
        X, log = _eval(f, args)
        np.testing.assert_array_equal(LOG.get(log, "tau_commanded"), 0.0)
    return STATE.get(X, "nu")[2]


def test_clarke_damping_holds_the_yaw_rate_under_a_yaw_moment():
    # Clarke: m33/d33 = 14.5 s and r -> 0.094 rad/s (Damping.clarke_1983); Brørby's
    # N_r = -0.0168 N m s lets the hull spin up almost freely (0.5 / 74.6 rad/s^2 for 100 s).
    r_brorby = _yaw_rate_under_a_yaw_moment("brorby")
    r_clarke = _yaw_rate_under_a_yaw_moment("clarke")
    assert r_clarke == pytest.approx(0.094, rel=0.1)
    assert r_brorby > 0.5
    assert r_brorby > 5 * r_clarke


def test_clarke_variant_has_its_own_name_and_vessel():
    from autovoyage.vessel import CSADParameters, Damping

    clarke = LoopOptions(damping="clarke")
    assert not clarke.is_voyage and LoopOptions().is_voyage
    assert clarke.name.endswith("_clarke") and clarke.name != LoopOptions().name
    assert step(clarke).name() == clarke.name
    assert LoopOptions("pid", actuators="smooth", damping="clarke").name != LoopOptions(
        "pid", actuators="smooth").name
    assert clarke.params.damping == Damping.clarke_1983(U=0.1)
    assert LoopOptions().params.damping == CSADParameters().damping == Damping()
    with pytest.raises(ValueError, match="damping"):
        LoopOptions(damping="skjetne")


def test_law_and_observer_use_the_plants_damping():
    # PID with zero gains feeds forward D nu_d only; on the path's curving second segment
    # nu_d has a yaw rate, so the yaw demand holds d33 r_d: the design model's damping.
    from autovoyage.vessel import CSADParameters

    gains = pack_gains()
    for k in ("Kp", "Ki", "Kd"):
        gains[GAINS.slice(k)] = 0.0
    X = STATE.pack(eta=[0.0, 0.0, 0.0], nu=[0.1, 0.01, 0.05], eta_hat=[0.01, 0.0, 0.02],
                   nu_hat=[0.1, 0.0, 0.04], conf=1.0, s=1.5)  # fmt: skip
    taus = {}
    for damping in ("brorby", "clarke"):
        opts = LoopOptions("pid", actuators="ideal", damping=damping)
        X1, log = _eval(step(opts), _args(X, gains=gains))
        taus[damping] = LOG.get(log, "tau_commanded")
        obs = observer.observer_step(opts.params)
        o = [GAINS.get(gains, k) for k in ("obs_K2", "obs_K3", "obs_K4", "obs_T", "obs_t_resume")]
        fed = np.asarray(obs(STATE.get(X, "x_hat"), STATE.get(X, "eta"), 1.0,
                             LOG.get(log, "tau_produced"), *o, 0.05)[0]).ravel()  # fmt: skip
        np.testing.assert_allclose(STATE.get(X1, "x_hat"), fed, rtol=0, atol=1e-14)
    D_b = CSADParameters().D()
    D_c = LoopOptions(damping="clarke").params.D()
    nu_d = np.linalg.solve(D_b, taus["brorby"])
    assert abs(nu_d[2]) > 1e-3
    np.testing.assert_allclose(taus["clarke"], D_c @ nu_d, rtol=1e-8, atol=1e-12)
