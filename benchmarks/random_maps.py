"""Random maps of non-overlapping convex polygons in a square, and free query points."""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPoint, Point, box

from autovoyage.planning import Map


def random_map(
    n_polygons: int, *, size: float = 1000.0, seed: int = 0, gap: float = 25.0,
    radius: tuple[float, float] | None = None,
) -> Map:  # fmt: skip
    """``n_polygons`` convex polygons (hulls of random points) at least ``gap`` m apart.

    ``radius`` (m) bounds each polygon's half-width; default 1.5-6 % of ``size``. Placement
    checks only the polygons in nearby cells of a grid, so 10,000 polygons take seconds.
    """
    rng = np.random.default_rng(seed)
    r_lo, r_hi = radius if radius is not None else (0.015 * size, 0.06 * size)
    cell = 2 * np.sqrt(2) * r_hi + gap  # polygons that could touch share or neighbour a cell
    grid: dict[tuple[int, int], list[int]] = {}
    polys: list = []
    attempts = 0
    while len(polys) < n_polygons:
        attempts += 1
        if attempts > 200 * n_polygons:
            raise RuntimeError("could not place the polygons; lower n_polygons or gap")
        centre = rng.uniform(0.08 * size, 0.92 * size, 2)
        r = rng.uniform(r_lo, r_hi)
        pts = centre + rng.uniform(-r, r, (8, 2))
        hull = MultiPoint(pts).convex_hull
        if hull.geom_type != "Polygon" or hull.area < 0.2 * r**2:
            continue
        gi, gj = int(centre[0] // cell), int(centre[1] // cell)
        cells = [(gi + di, gj + dj) for di in (-1, 0, 1) for dj in (-1, 0, 1)]
        near = [k for key in cells for k in grid.get(key, [])]
        if any(hull.distance(polys[k]) < gap for k in near):
            continue
        grid.setdefault((gi, gj), []).append(len(polys))
        polys.append(hull)
    return Map(box(0, 0, size, size), tuple(polys))


def free_points(world: Map, n: int, clearance: float, *, seed: int = 1) -> np.ndarray:
    """``n`` points at least ``2 clearance`` from every obstacle and the boundary."""
    rng = np.random.default_rng(seed)
    minx, miny, maxx, maxy = world.boundary.bounds
    land = world.land()
    tree = shapely.STRtree(land) if land else None
    out = []
    while len(out) < n:
        p = rng.uniform([minx, miny], [maxx, maxy])
        pt = Point(p)
        if not world.boundary.covers(pt) or world.boundary.exterior.distance(pt) <= 2 * clearance:
            continue
        if tree is not None and len(tree.query(pt, predicate="dwithin", distance=2 * clearance)):
            continue
        out.append(p)
    return np.array(out)
