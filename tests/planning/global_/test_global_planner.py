"""Global planner: clearance held, inside the boundary, a route whenever one exists."""

import json

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st
from shapely.geometry import MultiPoint, Point, box

from autovoyage import InputError, NoPathError
from autovoyage.cli import main
from autovoyage.planning import GlobalPlanner, Map, load_geojson, plan_route
from autovoyage.planning.global_.clearance import ClearanceChecker
from autovoyage.planning.global_.waypoints import reduce_waypoints, remove_collinear

SIZE = 100.0


@st.composite
def maps_and_queries(draw):
    """3-10 convex polygons in a 100 m square, a clearance, and two free points."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(3, 10))
    polys = []
    for _ in range(200):
        if len(polys) == n:
            break
        centre = rng.uniform(10, 90, 2)
        hull = MultiPoint(centre + rng.uniform(-12, 12, (7, 2))).convex_hull
        if (
            hull.geom_type == "Polygon"
            and hull.area > 20
            and all(hull.distance(p) > 1 for p in polys)
        ):
            polys.append(hull)
    world = Map(box(0, 0, SIZE, SIZE), tuple(polys))
    clearance = draw(st.sampled_from([0.5, 2.0, 4.0]))
    pts = rng.uniform(2, SIZE - 2, (2, 2))
    return world, clearance, pts[0], pts[1]


def _free_space(world, c):
    # corners of 256 segments per turn: the polygon's edges lie within 7.5e-5 c of the circle
    grown = shapely.union_all([o.buffer(c, quad_segs=64) for o in world.obstacles])
    return world.boundary.buffer(-c, quad_segs=64).difference(grown)


def _connected(world, c, p0, pt):
    free = _free_space(world, c)
    parts = list(getattr(free, "geoms", [free]))
    return any(part.covers(Point(p0)) and part.covers(Point(pt)) for part in parts)


def _keeps_clearance(world, c, waypoints):
    line = shapely.LineString(waypoints)
    inside = world.boundary.buffer(-c * (1 + 1e-9)).covers(line) or c == 0
    far = all(line.distance(o) >= c * (1 - 1e-9) for o in world.obstacles)
    return inside and far


@given(case=maps_and_queries())
def test_route_keeps_clearance_and_exists_whenever_the_optimum_exists(case):
    # A route exists where p0 and pt share a part of the free space at a clearance 1e-3
    # larger (the reference's polygons and the planner's last resort, 2r = 2.0006 c, both fit
    # in that slack); none exists where they share none at a clearance 1e-3 smaller. In
    # between (a passage within 0.1 % of 2c wide) either answer is right.
    world, c, p0, pt = case
    margin = 1e-6
    free = _free_space(world, c * (1 + 1e-3))
    assume(free.buffer(-margin).covers(Point(p0)) and free.buffer(-margin).covers(Point(pt)))
    if not _connected(world, c * (1 - 1e-3), p0, pt):  # no clearance-respecting path at all
        with pytest.raises(NoPathError, match="no path"):
            plan_route(world, p0, pt, clearance=c)
        return
    if not _connected(world, c * (1 + 1e-3), p0, pt):
        try:
            route = plan_route(world, p0, pt, clearance=c)
        except NoPathError:
            return
    else:
        route = plan_route(world, p0, pt, clearance=c)
    np.testing.assert_allclose(route.waypoints[0], p0)
    np.testing.assert_allclose(route.waypoints[-1], pt)
    assert _keeps_clearance(world, c, route.waypoints)
    assert route.clearance >= c * (1 - 1e-9)
    assert route.length <= shapely.LineString(route.astar_path).length + 1e-9


# The random profile's counterexample (issue 15): the only way to the goal passes between
# obstacle 0's corner (68.47, 91.99) and the boundary y = 100, 8.008 m at c = 4 m, between 2c
# and 2r = 8.66 m: the roadmap's ridge there is pruned (its vertices lie nearer the boundary
# than the generators 4 m apart on it) and F's octagons close it.
PASSAGE_CASE = (
    [[[82.581466, 69.934288], [66.309456, 82.957598], [68.465936, 91.992118],
      [74.423096, 91.476818]],
     [[8.860068, 51.250365], [0.759245, 60.817297], [7.471054, 65.057227],
      [15.648455, 70.148424], [23.136902, 70.58872], [19.330147, 64.19332]],
     [[89.002414, 65.904862], [85.812792, 77.479603], [98.149923, 79.720079],
      [98.970716, 79.071845], [100.285445, 70.450799]],
     [[62.541617, 53.885723], [51.244809, 55.1089], [47.926989, 64.61699],
      [66.320115, 71.0728]],
     [[35.254934, 68.525527], [29.592871, 77.067765], [30.725954, 83.472794],
      [40.055264, 81.495984], [46.49436, 76.661893]],
     [[18.891229, 11.411564], [13.913485, 14.922048], [3.550945, 27.029472],
      [12.137117, 32.623615], [14.551083, 31.086475]],
     [[34.619063, 51.519803], [23.935379, 56.7709], [28.878181, 67.466385],
      [33.406408, 66.900721], [41.888797, 51.806398]]],
    (90.70077723577246, 16.06664183129141), (92.98153812492778, 95.36487284477315), 4.0,
)  # fmt: skip


def test_route_found_through_a_passage_between_2c_and_2r_wide():
    rings, p0, pt, c = PASSAGE_CASE
    world = Map(box(0, 0, SIZE, SIZE), tuple(shapely.Polygon(r) for r in rings))
    gap = (SIZE - c) - (world.obstacles[0].bounds[3] + c)  # of the clearance-c free space
    assert 0 < gap < 0.01  # the passage: 8.008 m wide, 2c = 8 m
    assert _connected(world, c, p0, pt)
    route = plan_route(world, p0, pt, clearance=c)
    assert _keeps_clearance(world, c, route.waypoints)
    assert route.waypoints[:, 1].max() > SIZE - c - gap  # it went through that passage


def test_research_without_violating_edges_when_the_roadmap_is_not_pruned():
    # The thesis' roadmap (only edges that cross obstacles removed) relies on Algorithm 2:
    # legs that violate the clearance are banned and A* searches again.
    world = Map.from_coordinates(
        [[[20, 20], [45, 20], [45, 48], [20, 48]], [[55, 20], [80, 20], [80, 48], [55, 48]],
         [[20, 52], [45, 52], [45, 80], [20, 80]], [[55, 52], [80, 52], [80, 80], [55, 80]]],
        boundary=[[0, 0], [100, 0], [100, 100], [0, 100]],
    )  # fmt: skip
    route = plan_route(world, (5, 50), (95, 50), clearance=3.0, prune=False)
    assert _keeps_clearance(world, 3.0, route.waypoints)


def test_collinear_removal_and_reduction_keep_clearance():
    world = Map.from_coordinates([[[40, 40], [60, 40], [60, 60], [40, 60]]],
                                 boundary=[[0, 0], [100, 0], [100, 100], [0, 100]])  # fmt: skip
    checker = ClearanceChecker(world, 5.0)
    wp = np.array([[10, 50], [20, 50.1], [30, 50.0], [35, 66], [65, 66], [90, 50]], float)
    # The first three are nearly collinear and far from the obstacle: merged.
    merged = remove_collinear(wp, checker)
    assert len(merged) == len(wp) - 2 or len(merged) == len(wp) - 1
    reduced = reduce_waypoints(wp, checker)
    assert checker.first_violation(reduced) is None and len(reduced) < len(wp)


@given(st.lists(st.tuples(st.floats(-10, 110), st.floats(-10, 110), st.floats(-10, 110),
                          st.floats(-10, 110)), min_size=1, max_size=30))
def test_a_leg_asked_again_gets_the_same_answer_as_the_vectorised_check(legs):
    """leg_ok answers from memory what it was asked before: every answer, first or
    repeated, equals legs_ok's for the same leg."""
    world = Map.from_coordinates([[[40, 40], [60, 40], [60, 60], [40, 60]]],
                                 boundary=[[0, 0], [100, 0], [100, 100], [0, 100]])  # fmt: skip
    checker = ClearanceChecker(world, 5.0)
    xy = np.array(legs, float)
    truth = checker.legs_ok(xy[:, :2], xy[:, 2:])
    for _ in range(2):  # the second pass is answered from memory
        assert [checker.leg_ok(r[:2], r[2:]) for r in xy] == truth.tolist()


@pytest.mark.parametrize(
    ("p0", "pt", "error", "match"),
    [
        ((50, 50), (90, 90), InputError, r"start `p0` = \(50, 50\) lies inside obstacle 0"),
        ((38, 50), (90, 90), InputError, r"start `p0` = \(38, 50\) is 2 m from an obstacle"),
        ((150, 50), (90, 90), InputError, r"start `p0` = \(150, 50\) lies outside the boundary"),
        ((10, 10), (50, 50), InputError, r"goal `pt` = \(50, 50\) lies inside obstacle 0"),
        ((10, 10), (90, 90), NoPathError, r"no path"),
    ],
)
def test_bad_queries_raise_clear_errors(p0, pt, error, match):
    # obstacle 0 in the middle; obstacle 1 is a closed ring around (90, 90)
    ring = box(80, 80, 99, 99).difference(box(85, 85, 95, 95))
    world = Map(box(0, 0, 100, 100), (box(40, 40, 60, 60), ring))
    with pytest.raises(error, match=match):
        plan_route(world, p0, pt, clearance=4.0)


def _write(tmp_path, features):
    path = tmp_path / "map.geojson"
    doc = {"type": "FeatureCollection", "autovoyage:frame": "local_ned", "features": features}
    path.write_text(json.dumps(doc))
    return path


def _feature(coords, role=None, kind="Polygon"):
    props = {"role": role} if role else {}
    return {
        "type": "Feature",
        "properties": props,
        "geometry": {"type": kind, "coordinates": coords},
    }


def test_geojson_boundary_multipolygon_and_default_margin(tmp_path):
    square = [[[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]]
    shifted = [[[20, 20], [30, 20], [30, 30], [20, 30], [20, 20]]]
    world = load_geojson(_write(tmp_path, [_feature([square, shifted], kind="MultiPolygon")]))
    assert len(world.obstacles) == 2
    assert world.boundary.bounds == (-10.0, -10.0, 40.0, 40.0)  # bounding box + 10 m
    bnd = [[[-5, -5], [50, -5], [50, 50], [-5, 50], [-5, -5]]]
    world = load_geojson(_write(tmp_path, [_feature(bnd, "boundary"), _feature(square)]))
    assert world.boundary.bounds == (-5.0, -5.0, 50.0, 50.0) and len(world.obstacles) == 1


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ("", r"is empty"),
        ("{not json", r"is not valid JSON"),
        ('{"type": "FeatureCollection", "features": []}', r"has no features"),
        (json.dumps({"type": "FeatureCollection", "autovoyage:frame": "local_ned",
                     "features": [_feature(
            [[[0, 0], [10, 10], [10, 0], [0, 10], [0, 0]]])]}),
         r"not a valid polygon: Self-intersection"),
    ],
)  # fmt: skip
def test_bad_map_files_raise_clear_errors(tmp_path, content, match):
    path = tmp_path / "bad.geojson"
    path.write_text(content)
    with pytest.raises(InputError, match=match):
        load_geojson(path)


def test_cli_plan_writes_route_json_and_plot(tmp_path, capsys):
    out = tmp_path / "plan"
    code = main(["plan", "scenarios/global_scenario1.geojson", "--start", "0,12", "--goal", "30,30",
                 "--out", str(out), "--json"])  # fmt: skip
    assert code == 0
    printed = json.loads(capsys.readouterr().out)
    saved = json.loads((out / "route.json").read_text())
    assert set(saved) == {"waypoints", "length", "clearance", "plan_time_s"}
    assert printed["waypoints"] == saved["waypoints"]
    assert saved["waypoints"][0] == [0.0, 12.0] and saved["waypoints"][-1] == [30.0, 30.0]
    assert saved["clearance"] >= 1.0 - 1e-9 and (out / "route.png").stat().st_size > 10_000


def test_cli_plan_bad_input_is_one_line_exit_one(tmp_path, capsys):
    code = main(["plan", "scenarios/global_scenario1.geojson", "--start", "7,8", "--goal", "30,30",
                 "--out", str(tmp_path)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 1 and err.startswith("autovoyage: error: start `p0` = (7, 8) lies inside")
    assert err.count("\n") == 1


def test_cli_plan_bad_point_format_is_usage_error():
    with pytest.raises(SystemExit) as exc:
        main(["plan", "x.geojson", "--start", "1;2", "--goal", "3,4"])
    assert exc.value.code == 2


@pytest.mark.parametrize(
    ("name", "p0", "pt"),
    [("global_scenario1", (0, 12), (30, 30)), ("global_scenario2", (0, 0), (50, 50))],
)
def test_thesis_scenarios_are_planned_with_clearance(name, p0, pt):
    world = load_geojson(f"scenarios/{name}.geojson")
    planner = GlobalPlanner(world, 1.0)
    route = planner.plan(p0, pt)
    assert _keeps_clearance(world, 1.0, route.waypoints)
    assert len(route.waypoints) < len(route.astar_path)


def test_route_plot_draws_at_most_plot_segments_of_a_roadmap():
    """A roadmap of millions of edges is drawn decimated (every k-th edge, said in the
    legend); a small one whole."""
    from autovoyage.planning.global_.plot import PLOT_SEGMENTS, _decimated

    many = np.zeros((5 * PLOT_SEGMENTS + 3, 2, 2))
    segs, label = _decimated(many, "roadmap")
    assert len(segs) <= PLOT_SEGMENTS and label == "roadmap (every 6th edge)"
    few = np.zeros((10, 2, 2))
    assert _decimated(few, "roadmap")[0] is few
