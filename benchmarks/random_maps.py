"""Random maps of non-overlapping convex polygons in a square, and free query points."""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPoint, Point, box

from autovoyage.planning import Map


def random_map(n_polygons: int, *, size: float = 1000.0, seed: int = 0, gap: float = 25.0) -> Map:
    """``n_polygons`` convex polygons (hulls of random points) at least ``gap`` m apart."""
    rng = np.random.default_rng(seed)
    polys: list = []
    attempts = 0
    while len(polys) < n_polygons:
        attempts += 1
        if attempts > 200 * n_polygons:
            raise RuntimeError("could not place the polygons; lower n_polygons or gap")
        centre = rng.uniform(0.08 * size, 0.92 * size, 2)
        radius = rng.uniform(0.015, 0.06) * size
        pts = centre + rng.uniform(-radius, radius, (8, 2))
        hull = MultiPoint(pts).convex_hull
        if hull.geom_type != "Polygon" or hull.area < 0.2 * radius**2:
            continue
        if any(hull.distance(p) < gap for p in polys):
            continue
        polys.append(hull)
    return Map(box(0, 0, size, size), tuple(polys))


def free_points(world: Map, n: int, clearance: float, *, seed: int = 1) -> np.ndarray:
    """``n`` points at least ``2 clearance`` from every obstacle and the boundary."""
    rng = np.random.default_rng(seed)
    minx, miny, maxx, maxy = world.boundary.bounds
    union = shapely.union_all(world.obstacles)
    out = []
    while len(out) < n:
        p = rng.uniform([minx, miny], [maxx, maxy])
        pt = Point(p)
        if (
            union.distance(pt) > 2 * clearance
            and world.boundary.exterior.distance(pt) > 2 * clearance
        ):
            out.append(p)
    return np.array(out)
