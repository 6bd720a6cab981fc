"""Froude scaling: lengths / scale, speeds and times / sqrt(scale), a chart sailed at model scale."""

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import box

from autovoyage import InputError
from autovoyage.planning import Map, load_geojson
from autovoyage.sim.froude import (
    full_scale_figures,
    model_scale_map,
    model_scale_point,
    to_full,
    to_model,
)
from autovoyage.sim.scenario import Scenario, load_scenario, scenario_from_dict

SCENARIOS = __import__("pathlib").Path(__file__).resolve().parents[2] / "scenarios"

scales = st.floats(1.0, 1000.0)
values = st.floats(-1e6, 1e6, allow_nan=False)


@given(x=values, s=scales)
def test_froude_number_and_length_ratio_are_kept(x, s):
    # U / sqrt(g L) is the same at both scales; so is distance / (speed * time)
    length, speed, time = to_model(1.0, "length", s), to_model(1.0, "speed", s), to_model(
        1.0, "time", s)  # fmt: skip
    assert math.isclose(speed / math.sqrt(length), 1.0, rel_tol=1e-12)
    assert math.isclose(length / (speed * time), 1.0, rel_tol=1e-12)
    assert math.isclose(length, 1.0 / s, rel_tol=1e-12)
    for q in ("length", "speed", "time", "force", "moment", "angle"):
        assert math.isclose(to_full(to_model(x, q, s), q, s), x, rel_tol=1e-12, abs_tol=1e-9)
    assert to_model(x, "angle", s) == x


@pytest.mark.parametrize("bad", [0.5, 0, -90, 1e4, float("nan"), "90", True])
def test_bad_scales_are_refused_naming_the_key(bad):
    with pytest.raises(InputError, match="`map.scale`"):
        scenario_from_dict({"map": {"scale": bad}, "voyage": {"start": [0, 0], "goal": [9, 0]}})


def test_model_scale_map_divides_every_coordinate():
    full = Map(box(-9000, -9000, 9000, 9000).difference(box(0, 0, 900, 900)),
               (box(-4500, -900, -2700, 900),))  # fmt: skip
    small = model_scale_map(full, 90)
    assert small.boundary.bounds == (-100.0, -100.0, 100.0, 100.0)
    assert np.allclose(small.obstacles[0].bounds, (-50, -10, -30, 10))
    assert np.isclose(small.boundary.area, full.boundary.area / 90**2)  # the hole is kept


def test_full_scale_figures_scale_by_unit_and_state_the_scale():
    summary = {"sim_time_s": 100.0, "wall_time_s": 2.0, "path_length_m": 240.0,
               "min_obstacle_distance_m": None, "rms_heading_error_rad": 0.01, "steps": 9,
               "reached": True, "allocation": {"largest_limit_violation_N": 0.5}}  # fmt: skip
    full = full_scale_figures(summary, 90)
    assert full["scale"] == 90 and "1:90" in full["similarity"]
    assert full["path_length_m"] == pytest.approx(21600.0)
    assert full["sim_time_s"] == pytest.approx(100 * math.sqrt(90))
    assert full["min_obstacle_distance_m"] is None
    assert full["rms_heading_error_rad"] == 0.01
    assert full["allocation"]["largest_limit_violation_N"] == pytest.approx(0.5 * 90**3)
    assert {"wall_time_s", "steps", "reached"}.isdisjoint(full)
    json.dumps(full, allow_nan=False)  # valid JSON


def test_transit_scenario_is_the_chart_at_one_ninetieth_with_lonlat_ends():
    scn = load_scenario(SCENARIOS / "oslofjord_transit.toml")
    chart = load_geojson(SCENARIOS / "oslofjord.geojson")
    assert scn.scale == 90 and scn.map_file is None
    assert len(scn.obstacles) == len(chart.obstacles)
    first = np.array(scn.obstacles[0])
    assert np.allclose(first, np.asarray(chart.obstacles[0].exterior.coords)[:-1] / 90)
    # start and goal were [lon, lat]: projected by the chart's projection, then divided
    ned = chart.projection.to_ned(np.array([[10.556356, 59.116364], [10.547337, 59.304873]]))
    assert np.allclose([scn.start, scn.goal], ned / 90, atol=1e-9)
    full_km = math.dist(scn.start, scn.goal) * 90 / 1e3
    assert full_km >= 20.0  # issue 15: a transit of at least 20 km at full scale
    assert scn.local_obstacles and scn.current != (0.0, 0.0)
    # a Scenario made from a scaled one is not scaled again
    again = Scenario(**{f: getattr(scn, f) for f in scn.__dataclass_fields__})
    assert again.obstacles == scn.obstacles and again.start == scn.start


def test_lonlat_ends_outside_the_globe_are_refused(tmp_path):
    doc = (SCENARIOS / "oslofjord_transit.toml").read_text()
    doc = doc.replace("start = [10.556356, 59.116364]", "start = [-177.8, -95.0]")
    path = tmp_path / "bad.toml"
    path.write_text(doc.replace('file = "oslofjord.geojson"',
                                f'file = "{SCENARIOS / "oslofjord.geojson"}"'))  # fmt: skip
    with pytest.raises(InputError, match=r"`voyage.start` = .* is not \[longitude, latitude\]"):
        load_scenario(path)


def test_model_scale_point_on_a_local_map_is_left_at_model_scale():
    world = Map(box(-900, -900, 900, 900), ())
    assert model_scale_point((3.0, -4.0), "voyage.start", world, 90) == (3.0, -4.0)


@pytest.mark.slow
def test_froude_scaled_oslofjord_transit_reaches_its_goal_with_the_hull_clear_of_land():
    # issue 15 item 5: global route, BINN, path, control and allocation on the 1:90 chart
    from autovoyage.sim.metrics import outline_distances
    from autovoyage.sim.voyage import simulate_voyage

    scn = load_scenario(SCENARIOS / "oslofjord_transit.toml")
    result = simulate_voyage(scn, progress=False)
    assert result.reached, result.reason
    import shapely

    route = shapely.LineString(result.route)
    assert all(route.intersects(shapely.Polygon(o)) for o in scn.local_obstacles)  # in the way
    d_static, _ = outline_distances(result, every=10)
    assert d_static > 0.0  # the hull outline never touches land or the unknown obstacles
    assert np.sum(np.linalg.norm(np.diff(result.eta[:2], axis=1), axis=0)) * 90 >= 20e3


def test_a_scaled_voyage_summary_gives_the_full_scale_figures_by_froude_similarity():
    from autovoyage.sim.report import summarize
    from autovoyage.sim.scenario import scenario_from_dict
    from autovoyage.sim.voyage import simulate_voyage

    scn = scenario_from_dict({"voyage": {"start": [0.0, 0.0], "goal": [6.0, 0.0]},
                              "planner": {"global": False, "cell": [1.0, 1.0]},
                              "map": {"scale": 90.0}})  # fmt: skip
    s = summarize(simulate_voyage(scn))
    full = s["full_scale"]
    assert full["scale"] == 90.0
    assert full["path_length_m"] == pytest.approx(90.0 * s["path_length_m"], rel=1e-12)
    assert full["sim_time_s"] == pytest.approx(90.0**0.5 * s["sim_time_s"], rel=1e-12)
    assert "wall_time_s" not in full
    assert "full_scale" not in summarize(simulate_voyage(scenario_from_dict(
        {"voyage": {"start": [0.0, 0.0], "goal": [6.0, 0.0]},
         "planner": {"global": False, "cell": [1.0, 1.0]}})))  # fmt: skip
