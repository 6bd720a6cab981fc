"""Gain tuning lowers the voyage cost, and the written gains reproduce the reported cost."""

import json
import sys
import types
from dataclasses import replace

import pytest

from autovoyage.cli import main
from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.errors import InputError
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


# Two short voyages of different legs and currents: a set of scenarios in a few seconds.
PAIR = (
    scenario_from_dict(SHORT, name="east_north"),
    scenario_from_dict({**SHORT, "voyage": {"start": [0.0, 0.0], "goal": [10.0, -3.0],
                                            "heading": 0.3},
                        "environment": {"current": [0.0, -0.01]}}, name="south_east"),
)  # fmt: skip
HORIZON = 4.0  # s


def _cost_alone(scn, result=None):
    kw = {} if result is None else {"backstepping": result.backstepping, "pid": result.pid}
    return voyage_cost(simulate_voyage(replace(scn, duration=HORIZON), progress=False, **kw))


@pytest.mark.parametrize("method", ["nelder-mead", "gradient"])
def test_summed_cost_is_the_sum_of_the_single_scenario_costs(method):
    """Before and after, the set's cost is the sum of each voyage's J simulated on its own."""
    result = tune(list(PAIR), method=method, horizon=HORIZON, maxiter=2)
    assert [s.name for s in result.scenarios] == ["east_north", "south_east"]
    for share, scn in zip(result.scenarios, PAIR, strict=True):
        assert share.cost_before == pytest.approx(_cost_alone(scn), rel=1e-9)
        assert share.cost_after == pytest.approx(_cost_alone(scn, result), rel=1e-9)
        assert share.duration == HORIZON
    assert result.cost_before == pytest.approx(sum(_cost_alone(s) for s in PAIR), rel=1e-12)
    assert result.cost_after == pytest.approx(sum(s.cost_after for s in result.scenarios))
    single = tune(PAIR[0], method=method, horizon=HORIZON, maxiter=1)
    assert single.cost_before == pytest.approx(result.scenarios[0].cost_before, rel=1e-12)
    if method == "gradient":  # the twins' J add up the same way
        assert result.surrogate_before == pytest.approx(
            sum(s.surrogate_before for s in result.scenarios), rel=1e-12)  # fmt: skip
        assert single.surrogate_before == pytest.approx(result.scenarios[0].surrogate_before)


@pytest.mark.parametrize("method", ["nelder-mead", "gradient"])
def test_tuning_a_set_never_raises_its_summed_cost(method):
    """Whatever the optimiser finds, the gains returned cost at most the starting ones."""
    start = BacksteppingGains(K1=(0.2, 0.2, 0.1), K2=(20.0, 20.0, 5.0), mu=0.05)
    result = tune(list(PAIR), method=method, horizon=HORIZON, maxiter=3, backstepping=start)
    assert result.cost_after <= result.cost_before
    assert result.history[0] == result.cost_before
    assert result.backstepping_before == start


def test_scenarios_of_different_laws_need_a_law():
    mixed = [PAIR[0], replace(PAIR[1], law="pid")]
    with pytest.raises(InputError, match=r"laws differ \(east_north: backstepping, south_east"):
        tune(mixed, horizon=HORIZON)
    assert tune(mixed, law="pid", method="nelder-mead", horizon=1.0, maxiter=1).law == "pid"


@pytest.mark.parametrize(
    ("kw", "match"),
    [({"horizon": -1.0}, r"`horizon` must be a positive .* got -1.0"),
     ({"maxiter": 0}, r"`maxiter` must be an integer >= 1, got 0"),
     ({"horizon": 0.01}, r"`horizon` 0.01 s is shorter than two steps \(dt = 0.02 s\)"),
     ({"method": "bfgs"}, r"`method` must be .* got 'bfgs'"),
     ({"map_fn": 3}, r"`map_fn` must be callable as map_fn\(func, items\), got int")],
)  # fmt: skip
def test_bad_options_name_the_argument(kw, match):
    with pytest.raises(InputError, match=match):
        tune(list(PAIR), **kw)


def _write(path, data):
    lines = []
    for table, values in data.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {json.dumps(v).lower() if isinstance(v, bool) else json.dumps(v)}"
                  for k, v in values.items()]  # fmt: skip
    path.write_text("\n".join(lines) + "\n")
    return path


def test_cli_tunes_two_files_and_records_the_command(tmp_path, capsys):
    a = _write(tmp_path / "east.toml", SHORT)
    b = _write(tmp_path / "south.toml", {**SHORT, "environment": {"current": [0.0, -0.01]}})
    argv = ["tune", str(a), str(b), "--method", "nelder-mead", "--horizon", "3",
            "--maxiter", "2", "--out", str(tmp_path / "out")]  # fmt: skip
    assert main(argv) == 0
    info = json.loads((tmp_path / "out" / "tuning.json").read_text())
    assert info["argv"] == argv and info["command"].startswith("autovoyage tune ")
    assert [s["name"] for s in info["scenarios"]] == ["east", "south"]
    assert [s["file"] for s in info["scenarios"]] == [str(a), str(b)]
    assert info["cost_before"] == pytest.approx(sum(s["cost_before"] for s in info["scenarios"]))
    assert info["cost_after"] <= info["cost_before"]
    assert set(info["gains_before"]) == set(info["gains_after"]) == {"backstepping", "pid"}
    out = capsys.readouterr().out
    assert "on 2 scenario(s)" in out and "east:" in out and "south:" in out


def test_cli_random_voyages_are_recorded_by_seed(tmp_path, monkeypatch):
    """``--random N --random-seed S`` adds random_voyage(S), ..., random_voyage(S + N - 1)."""
    # A stand-in for autovoyage.sim.random_voyages (written concurrently): the CLI imports it
    # lazily, so a module in sys.modules is what it gets.
    calls = []

    def random_voyage(seed, **kw):
        calls.append((seed, kw))
        return replace(PAIR[1], name=f"random_{seed}", seed=seed)

    fake = types.ModuleType("autovoyage.sim.random_voyages")
    fake.random_voyage = random_voyage
    monkeypatch.setitem(sys.modules, "autovoyage.sim.random_voyages", fake)
    a = _write(tmp_path / "east.toml", SHORT)
    argv = ["tune", str(a), "--random", "2", "--random-seed", "7", "--method", "nelder-mead",
            "--horizon", "2", "--maxiter", "1", "--out", str(tmp_path / "out")]  # fmt: skip
    assert main(argv) == 0
    assert calls == [(7, {"law": "backstepping"}), (8, {"law": "backstepping"})]
    info = json.loads((tmp_path / "out" / "tuning.json").read_text())
    assert [s["name"] for s in info["scenarios"]] == ["east", "random_7", "random_8"]
    assert [s.get("random_voyage") for s in info["scenarios"]] == [
        None, {"seed": 7, "law": "backstepping"}, {"seed": 8, "law": "backstepping"}]  # fmt: skip


def test_a_map_fn_sees_every_batch_and_does_not_change_the_result():
    """tune(map_fn=...) runs every voyage and twin through the hook (here a recording map in
    this process) and returns exactly what the builtin map gives."""
    seen = []

    def recording_map(func, items):
        items = list(items)
        seen.append((func.__name__, len(items)))
        return [func(item) for item in items]

    for method in ("nelder-mead", "gradient"):
        seen.clear()
        plain = tune(list(PAIR), method=method, horizon=HORIZON, maxiter=2)
        hooked = tune(list(PAIR), method=method, horizon=HORIZON, maxiter=2, map_fn=recording_map)
        assert hooked.cost_after == plain.cost_after and hooked.history == plain.history
        assert hooked.backstepping == plain.backstepping
        assert {name for name, _ in seen} == (
            {"_voyage_job"} if method == "nelder-mead" else {"_voyage_job", "_twin_job"})
        assert all(n == len(PAIR) for _, n in seen)  # one item per scenario per batch
        assert len(seen) >= 1 + plain.evaluations


@pytest.mark.parametrize(("args", "kwargs", "match"), [
    ((None,), {}, "`scenarios` must be a Scenario or a list of them, got NoneType"),
    (("scenario.toml",), {}, "`scenarios` must be a Scenario or a list of them, got str"),
    ((), {"weights": (1.0, 1.0)}, "`weights` must be three finite numbers >= 0, got 1 1"),
    ((), {"weights": (float("nan"), 1, 1)}, "`weights` must be three finite numbers >= 0"),
    ((), {"weights": "abc"}, "`weights` must be three numbers"),
])  # fmt: skip
def test_the_python_api_refuses_what_the_command_line_refuses(args, kwargs, match):
    from pathlib import Path

    from autovoyage.errors import InputError
    from autovoyage.sim.scenario import load_scenario
    from autovoyage.tuning import tune

    scn = load_scenario(Path(__file__).parents[2] / "scenarios" / "head_on_fig9_6.toml")
    with pytest.raises(InputError, match=match.replace("(", r"\(").replace("[", r"\[")):
        tune(*(args or (scn,)), method="nelder-mead", maxiter=1, horizon=1.0, **kwargs)


def test_a_voyage_that_holds_at_the_start_all_the_horizon_has_no_twin_and_tunes_nothing():
    """A vessel in the own ship's way at the start: the own ship holds for the whole
    horizon, so its voyage has no path segment to build a gradient twin of; the gradient
    method leaves the gains as they are instead of failing."""
    from dataclasses import replace

    from autovoyage.sim.scenario import MovingObstacleSpec, Scenario

    scn = Scenario(start=(0.0, 0.0), goal=(40.0, 0.0), speed=0.1, use_global=False,
                   moving_obstacles=(MovingObstacleSpec((4.0, 0.5), 3.14, 0.1),))  # fmt: skip
    result = tune(replace(scn, name="held"), method="gradient", horizon=10.0, maxiter=1)
    assert result.iterations == 0
    assert result.cost_after == result.cost_before
