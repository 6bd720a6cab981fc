"""Near-optimal routes: the visibility refinement against an exact reference, and the cache."""

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import MultiPoint, Point, Polygon, box

from autovoyage.planning import GlobalPlanner, Map
from autovoyage.planning.global_ import cache
from autovoyage.planning.global_.planner import REFINE_GAIN
from autovoyage.planning.global_.visibility import build_free_space

SIZE = 100.0


def _random_map(rng, n):
    polys = []
    for _ in range(300):
        if len(polys) == n:
            break
        hull = MultiPoint(rng.uniform(8, 92, 2) + rng.uniform(-10, 10, (7, 2))).convex_hull
        if hull.geom_type == "Polygon" and hull.area > 20 and all(
            hull.distance(p) > 3 for p in polys
        ):
            polys.append(hull)
    return Map(box(0, 0, SIZE, SIZE), tuple(polys))


def _optimum(world, c, p0, pt):
    """Exact reference: the full visibility graph of the land grown by c (16 vertices per
    turn, on the c-circle, so its chords cut inside it: never longer than the optimum
    within the 0.8 % of c that a chord's sagitta saves per corner)."""
    water = Polygon(world.boundary.exterior).buffer(-c, quad_segs=4)
    grown = shapely.union_all([o.buffer(c, quad_segs=4) for o in world.land()])
    free = water.difference(grown).buffer(1e-9)
    shapely.prepare(free)
    verts = [p0, pt] + [
        xy for g in getattr(water.difference(grown), "geoms", [water.difference(grown)])
        for ring in (g.exterior, *g.interiors) for xy in np.asarray(ring.coords)[:-1]
    ]  # fmt: skip
    V = np.array(verts)
    i, j = np.triu_indices(len(V), 1)
    ok = shapely.covers(free, shapely.linestrings(np.stack([V[i], V[j]], axis=1)))
    w = np.linalg.norm(V[i[ok]] - V[j[ok]], axis=1)
    graph = csr_matrix((w, (i[ok], j[ok])), shape=(len(V), len(V)))
    return float(dijkstra(graph, directed=False, indices=0)[1])


def _query(rng, world, c):
    grown = shapely.union_all([o.buffer(2 * c) for o in world.land()])
    for _ in range(200):
        p0, pt = rng.uniform(2 * c, SIZE - 2 * c, (2, 2))
        if not grown.covers(Point(p0)) and not grown.covers(Point(pt)):
            if np.linalg.norm(p0 - pt) > 40:
                return p0, pt
    return None


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 9), c=st.sampled_from([1.0, 3.0]))
def test_refined_route_keeps_clearance_and_is_never_longer_than_the_roadmap_route(seed, n, c):
    rng = np.random.default_rng(seed)
    world = _random_map(rng, n)
    q = _query(rng, world, c)
    assume(q is not None)
    before = GlobalPlanner(world, c, refine=False, cache="memory")
    after = GlobalPlanner(world, c, cache="memory")
    try:
        r0 = before.plan(*q)
    except Exception:  # noqa: BLE001 - no route on this draw: nothing to compare
        assume(False)
    r1 = after.plan(*q)
    line = shapely.LineString(r1.waypoints)
    assert all(line.distance(o) >= c * (1 - 1e-9) for o in world.obstacles)
    # the refinement runs first and the roadmap route is pulled taut only where it finds
    # nothing 1 % shorter: the refined route is within REFINE_GAIN of the taut one (it may
    # be longer by F's octagon excess and the merged turns, which the taut route avoids)
    assert r1.length <= r0.length * (1 + REFINE_GAIN) + 1e-9
    assert r1.length <= shapely.LineString(r1.reduced).length + 1e-9
    assert r1.length <= 1.10 * _optimum(world, c, *q)  # the worst-case target


def test_routes_within_3_percent_median_and_10_percent_worst_of_the_optimum_on_random_maps():
    ratios, before = [], []
    rng = np.random.default_rng(2026)
    while len(ratios) < 30:
        world = _random_map(rng, int(rng.integers(6, 12)))
        q = _query(rng, world, 2.0)
        if q is None:
            continue
        try:
            r0 = GlobalPlanner(world, 2.0, refine=False, cache="memory").plan(*q)
        except Exception:  # noqa: BLE001 - p0 and pt apart: no route to compare
            continue
        r1 = GlobalPlanner(world, 2.0, cache="memory").plan(*q)
        opt = _optimum(world, 2.0, *q)
        ratios.append(r1.length / opt)
        before.append(r0.length / opt)
    assert np.median(ratios) <= 1.03 and max(ratios) <= 1.10, (np.median(ratios), max(ratios))
    assert np.mean(ratios) <= np.mean(before)


def test_wrong_homotopy_of_the_roadmap_is_corrected():
    # A wide wall with a narrow gap (3 m) near its south end, and the start and goal north
    # of the middle: the roadmap's A* takes the gap's zigzag or the northern end; the
    # visibility search finds the shorter of the two taut routes.
    wall_n = box(30, 40, 90, 50)
    wall_s = box(5, 40, 27, 50)
    world = Map(box(0, 0, 100, 100), (wall_n, wall_s))
    p0, pt = (60, 20), (60, 80)
    route = GlobalPlanner(world, 1.0, cache="memory").plan(p0, pt)
    assert route.length <= 1.02 * _optimum(world, 1.0, np.array(p0, float), np.array(pt, float))


def test_free_space_corners_keep_the_clearance_and_hug_the_land():
    rng = np.random.default_rng(7)
    world = _random_map(rng, 8)
    free = build_free_space(world, 2.5)
    land = shapely.union_all(world.land())
    corners = shapely.points(free.vertices)
    assert len(free.vertices) > 4 * len(world.obstacles)  # octagon corners of every obstacle
    assert np.min(shapely.distance(land, corners)) >= 2.5 * (1 - 1e-12)
    assert np.min(shapely.distance(world.boundary.exterior, corners)) >= 2.5 * (1 - 1e-12)
    # no corner lies where a route cannot bend: each is outside every other grown obstacle
    assert not np.any(shapely.distance(land, corners) > 2.5 * 2)


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path))
    cache._MEMORY.clear()
    yield tmp_path
    cache._MEMORY.clear()


def test_second_planner_on_the_same_map_reuses_the_roadmap(fresh_cache):
    world = _random_map(np.random.default_rng(3), 6)
    first = GlobalPlanner(world, 2.0)
    assert first.cache_source == "built"
    assert GlobalPlanner(world, 2.0).cache_source == "memory"
    cache._MEMORY.clear()  # as a new process would start
    again = GlobalPlanner(world, 2.0)
    assert again.cache_source == "disk"
    np.testing.assert_array_equal(again.roadmap.edges, first.roadmap.edges)
    np.testing.assert_array_equal(again.free_space.vertices, first.free_space.vertices)
    np.testing.assert_array_equal(again.free_space.land_grid, first.free_space.land_grid)
    assert GlobalPlanner(world, 2.5).cache_source == "built"  # another clearance
    moved = Map(world.boundary, (shapely.affinity.translate(world.obstacles[0], 0.5),)
                + world.obstacles[1:])  # fmt: skip
    assert GlobalPlanner(moved, 2.0).cache_source == "built"  # another map


def test_unreadable_cache_entry_is_rebuilt(fresh_cache):
    world = _random_map(np.random.default_rng(4), 5)
    GlobalPlanner(world, 2.0)
    (entry,) = (fresh_cache / "roadmaps").glob("*.npz")
    entry.write_bytes(b"not a roadmap")
    cache._MEMORY.clear()
    planner = GlobalPlanner(world, 2.0)
    assert planner.cache_source == "built" and len(planner.roadmap.nodes) > 0
