"""The damping set is a choice of the simulation: scenario key, voyage, runtime-built C."""

import numpy as np
import pytest

from autovoyage import InputError
from autovoyage.sim.loop import LoopRunner
from autovoyage.sim.scenario import scenario_from_dict
from autovoyage.sim.voyage import simulate_voyage
from autovoyage.symbolic.closed_loop import LoopOptions

SHORT = {"voyage": {"start": [0.0, 0.0], "goal": [6.0, 1.0]},
         "planner": {"global": False, "cell": [2.0, 1.0], "local_area": [8.0, 2.0]},
         "simulation": {"duration": 200.0}}  # fmt: skip


def _doc(damping=None):
    doc = {k: dict(v) for k, v in SHORT.items()}
    if damping is not None:
        doc["vessel"] = {"damping": damping}
    return doc


def test_vessel_damping_key_defaults_to_brorby_and_reads_clarke():
    assert scenario_from_dict(_doc()).damping == "brorby"
    assert scenario_from_dict(_doc("clarke")).damping == "clarke"


def test_vessel_damping_key_is_validated():
    with pytest.raises(InputError, match=r"`vessel.damping` must be \"brorby\" or \"clarke\""):
        scenario_from_dict(_doc("clarke83"))
    bad = _doc()
    bad["vessel"] = {"yaw_damping": "clarke"}
    with pytest.raises(InputError, match=r"unknown key `vessel.yaw_damping`"):
        scenario_from_dict(bad)


def test_voyage_with_clarke_damping_reaches_its_goal():
    brorby = simulate_voyage(scenario_from_dict(_doc()))
    clarke = simulate_voyage(scenario_from_dict(_doc("clarke")))
    assert clarke.reached, clarke.reason
    assert clarke.t[-1] < 120.0  # about 6 m at 0.1 m/s
    assert np.all(np.isfinite(clarke.X))
    n = min(brorby.X.shape[1], clarke.X.shape[1])
    assert np.max(np.abs(clarke.X[:, :n] - brorby.X[:, :n])) > 1e-3  # another plant and law


def test_runtime_clarke_stretch_agrees_with_the_casadi_step():
    # the voyage's clarke variant is not committed: built to C at run time, checked here
    # against the symbolic step it was generated from
    from autovoyage.control.gains import pack_gains
    from autovoyage.pathgen import StepwisePath
    from autovoyage.symbolic.closed_loop import EVERYWHERE
    from autovoyage.symbolic.layout import STATE

    opts = LoopOptions(damping="clarke")
    c, ref = LoopRunner(opts, "c"), LoopRunner(opts, "casadi")
    assert c._f.name.startswith(opts.name)
    path = StepwisePath([0.0, 0.0], lam=0.5, heading=0.0)
    for q in ([5.0, 1.0], [9.0, 5.0], [12.0, 4.0]):
        path.extend(q)
    n = 60
    X0 = STATE.pack(eta=[0.1, -0.2, 0.3], eta_hat=[0.1, -0.2, 0.3], conf=1.0)
    noise = np.random.default_rng(1).normal(0.0, 1e-3, (3, n))
    consts = [path.window(0, 3), 0.0, path.s_max, np.array([1e12, 1e12]), 0.0, 0.1,
              np.array([0.01, 0.0]), np.zeros(3), 0.05, pack_gains(), np.array(EVERYWHERE)]
    args = (X0, noise, np.ones((1, n)), np.ones((6, n)), consts)
    (Xc, logc), (Xr, logr) = c.run(*args), ref.run(*args)
    np.testing.assert_allclose(Xc, Xr, rtol=0, atol=1e-9)
    np.testing.assert_allclose(logc, logr, rtol=0, atol=1e-9)
