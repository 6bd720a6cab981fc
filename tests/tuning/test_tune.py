"""Gain tuning lowers the voyage cost, and the written gains reproduce the reported cost."""

import json

import pytest

from autovoyage.cli import main
from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.sim.scenario import scenario_from_dict
from autovoyage.sim.voyage import simulate_voyage
from autovoyage.tuning import tune, voyage_cost

SHORT = {
    "voyage": {"start": [0.0, 0.0], "goal": [12.0, 4.0], "heading": 0.0},
    "planner": {"global": False, "cell": [2.0, 1.0], "local_area": [10.0, 3.0]},
    "environment": {"current": [0.01, 0.01]},
    "simulation": {"duration": 60.0},
}


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    path = tmp_path_factory.mktemp("tune") / "short.toml"
    lines = []
    for table, values in SHORT.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {json.dumps(v).lower() if isinstance(v, bool) else json.dumps(v)}"
                  for k, v in values.items()]  # fmt: skip
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.slow
@pytest.mark.parametrize("method", ["nelder-mead", "gradient"])
def test_tuned_gains_lower_the_voyage_cost_when_resimulated(method):
    """Both methods return gains whose own voyage, simulated anew, costs at least 5 % less."""
    scn = scenario_from_dict(SHORT)
    result = tune(scn, method=method, maxiter=6)
    before = voyage_cost(simulate_voyage(scn, progress=False))
    after = voyage_cost(simulate_voyage(scn, backstepping=result.backstepping, pid=result.pid,
                                        progress=False))  # fmt: skip
    assert result.cost_before == pytest.approx(before, rel=1e-9)
    assert result.cost_after == pytest.approx(after, rel=1e-9)
    assert after < 0.95 * before
    if method == "gradient":  # the twin's own cost falls too
        assert result.surrogate_after < result.surrogate_before


@pytest.mark.slow
def test_tuning_keeps_the_gains_it_does_not_tune():
    """kappa1 and the observer's gains are inputs of the twin, not forced to a value."""
    bs = BacksteppingGains(kappa1=0.3)
    result = tune(scenario_from_dict(SHORT), method="gradient", maxiter=1, backstepping=bs)
    assert result.backstepping.kappa1 == 0.3


@pytest.mark.slow
def test_twin_gradient_matches_finite_differences():
    """dJ/dtheta of the generated twin agrees with central differences of its J."""
    import numpy as np

    from autovoyage.control.gains import pack_gains
    from autovoyage.pathgen import StepwisePath
    from autovoyage.symbolic.layout import STATE
    from autovoyage.symbolic.tuning import gains_to_theta
    from autovoyage.tuning.tune import _surrogate

    path = StepwisePath([0.0, 0.0], lam=0.5, heading=0.0)
    path.extend([6.0, 1.0])
    path.extend([10.0, 5.0])
    F = _surrogate("backstepping", 300, 2)
    gains = pack_gains()
    X0 = STATE.pack(eta=[0.2, -0.1, 0.1], eta_hat=[0.2, -0.1, 0.1], conf=1.0)
    C = np.column_stack([s.c for s in path.segments])
    consts = (X0, C, 0.1, np.array([0.01, 0.0]), 0.05, gains, (1.0, 1.0, 0.1))
    theta = gains_to_theta(gains, "backstepping")
    J, dJ = F(theta, *consts)
    h = 1e-5
    for i in range(theta.size):
        e = np.zeros(theta.size)
        e[i] = h
        fd = (F(theta + e, *consts)[0][0, 0] - F(theta - e, *consts)[0][0, 0]) / (2 * h)
        assert dJ.ravel()[i] == pytest.approx(fd, rel=1e-4, abs=1e-8 * abs(J[0, 0]))


@pytest.mark.slow
def test_written_gains_reproduce_the_reported_cost(scenario, tmp_path):
    out = tmp_path / "out"
    assert main(["tune", str(scenario), "--out", str(out), "--maxiter", "5"]) == 0
    info = json.loads((out / "tuning.json").read_text())
    gains = out / "gains.toml"
    r = simulate_voyage(
        scenario_from_dict(SHORT),
        backstepping=BacksteppingGains.from_toml(gains),
        pid=PIDGains.from_toml(gains),
        observer=ObserverGains.from_toml(gains),
    )
    assert voyage_cost(r) == pytest.approx(info["cost_after"], rel=1e-9)
    assert info["cost_after"] < info["cost_before"]
    assert (out / "convergence.png").stat().st_size > 5_000
    assert (
        main(["simulate", str(scenario), "--gains", str(gains), "--out", str(tmp_path / "s")]) == 0
    )
