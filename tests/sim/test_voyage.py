"""The closed-loop voyage: scenarios reach their goal, keep clear, agree across backends."""

import json

import numpy as np
import pytest

from autovoyage import InputError
from autovoyage.cli import main
from autovoyage.sim.report import summarize, write_outputs
from autovoyage.sim.scenario import load_scenario, scenario_from_dict
from autovoyage.sim.voyage import simulate_voyage

SCENARIOS = ["obstacle_course_fig9_5", "head_on_fig9_6", "complete_fig9_7", "complete_fig9_8"]


@pytest.fixture(scope="module", params=SCENARIOS)
def voyage(request):
    scn = load_scenario(f"scenarios/{request.param}.toml")
    return simulate_voyage(scn)


def test_scenario_reaches_goal_clear_of_obstacles_on_a_c3_path(voyage):
    s = summarize(voyage)
    assert s["reached"], s["reason"]
    # contact is judged from the hull outline, not the centre point
    if s["min_obstacle_distance_m"] is not None:
        assert s["min_obstacle_distance_m"] > 0.0
    if s["min_moving_obstacle_distance_m"] is not None:
        assert s["min_moving_obstacle_distance_m"] > 0.0
    assert max(s["continuity"][k] for k in ("p", "p_s", "p_ss", "p_sss")) < 1e-9
    assert s["max_cross_track_error_m"] < 0.6  # m; measured 0.12-0.46 m
    assert s["allocation"]["largest_limit_violation_N"] == 0.0
    assert s["allocation"]["failures"] == 0


def test_head_on_encounter_passes_port_to_port():
    r = simulate_voyage(load_scenario("scenarios/head_on_fig9_6.toml"))
    d = r.moving[0] - r.eta[:2].T
    k = int(np.argmin(np.linalg.norm(d, axis=1)))
    assert d[k, 1] < 0  # the other vessel is on the own ship's port (west) side
    assert np.linalg.norm(d[k]) > 1.0


def test_c_and_casadi_backends_give_the_same_trajectory():
    doc = {
        "voyage": {"start": [0.0, 0.0], "goal": [9.0, 3.0], "heading": 0.2},
        "planner": {"global": False, "cell": [2.0, 1.0], "local_area": [10.0, 3.0]},
        "environment": {"current": [0.01, 0.01]},
        "sensors": {"position_noise": 0.002, "heading_noise": 0.001, "dropouts": [[20, 30]]},
        "thrusters": {"failures": [[4, 15.0]]},
        "simulation": {"duration": 40.0},
    }
    scn = scenario_from_dict(doc)
    c = simulate_voyage(scn, backend="c")
    ref = simulate_voyage(scn, backend="casadi")
    assert c.X.shape == ref.X.shape and c.X.shape[1] > 1500
    np.testing.assert_allclose(c.X, ref.X, rtol=0, atol=1e-9)
    np.testing.assert_allclose(c.log, ref.log, rtol=0, atol=1e-9)
    assert np.all(c.thrust[3, c.t[:-1] >= 15.0] == 0.0)  # thruster 4 out of service


def test_outputs_are_written_with_their_columns(tmp_path):
    doc = {"voyage": {"start": [0.0, 0.0], "goal": [6.0, 0.0]},
           "planner": {"global": False, "cell": [2.0, 1.0], "local_area": [8.0, 2.0]},
           "simulation": {"duration": 200.0}}  # fmt: skip
    r = simulate_voyage(scenario_from_dict(doc, name="short"))
    summary = write_outputs(r, tmp_path)
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["reached"] and saved == json.loads(json.dumps(summary))
    for key in ("sim_time_s", "wall_time_s", "steps", "path_length_m", "min_obstacle_distance_m",
                "min_moving_obstacle_distance_m", "max_cross_track_error_m",
                "rms_heading_error_rad", "continuity", "allocation", "backend"):  # fmt: skip
        assert key in saved
    header = (tmp_path / "trajectory.csv").read_text().splitlines()[0].split(",")
    for col in ("t", "x", "y", "psi", "u", "v", "r", "x_d", "y_d", "psi_d", "s", "tau_X",
                "tau_Y", "tau_N", "thrust_1", "alpha_6"):  # fmt: skip
        assert col in header
    assert (tmp_path / "map.png").stat().st_size > 10_000
    assert (tmp_path / "timeseries.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    ("doc", "match"),
    [
        ({"voyage": {"start": [0, 0], "goal": [5, 5]}, "planner": {"speed": 1}},
         r"unknown key `planner\.speed`"),
        ({"voyage": {"start": [0, 0], "goal": "far"}}, r"`voyage\.goal` must be a list of 2"),
        ({"voyage": {"start": [0, 0]}}, r"\[voyage\] needs `start` and `goal`"),
        ({"voyage": {"start": [0, 0], "goal": [5, 5]}, "control": {"law": "mpc"}},
         r"`control\.law` must be"),
        ({"voyage": {"start": [0, 0], "goal": [5, 5]}, "thrusters": {"failures": [[7, 1.0]]}},
         r"thruster index must be 1-6, got 7"),
        ({"voyage": {"start": [0, 0], "goal": [5, 5]}, "wind": {}}, r"unknown table or key `wind`"),
    ],
)  # fmt: skip
def test_bad_scenarios_name_the_key(doc, match):
    with pytest.raises(InputError, match=match):
        scenario_from_dict(doc)


def test_start_inside_an_obstacle_is_a_one_line_error(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('[map]\nobstacles = [[[-1, -1], [1, -1], [1, 1], [-1, 1]]]\n'
                    'boundary = [[-10, -10], [10, -10], [10, 10], [-10, 10]]\n'
                    '[voyage]\nstart = [0, 0]\ngoal = [5, 5]\n')  # fmt: skip
    assert main(["simulate", str(path), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("autovoyage: error: start `p0` = (0, 0) lies inside obstacle 0")


def test_blocked_goal_is_reported_not_hung():
    # A wall unknown to any global planner closes the local area from side to side.
    doc = {"map": {"local_obstacles": [[[8, -14], [10, -14], [10, 14], [8, 14]]]},
           "voyage": {"start": [0.0, 0.0], "goal": [30.0, 0.0]},
           "planner": {"global": False, "cell": [1.0, 1.0], "local_area": [30.0, 3.0]},
           "simulation": {"duration": 100.0}}  # fmt: skip
    r = simulate_voyage(scenario_from_dict(doc))
    assert not r.reached and r.reason.startswith("cannot proceed: no path")
