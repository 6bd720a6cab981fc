"""Global planner against the clearance-optimal route, side by side on random maps.

The optimum with clearance c is the shortest path around the obstacles buffered by c: a
visibility graph over the buffered polygons, computed by ``extremitypathfinder`` (a
benchmark-only dependency: ``pip install extremitypathfinder``). Buffers are 16-gons per
corner circumscribing the c-circle, so every reference route keeps the clearance too.

For maps of 50 and of 128 convex polygons in a 1000 m square, 10 m clearance, 20 queries
each: route length over the optimum (median, worst), failures, and time per query with the
roadmap built for that query, against building and querying the visibility graph.

Run: ``.venv/bin/python benchmarks/bench_global_planner.py [--queries 20]``.
Targets (issue 3): median <= 1.05, worst <= 1.15, no failures, < 50 ms per query on the
50-polygon map, at least 10x faster than the visibility graph.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
import shapely
from random_maps import free_points, random_map

from autovoyage.errors import NoPathError
from autovoyage.planning import GlobalPlanner

CLEARANCE = 10.0


def visibility_environment(world, clearance):  # noqa: ANN001, ANN201
    from extremitypathfinder import PolygonEnvironment

    grown = [o.buffer(clearance / np.cos(np.pi / 16), quad_segs=4) for o in world.obstacles]
    union = shapely.union_all(grown)
    holes = []
    for g in getattr(union, "geoms", [union]):
        ring = np.array(g.exterior.coords)[:-1]
        if shapely.LinearRing(ring).is_ccw:
            ring = ring[::-1]  # holes clockwise
        holes.append([tuple(p) for p in ring])
    minx, miny, maxx, maxy = world.boundary.bounds
    c = clearance
    outer = [(minx + c, miny + c), (maxx - c, miny + c), (maxx - c, maxy - c), (minx + c, maxy - c)]
    env = PolygonEnvironment()
    env.store(outer, holes, validate=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env.prepare()
    return env


def run(n_polygons: int, queries: int) -> None:
    world = random_map(n_polygons, seed=3)
    pts = free_points(world, 2 * queries, CLEARANCE, seed=5)
    ours, failures, lengths = [], 0, []
    for k in range(queries):
        a, b = pts[2 * k], pts[2 * k + 1]
        t0 = time.perf_counter()
        planner = GlobalPlanner(world, CLEARANCE)  # roadmap included in every query
        try:
            route = planner.plan(a, b)
        except NoPathError:
            failures += 1
            route = None
        ours.append(time.perf_counter() - t0)
        lengths.append(route.length if route is not None else np.nan)
    t0 = time.perf_counter()
    env = visibility_environment(world, CLEARANCE)
    prepare = time.perf_counter() - t0
    optimum, query_times = [], []
    for k in range(queries):
        a, b = pts[2 * k], pts[2 * k + 1]
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _, length = env.find_shortest_path(tuple(a), tuple(b))
        query_times.append(time.perf_counter() - t0)
        optimum.append(length if length is not None else np.nan)
    ratio = np.array(lengths) / np.array(optimum)
    ours_ms = np.median(ours) * 1e3
    vis_ms = (prepare + np.median(query_times)) * 1e3
    print(f"\n{n_polygons} polygons, {queries} queries, clearance {CLEARANCE:g} m")
    print(f"  length / optimum: median {np.nanmedian(ratio):.3f} (target <= 1.05), "
          f"worst {np.nanmax(ratio):.3f} (target <= 1.15), failures {failures}")  # fmt: skip
    print(f"  ours, per query with its roadmap: median {ours_ms:.1f} ms, max "
          f"{max(ours) * 1e3:.1f} ms")  # fmt: skip
    print(f"  visibility graph: build {prepare * 1e3:.0f} ms + query "
          f"{np.median(query_times) * 1e3:.1f} ms")  # fmt: skip
    print(
        f"  speed-up, ours vs building and querying the visibility graph: {vis_ms / ours_ms:.0f}x"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=20)
    args = parser.parse_args()
    for n in (50, 128):
        run(n, args.queries)


if __name__ == "__main__":
    main()
