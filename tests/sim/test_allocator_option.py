"""``[thrusters] solver = "osqp"``: the voyage runs OSQP inside the generated stretch."""

import dataclasses

import numpy as np
import pytest

from autovoyage import InputError
from autovoyage.codegen import load_generated
from autovoyage.codegen.load import runtime_generated
from autovoyage.resources import data_dir
from autovoyage.sim.scenario import load_scenario, scenario_from_dict
from autovoyage.sim.voyage import simulate_voyage
from autovoyage.symbolic.allocation import allocation_qp
from autovoyage.symbolic.layout import LOG, STATE


@pytest.fixture(scope="module")
def osqp_voyage():
    scn = load_scenario(data_dir("scenarios") / "complete_fig9_7.toml")
    return simulate_voyage(dataclasses.replace(scn, duration=120.0, allocator="osqp"))


def test_osqp_voyage_runs_osqp_in_the_generated_stretch(osqp_voyage):
    r = osqp_voyage
    assert r.scenario.allocator == "osqp" and r.backend == "c"
    assert np.all(np.isfinite(r.thrust)) and np.max(r.thrust) <= 1.5
    assert np.any(np.abs(r.tier - 1.0) < 0.5) or np.any(r.tier > 1.5)  # the QP tier ran


def test_osqp_allocation_agrees_with_daqp_or_says_it_fell_back(osqp_voyage):
    # Replay the voyage's demands and previous forces through both generated allocations:
    # the same QP, so the same forces wherever OSQP's answer passed the checks (tier <= 1);
    # where it did not, the step is marked as the safe projection (tier 2), never passed off
    # as solved. (OSQP's ADMM rarely reaches 1e-6 on saturated steps: see the README's
    # allocation table; this voyage starts saturated.)
    r = osqp_voyage
    steps = r.thrust.shape[-1]
    taus = LOG.get(r.log, "tau_commanded")[:, :steps]
    f_prev = STATE.get(r.X, "f_prev")[:, :steps]
    daqp, osqp = load_generated("allocation_qp"), runtime_generated(allocation_qp(plugin="osqp"))
    tiers = []
    for k in range(0, steps, 5):
        f_d, _, tier_d = daqp(taus[:, k], f_prev[:, k], np.ones(6))
        f_o, _, tier_o = osqp(taus[:, k], f_prev[:, k], np.ones(6))
        tiers.append((tier_d.item(), tier_o.item()))
        if tier_o.item() <= 1.5:
            assert np.max(np.abs(f_o - f_d)) <= 1e-4, (k, tier_o, tier_d)
        else:
            assert tier_d.item() == 1.0  # OSQP gave up on a step that needed the QP
    assert sum(1 for d, _ in tiers if d == 1.0) > 0  # some steps needed the QP at all


def test_unknown_solver_is_refused_naming_the_key():
    with pytest.raises(InputError, match="thrusters.solver"):
        scenario_from_dict(
            {"voyage": {"start": [0, 0], "goal": [10, 0]}, "thrusters": {"solver": "gurobi"}}
        )


def test_voyages_one_after_another_with_osqp_share_the_library_safely():
    # a crash, not an exception, so in a child process: the second runner of a step whose
    # allocation holds OSQP's memory used to get memory freed at the end of the first run
    import subprocess
    import sys

    code = ("from autovoyage.sim.scenario import scenario_from_dict\n"
            "from autovoyage.sim.voyage import simulate_voyage\n"
            "d = {'voyage': {'start': [0, 0], 'goal': [10, 0]}, 'planner': {'global': False},\n"
            "     'thrusters': {'solver': 'osqp'}, 'simulation': {'duration': 1.0}}\n"
            "print([float(simulate_voyage(scenario_from_dict(d)).t[-1]) for _ in range(3)])\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=600)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "[1.0, 1.0, 1.0]"
