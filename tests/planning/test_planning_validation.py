"""Planners, maps and the stepwise path: InputError for bad values and bad types (issue 16,
item 3), never a TypeError, ValueError or shapely error from deep inside."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
from shapely.geometry import box

from autovoyage import InputError
from autovoyage.pathgen import StepwisePath
from autovoyage.planning import GlobalPlanner, Map, load_geojson
from autovoyage.planning.binn import LocalPlanner
from autovoyage.planning.binn.grid import LocalGrid
from autovoyage.planning.binn.obstacles import MovingObstacle

BAD_POINTS = ["ab", {"x": 1}, (1.0,), (1.0, 2.0, 3.0), (1j, 0.0), (math.nan, 0.0), None, 5,
              (True, 0.0), ("1", "2"), ((1, 2), 3)]  # fmt: skip
SQUARE = [[[4.0, -1.0], [6.0, -1.0], [6.0, 1.0], [4.0, 1.0]]]


@pytest.mark.parametrize(("obstacles", "kw", "match"), [
    (5, {}, r"`obstacles` must be a list of rings"),
    (None, {}, r"`obstacles` must be a list of rings"),
    ([[[0, 0], [1, 0], [1, "1"]]], {}, r"obstacle 0: .*`obstacle 0\[2\]\[1\]` must be a number"),
    ([[[0, 0], [1, 0], [1, math.nan]]], {}, r"must be a finite number, got nan"),
    ([[[0, 0], [1, 0], [1, 1j]]], {}, r"must be a number, got 1j"),
    ([[[0, 0], [1, 0]]], {}, r"obstacle 0: needs at least 3 points"),
    ([{"a": 1}], {}, r"obstacle 0: needs at least 3 points"),
    ([[[0, 0], [2, 2], [2, 0], [0, 2]]], {}, r"obstacle 0 is not a valid polygon: Self-intersection"),
    (SQUARE, {"boundary": "abc"}, r"the boundary: needs at least 3 points"),
    (SQUARE, {"margin": "x"}, r"`margin` must be a number, got 'x'"),
    ([[[0, 0], [1, 0], [1, 2.0**62]]], {}, r"reaches 4\.61e\+18 m from the origin"),
])  # fmt: skip
def test_map_from_bad_coordinates_is_input_error(obstacles, kw, match):
    with pytest.raises(InputError, match=match):
        Map.from_coordinates(obstacles, **kw)


def test_map_of_bad_polygons_or_projection_is_input_error():
    with pytest.raises(InputError, match=r"the boundary must be a non-empty polygon, got str"):
        Map("square", ())
    with pytest.raises(InputError, match=r"`obstacles` must be a tuple of polygons, got 5"):
        Map(box(0, 0, 10, 10), 5)
    with pytest.raises(InputError, match=r"`projection` must be a LocalProjection or None"):
        Map(box(0, 0, 10, 10), (), "wgs84")


@pytest.mark.parametrize("path", [5, None, ["a"], 1j])
def test_load_geojson_of_a_non_path_is_input_error(path):
    with pytest.raises(InputError, match=r"`path` must be a path"):
        load_geojson(path)


def test_load_geojson_of_nan_raises_before_any_numpy_warning(tmp_path):
    doc = {"type": "FeatureCollection", "autovoyage:frame": "local_ned", "features": [
        {"type": "Feature", "properties": {},
         "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, math.nan], [0, 0]]]}}]}
    path = tmp_path / "nan.geojson"
    path.write_text(json.dumps(doc))  # NaN as Python's json writes it
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=r"coordinates\[0\]\[2\]\[1\]` must be a finite "
                                             r"number, got nan"):  # fmt: skip
            load_geojson(path)
    with pytest.raises(InputError, match=r"`margin` must be >= 0 m, got -1"):
        load_geojson(path, margin=-1)


@pytest.fixture(scope="module")
def planner():
    return GlobalPlanner(Map.from_coordinates(SQUARE, [[-5, -5], [15, -5], [15, 5], [-5, 5]]),
                         0.5, cache=None)  # fmt: skip


@pytest.mark.parametrize("point", BAD_POINTS)
def test_global_plan_with_a_bad_point_is_input_error(planner, point):
    with pytest.raises(InputError, match=r"`p0` must be a finite point \(x, y\)"):
        planner.plan(point, (10.0, 0.0))
    with pytest.raises(InputError, match=r"`pt` must be a finite point \(x, y\)"):
        planner.plan((0.0, 0.0), point)


def test_global_planner_with_bad_arguments_is_input_error(planner):
    with pytest.raises(InputError, match=r"`world` must be a Map, got 'map'"):
        GlobalPlanner("map", 1.0)
    for clearance in ("1", None, 1j, math.nan, -1.0, True):
        with pytest.raises(InputError, match=r"`clearance` must be"):
            GlobalPlanner(planner.world, clearance)
    with pytest.raises(InputError, match=r"`prune` must be True or False, got 'yes'"):
        GlobalPlanner(planner.world, 1.0, prune="yes")
    with pytest.raises(InputError, match=r"`cache` must be 'disk', 'memory' or None"):
        GlobalPlanner(planner.world, 1.0, cache=["disk"])
    assert planner.plan((0.0, 0.0), np.array([10.0, 0.0])).length > 10.0  # arrays still do


@pytest.fixture(scope="module")
def local():
    return LocalPlanner([0.0, 0.0], [20.0, 0.0], cell=(2.0, 1.0), width=10.0, extension=2.0)


@pytest.mark.parametrize("heading", [math.nan, math.inf, "0", None, 1j, [0.0]])
def test_decide_with_a_bad_heading_says_the_heading_is_not_finite(local, heading):
    with pytest.raises(InputError, match=r"`heading` \(theta_n of eq\. 6\.6\) must be a finite "
                                         r"angle in rad"):  # fmt: skip
        local.decide((0.0, 0.0), heading)


@pytest.mark.parametrize("position", BAD_POINTS)
def test_decide_with_a_bad_position_is_input_error(local, position):
    with pytest.raises(InputError, match=r"`position` must be a finite point"):
        local.decide(position, 0.0)


def test_decide_with_good_input_still_decides(local):
    assert local.decide(np.array([0.0, 0.0]), 0.0).status == "move"
    with pytest.raises(InputError, match=r"`accept` must be callable or None"):
        local.decide((0.0, 0.0), 0.0, accept=True)


@pytest.mark.parametrize(("kw", "match"), [
    ({"p_k": "ab"}, r"`p_k` must be a finite point"),
    ({"p_next": (20.0, math.nan)}, r"`p_next` must be a finite point"),
    ({"cell": "4x1"}, r"`cell` sizes must be positive, got '4x1'"),
    ({"cell": (2.0, -1.0)}, r"`cell` sizes must be positive"),
    ({"width": "10"}, r"`width` must be a number, got '10'"),
    ({"extension": math.nan}, r"`extension` must be a finite number"),
    ({"window": 2.5}, r"`window` must be >= 2 columns and `chain` >= 1 cell"),
    ({"chain": "2"}, r"`window` must be >= 2 columns and `chain` >= 1 cell"),
    ({"decision_steps": 0}, r"`decision_steps` must be a whole number >= 1, got 0"),
    ({"obstacles": box(5, -1, 6, 1)}, r"`obstacles` must be a tuple of shapely geometries"),
    ({"obstacles": ([[5, -1], [6, -1], [6, 1]],)}, r"`obstacles\[0\]` must be a shapely geometry"),
    ({"params": {"A": 10}}, r"`params` must be BINNParameters or None"),
    ({"progress": 5}, r"`progress` must be callable or None"),
])  # fmt: skip
def test_local_planner_with_bad_arguments_is_input_error(kw, match):
    args = {"p_k": (0.0, 0.0), "p_next": (20.0, 0.0), "cell": (2.0, 1.0), "width": 10.0,
            "extension": 2.0, **kw}  # fmt: skip
    p_k, p_next = args.pop("p_k"), args.pop("p_next")
    with pytest.raises(InputError, match=match):
        LocalPlanner(p_k, p_next, **args)


def test_local_planner_moving_obstacles_and_static_plan_check_their_arguments(local):
    with pytest.raises(InputError, match=r"`others` must be a list of MovingObstacle"):
        local.set_moving_obstacles([(5.0, 0.0)], (0.0, 0.0), 0.0)
    with pytest.raises(InputError, match=r"`own_heading` must be a number, got 'n'"):
        local.set_moving_obstacles([], (0.0, 0.0), "n")
    with pytest.raises(InputError, match=r"`max_waypoints` must be a whole number >= 1"):
        local.plan_static((0.0, 0.0), 0.0, max_waypoints=1.5)
    with pytest.raises(InputError, match=r"`start` must be a finite point"):
        local.plan_static("start", 0.0)


@pytest.mark.parametrize(("kw", "match"), [
    ({"position": "ab"}, r"moving obstacle `position` must be \(x, y\)"),
    ({"heading": "north"}, r"`moving obstacle heading` must be a number, got 'north'"),
    ({"speed": None}, r"`moving obstacle speed` must be a number, got None"),
    ({"speed": -1.0}, r"`moving obstacle speed` must be >= 0 m/s"),
    ({"size": (2.5, "x")}, r"`moving obstacle size\[1\]` must be a number"),
    ({"inflate": 0.5}, r"`moving obstacle inflate` must be >= 1"),
])  # fmt: skip
def test_moving_obstacle_with_bad_values_is_input_error(kw, match):
    args = {"position": (5.0, 0.0), "heading": 0.0, "speed": 0.1, **kw}
    with pytest.raises(InputError, match=match):
        MovingObstacle(**args)


def test_local_grid_checks_types_before_arithmetic():
    with pytest.raises(InputError, match=r"the leg's waypoints must be finite points"):
        LocalGrid("a", np.array([10.0, 0.0]))
    with pytest.raises(InputError, match=r"`width` must be > 0 m, got 0"):
        LocalGrid(np.zeros(2), np.array([10.0, 0.0]), width=0)


@pytest.mark.parametrize(("kw", "match"), [
    ({"lam": "1"}, r"`lam` must be positive, got '1'"),
    ({"lam": math.nan}, r"`lam` must be positive, got nan"),
    ({"lam_rule": ["chord"]}, r"`lam_rule` must be one of"),
    ({"lam_cap": 1j}, r"`lam_cap` must be positive, got 1j"),
    ({"heading": "0"}, r"`heading` must be finite, got '0'"),
    ({"backend": {}}, r"`backend` must be 'c' or 'casadi'"),
    ({"limits": 5}, r"`limits` must be a SpeedLimits"),
])  # fmt: skip
def test_stepwise_path_with_bad_options_is_input_error(kw, match):
    with pytest.raises(InputError, match=match):
        StepwisePath([0.0, 0.0], **kw)


@pytest.mark.parametrize("q", BAD_POINTS)
def test_stepwise_path_extend_with_a_bad_waypoint_is_input_error(q):
    path = StepwisePath([0.0, 0.0])
    with pytest.raises(InputError, match=r"`q` must be a finite point \(x, y\)"):
        path.extend(q)
    assert len(path.segments) == 0  # nothing appended


def test_stepwise_path_extend_replan_and_reference_check_their_numbers():
    path = StepwisePath([0.0, 0.0])
    path.extend([10.0, 0.0])
    with pytest.raises(InputError, match=r"`replan_from` must be a number, got '0\.5'"):
        path.extend([10.0, 10.0], replan_from="0.5")
    with pytest.raises(InputError, match=r"`s` must be finite, got '1'"):
        path.reference("1")
    with pytest.raises(InputError, match=r"`u_d` must be a number, got None"):
        path.reference(0.5, u_d=None)
    with pytest.raises(InputError, match=r"`p0` must be a finite point"):
        StepwisePath({"x": 0})


def test_a_position_past_the_whole_window_starts_a_fresh_window_instead_of_failing():
    # 20 m along a leg of 1 m cells in a window of 4 columns: the window cannot shift (it
    # would have to move 19 of its 4 columns); the BINN kernel refused that with "`columns`
    # must be in (0, 4)" (found by the fuzz: cells of 0.01 m, or window = 2)
    lp = LocalPlanner([0.0, 0.0], [40.0, 0.0], cell=(1.0, 1.0), width=6.0, extension=1.0,
                      window=4)  # fmt: skip
    assert lp.decide((0.0, 0.0), 0.0).status == "move"
    decision = lp.decide((20.0, 0.0), 0.0)
    assert decision.status == "move" and lp.grid.j0 > 0
    assert decision.waypoint[0] > 20.0  # onwards, towards p_k+1
