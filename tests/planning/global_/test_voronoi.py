"""Roadmap: the Delaunay dual is scipy's Voronoi diagram; the fast pruning is the exact one."""

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import Voronoi
from shapely.geometry import MultiPoint, box

from autovoyage import InputError
from autovoyage.planning import GlobalPlanner, Map
from autovoyage.planning.global_ import voronoi
from autovoyage.planning.global_.clearance import ClearanceChecker
from autovoyage.planning.global_.voronoi import (
    _generators,
    _voronoi,
    build_roadmap,
    generator_bound,
)


def _ridge_set(segments):
    seg = segments[np.isfinite(segments).all(axis=(1, 2))]
    seg = seg[np.linalg.norm(seg[:, 0] - seg[:, 1], axis=1) > 1e-9]  # co-circular: zero length
    return {tuple(np.round(np.sort(np.round(s, 6), axis=0).ravel(), 5)) for s in seg}


@given(seed=st.integers(0, 2**32 - 1), grid=st.booleans())
def test_delaunay_dual_has_the_finite_ridges_of_scipys_voronoi(seed, grid):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 100, (int(rng.integers(10, 300)), 2))
    if grid:  # co-circular generators, as a densified square's
        pts = np.vstack([pts, 200 + 3.0 * np.indices((8, 8)).reshape(2, -1).T])
    verts, ridges, sites = _voronoi(pts)
    vor = Voronoi(pts)
    finite = np.array([r for r in vor.ridge_vertices if -1 not in r])
    assert _ridge_set(verts[ridges]) == _ridge_set(vor.vertices[finite])
    # each ridge is equidistant from its site and the site's Delaunay partner
    ok = np.isfinite(verts[ridges]).all(axis=(1, 2))
    mid = verts[ridges[ok]].mean(axis=1)
    d_site = np.linalg.norm(mid - pts[sites[ok]], axis=1)
    d_all = np.min(np.linalg.norm(mid[:, None] - pts[None], axis=2), axis=1)
    assert np.allclose(d_site, d_all, rtol=1e-6, atol=1e-6)


@st.composite
def maps(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    polys = []
    for _ in range(100):
        if len(polys) == draw(st.integers(3, 12)):
            break
        hull = MultiPoint(rng.uniform(10, 90, 2) + rng.uniform(-12, 12, (7, 2))).convex_hull
        if hull.geom_type == "Polygon" and hull.area > 20:
            polys.append(hull)
    boundary = box(0, 0, 100, 100)
    if draw(st.booleans()):  # an island drawn as a hole of the boundary
        boundary = boundary.difference(box(2, 2, 8, 8))
    return Map(boundary, tuple(polys)), draw(st.sampled_from([0.5, 2.0, 4.0, 7.0]))


@given(case=maps())
def test_pruned_roadmap_keeps_exactly_the_ridges_the_exact_clearance_test_keeps(case):
    # the ridges decided by their distance to their own generators (most of them) are
    # decided as the outline test decides them
    world, c = case
    roadmap = build_roadmap(world, c)
    verts, ridges, _ = _voronoi(_generators(world, min(max(c, 0.1), 2.0)))
    seg = verts[ridges]
    ok = np.isfinite(seg).all(axis=(1, 2))
    ok[ok] = ClearanceChecker(world, c).legs_ok(seg[ok, 0], seg[ok, 1])
    kept = np.sort(np.round(roadmap.nodes[roadmap.edges].reshape(-1, 4), 9), axis=0)
    assert np.array_equal(kept, np.sort(np.round(seg[ok].reshape(-1, 4), 9), axis=0))
    lines = shapely.linestrings(roadmap.nodes[roadmap.edges])
    land = shapely.union_all(world.land())
    assert np.all(shapely.distance(lines, land) >= c * (1 - 1e-9))


@given(seed=st.integers(0, 2**32 - 1), spacing=st.floats(0.05, 5.0))
def test_generator_bound_is_an_upper_bound(seed, spacing):
    """The cheap count never falls below the generators the roadmap is built from."""
    rng = np.random.default_rng(seed)
    obstacles = tuple(shapely.Point(rng.uniform(10, 90, 2)).buffer(rng.uniform(0.5, 4),
                                                                   int(rng.integers(1, 16)))
                      for _ in range(int(rng.integers(0, 8))))  # fmt: skip
    world = Map(box(0, 0, 100, 100), tuple(o for o in obstacles if o.is_valid))
    assert generator_bound(world, spacing) >= len(_generators(world, spacing))


def test_a_map_too_detailed_is_refused_before_any_work(monkeypatch):
    """Beyond MAX_GENERATORS the planner and build_roadmap refuse at once, naming the counts;
    at the limit the same map is planned on."""
    world = Map(box(0, 0, 100, 100), (shapely.Point(50, 50).buffer(10, 256),))
    count = generator_bound(world, 1.0)
    monkeypatch.setattr(voronoi, "MAX_GENERATORS", count - 1)
    with pytest.raises(InputError, match=r"too detailed.*1,0\d\d vertices.*more than"):
        build_roadmap(world, 1.0)
    with pytest.raises(InputError, match="too detailed"):
        GlobalPlanner(world, 1.0, cache=None)
    monkeypatch.setattr(voronoi, "MAX_GENERATORS", count)
    assert len(GlobalPlanner(world, 1.0, cache=None).roadmap.edges) > 0
