"""The current scenarios (issue 12, item 6) and the MC-Lab scenario (item 7): what they claim."""

import numpy as np
import pytest
from shapely.geometry import LineString, Polygon

from autovoyage.planning import GlobalPlanner, load_geojson
from autovoyage.planning.binn.grid import LocalGrid
from autovoyage.sim.scenario import load_scenario
from autovoyage.sim.voyage import simulate_voyage
from autovoyage.vessel import CSADParameters
from autovoyage.vessel.outline import hull_outline

# scenario -> relative bearing (deg, clockwise from the bow) the current comes from
CURRENTS = {"current_bow": 0.0, "current_beam": 90.0, "current_quarter": 135.0}


@pytest.fixture(scope="module", params=sorted(CURRENTS))
def current_scenario(request):
    return load_scenario(f"scenarios/{request.param}.toml")


def test_current_is_half_the_transit_speed_at_the_stated_bearing(current_scenario):
    scn = current_scenario
    world = load_geojson(scn.map_file)
    route = GlobalPlanner(world, scn.clearance).plan(np.array(scn.start), np.array(scn.goal))
    assert route.waypoints.shape == (2, 2)  # the main course is the one straight leg
    leg = route.waypoints[1] - route.waypoints[0]
    chi = np.arctan2(leg[1], leg[0])
    v_c = np.array(scn.current)  # NED velocity of the water
    assert np.linalg.norm(v_c) == pytest.approx(0.05, abs=1e-6)
    assert np.linalg.norm(v_c) == pytest.approx(scn.speed / 2, abs=1e-6)
    comes_from = np.arctan2(-v_c[1], -v_c[0])  # where the water comes from
    bearing = np.degrees(np.angle(np.exp(1j * (comes_from - chi))))
    assert bearing == pytest.approx(CURRENTS[scn.name], abs=1e-4)


def test_current_scenarios_share_map_voyage_and_planner(current_scenario):
    ref = load_scenario("scenarios/current_bow.toml")
    for key in ("map_file", "local_obstacles", "start", "goal", "heading", "speed",
                "use_global", "clearance", "cell", "local_area", "law", "dt"):  # fmt: skip
        assert getattr(current_scenario, key) == getattr(ref, key), key
    course = LineString([current_scenario.start, current_scenario.goal])
    assert all(Polygon(o).intersects(course) for o in current_scenario.local_obstacles)


@pytest.fixture(scope="module")
def mclab():
    return load_scenario("scenarios/mclab_fig9_10.toml")


def test_mclab_scenario_follows_the_thesis(mclab):
    basin = Polygon(mclab.boundary)
    x0, y0, x1, y1 = basin.bounds
    assert (x1 - x0, y1 - y0) == pytest.approx((40.0, 6.5))  # ch. 4: 40 m x 6.5 m
    assert np.hypot(*mclab.start) < 0.5 and mclab.goal == (7.0, 0.0)  # ch. 9.5
    assert mclab.law == "pid" and mclab.cell == (1.4, 0.5) and mclab.speed == 0.05
    assert mclab.coverage[1] == 4.5  # no pose measurement north of 4.5 m
    assert mclab.coverage[0] < x0 and mclab.coverage[2] < y0 and mclab.coverage[3] > y1


def test_mclab_local_frame_and_hull_at_every_cell_centre_fit_in_the_basin(mclab):
    basin = Polygon(mclab.boundary)
    grid = LocalGrid(np.array(mclab.start), np.array(mclab.goal), cell=mclab.cell,
                     width=mclab.local_area[0], extension=mclab.local_area[1])  # fmt: skip
    assert all(basin.contains(c) for c in grid.cell_boxes().ravel())
    centres = grid.centres().reshape(-1, 2)
    psi = np.arctan2(*(np.array(mclab.goal) - mclab.start)[::-1])
    eta = np.vstack([centres.T, np.full(len(centres), psi)])
    hulls = hull_outline(eta).transpose(2, 1, 0)  # (N, corners, 2)
    assert all(basin.contains(Polygon(h)) for h in hulls)
    assert CSADParameters().hull.beam / 2 < 3.25 - np.max(np.abs(centres[:, 1]))


def test_mclab_voyage_reaches_the_goal_dead_reckoning_past_4_5_m(mclab):
    r = simulate_voyage(mclab)
    assert r.reached, r.reason
    assert r.eta[0].max() > mclab.coverage[1] + 2.0  # the last 2 m without a pose measurement
    assert Polygon(mclab.boundary).contains(Polygon(hull_outline(r.eta[:, -1]).T))
