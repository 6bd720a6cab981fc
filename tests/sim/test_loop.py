"""Every variant of the closed-loop step: its run-time generated C equals the CasADi step.

The voyage's variant is checked against its committed C in test_voyage.py; the other
variants (design plant, exact feedback, continuous RK4) are generated at run time, so the
same agreement is asserted for them here, on seeded random paths.
"""

import numpy as np
import pytest

from autovoyage.control import ObserverGains
from autovoyage.pathgen import StepwisePath
from autovoyage.sim.loop import measurement_valid
from autovoyage.sim.tracking import TrackingConfig, simulate_tracking
from autovoyage.symbolic.layout import STATE


def _random_path(seed: int) -> StepwisePath:
    rng = np.random.default_rng(seed)
    path = StepwisePath([0.0, 0.0], lam=0.5, heading=0.0)
    p, heading = np.zeros(2), 0.0
    for _ in range(12):  # chords of 1.2-2 m, turns of at most 45 degrees: a stretch of the
        heading += rng.uniform(-np.pi / 4, np.pi / 4)  # generated C spans several segments
        p = p + rng.uniform(1.2, 2.0) * np.array([np.cos(heading), np.sin(heading)])
        path.extend(p)
    return path


VARIANTS = [
    {"plant": "design"},  # exact feedback: the continuous closed-loop RK4
    {"plant": "design", "observer": ObserverGains(), "dropouts": ((3.0, 5.0),)},
    {"plant": "maneuvering", "current": (0.01, -0.01)},  # exact feedback behind allocation
]


@pytest.mark.parametrize("law", ["backstepping", "pid"])
@pytest.mark.parametrize("variant", range(len(VARIANTS)))
def test_generated_variant_equals_the_casadi_step(law, variant):
    path = _random_path(10 * variant + (law == "pid"))
    base = {"law": law, "duration": 40.0, "dt": 0.05, "u_d": 0.3, "bias": (0.2, -0.1, 0.05),
            **VARIANTS[variant]}  # fmt: skip
    x0 = [0.2, -0.2, 0.1, 0.0, 0.0, 0.0]
    c = simulate_tracking(path, x0, TrackingConfig(**base, backend="c"))
    ref = simulate_tracking(path, x0, TrackingConfig(**base, backend="casadi"))
    for name in ("eta", "nu", "s", "tau", "tau_produced"):
        np.testing.assert_allclose(getattr(c, name), getattr(ref, name), rtol=0, atol=1e-9)
    assert c.s[-1] > 5.0  # past five segments: the window moved along the path
    for k in range(0, c.t.size, 40):  # and the step saw the path's own point at every s
        np.testing.assert_allclose(c.eta_d[:, k], path.reference(c.s[k]).eta_d, atol=1e-12)


def test_measurement_valid_marks_dropout_windows_half_open():
    t = np.arange(10) * 0.5
    valid = measurement_valid(t, [(1.0, 2.0), (4.0, 9.0)])
    assert valid.shape == (1, 10)
    np.testing.assert_array_equal(valid[0], [1, 1, 0, 0, 1, 1, 1, 1, 0, 0])


def _voyage_stretch(n: int, target: tuple[float, float], radius: float) -> tuple:
    """Inputs of a stretch of the voyage's step along a random path, towards ``target``."""
    from autovoyage.control.gains import pack_gains
    from autovoyage.symbolic.closed_loop import EVERYWHERE
    from autovoyage.symbolic.layout import STATE

    path = _random_path(3)
    X0 = STATE.pack(eta=[0.05, -0.05, 0.02], eta_hat=[0.05, -0.05, 0.02], conf=1.0)
    noise = np.random.default_rng(4).normal(0.0, 1e-3, (3, n))
    in_service = np.ones((6, n))
    in_service[2, n // 3 :] = 0.0  # a thruster fails on the way
    consts = [path.window(0, 3), 0.0, path.s_max, np.array(target, float), radius, 0.3,
              np.array([0.01, 0.0]), np.zeros(3), 0.05, pack_gains(), np.array(EVERYWHERE)]
    return X0, noise, np.ones((1, n)), in_service, consts


def test_stretch_stops_at_its_event_in_both_backends():
    from autovoyage.sim.loop import LoopRunner
    from autovoyage.symbolic.closed_loop import LoopOptions
    from autovoyage.symbolic.layout import LOG

    opts = LoopOptions()
    n = 400
    free = LoopRunner(opts, "c").run(*_voyage_stretch(n, (1e12, 1e12), 0.0))
    assert free[0].shape == (STATE.size, n) and not np.any(LOG.get(free[1], "event") > 0.5)
    # a circle around the point the free run reaches at step 150: the event ends the stretch
    k_hit = 150
    target = tuple(free[0][6:8, k_hit - 1])
    runs = [LoopRunner(opts, b).run(*_voyage_stretch(n, target, 0.05)) for b in ("c", "casadi")]
    (Xc, logc), (Xr, logr) = runs
    m = Xc.shape[1]
    assert m < k_hit + 1 and Xr.shape[1] == m  # fewer than n columns, the same in both
    event = LOG.get(logc, "event")
    assert event[-1] > 0.5 and not np.any(event[:-1] > 0.5)  # the last column is the event's
    np.testing.assert_allclose(Xc, Xr, rtol=0, atol=1e-9)
    np.testing.assert_allclose(logc, logr, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(Xc[:, : m - 1], free[0][:, : m - 1])  # same steps until then


def test_stretch_reads_views_and_writes_in_place():
    from autovoyage.sim.loop import LoopRunner
    from autovoyage.symbolic.closed_loop import LoopOptions

    runner = LoopRunner(LoopOptions(), "c")
    n = 120
    X0, noise, valid, in_service, consts = _voyage_stretch(n, (1e12, 1e12), 0.0)
    X, log = runner.run(X0, noise, valid, in_service, consts)
    # per-step inputs as strided views of larger arrays (C and Fortran order), results
    # written into views of preallocated arrays: the same numbers, no copies needed
    big_noise = np.zeros((3, 3 * n))
    big_noise[:, ::3] = noise
    big_service = np.asfortranarray(np.ones((6, n + 7)))
    big_service[:, 5 : 5 + n] = in_service
    X_all, log_all = np.full((STATE.size, n + 10), np.nan), np.full((33, n + 10), np.nan)
    Xv, logv = runner.run(X0, big_noise[:, ::3], valid, big_service[:, 5 : 5 + n], consts,
                          out=(X_all[:, 4:], log_all[:, 4:]))  # fmt: skip
    np.testing.assert_array_equal(Xv, X)
    np.testing.assert_array_equal(logv, log)
    np.testing.assert_array_equal(X_all[:, 4 : 4 + n], X)
    assert np.all(np.isnan(X_all[:, :4])) and np.all(np.isnan(X_all[:, 4 + n :]))
    assert np.shares_memory(Xv, X_all)


def test_stretch_refuses_inputs_of_the_wrong_shape():
    from autovoyage.sim.loop import LoopRunner
    from autovoyage.symbolic.closed_loop import LoopOptions

    runner = LoopRunner(LoopOptions(), "c")
    X0, noise, valid, in_service, consts = _voyage_stretch(10, (1e12, 1e12), 0.0)
    with pytest.raises(ValueError, match="`valid` must have shape"):
        runner.run(X0, noise, valid[:, :5], in_service, consts)
    with pytest.raises(ValueError, match="`out` must hold"):
        runner.run(X0, noise, valid, in_service, consts,
                   out=(np.zeros((STATE.size, 5)), np.zeros((33, 5))))  # fmt: skip
    with pytest.raises(ValueError, match="consts"):
        runner.run(X0, noise, valid, in_service, consts[:-1])
