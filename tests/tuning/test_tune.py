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


@pytest.mark.parametrize("method", ["nelder-mead", "gradient"])
def test_tuning_lowers_the_cost(method):
    result = tune(scenario_from_dict(SHORT), method=method, maxiter=6)
    assert result.cost_after <= result.cost_before
    if method == "nelder-mead":
        assert result.cost_after < 0.99 * result.cost_before
    else:  # the smooth twin's own cost falls; the voyage's cannot rise (guarded)
        assert result.surrogate_after < result.surrogate_before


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
