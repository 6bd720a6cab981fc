"""Global planner against the clearance-optimal route, before and after the refinement.

The optimum with clearance c is the shortest path around the obstacles buffered by c: a
visibility graph over the buffered polygons, computed by ``extremitypathfinder`` (a
benchmark-only dependency: ``pip install extremitypathfinder``). Buffers are 16-gons per
corner circumscribing the c-circle, so every reference route keeps the clearance too.

Side by side in one run, on the same queries: the roadmap route pulled taut (``refine=False``,
the planner before issue 15) and the same followed by the visibility refinement
(``refine=True``, the default). Route length over the optimum (median, worst), failures, the
roadmap's build time and the time per query once it is built (cached).

Maps: 50 convex polygons (15-60 m) and 200 (8-30 m) in a 1000 m square, 10 m clearance; with
``--chart FILE.geojson --clearance C`` also a chart (for example the committed coastline,
``scenarios/oslofjord.geojson`` at 50 m).

Run: ``.venv/bin/python benchmarks/bench_global_planner.py [--queries 20]``.
Targets (issue 15): median <= 1.03, worst <= 1.10, no failures.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import time
import warnings
from pathlib import Path

import numpy as np
import shapely
from random_maps import free_points, random_map

from autovoyage.errors import NoPathError
from autovoyage.planning import GlobalPlanner, load_geojson

CLEARANCE = 10.0
RESULTS = Path(__file__).resolve().parent / "results"


def visibility_environment(world, clearance):  # noqa: ANN001, ANN201
    from extremitypathfinder import PolygonEnvironment

    grown = [o.buffer(clearance / np.cos(np.pi / 16), quad_segs=4) for o in world.land()]
    union = shapely.union_all(grown)
    inner = world.boundary.exterior
    outer_poly = shapely.Polygon(inner).buffer(-clearance / np.cos(np.pi / 16), quad_segs=4)
    free = outer_poly.difference(union)
    env = PolygonEnvironment()
    # extremitypathfinder wants one boundary (ccw) and holes (cw): take the largest part of
    # the free space; queries in other parts have no route.
    part = max(getattr(free, "geoms", [free]), key=lambda g: g.area)
    part = shapely.geometry.polygon.orient(part, 1.0)
    outer = [tuple(p) for p in np.array(part.exterior.coords)[:-1]]
    holes = [[tuple(p) for p in np.array(h.coords)[:-1]] for h in part.interiors]
    env.store(outer, holes, validate=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env.prepare()
    return env


def reference_key(world, clearance: float, pts: np.ndarray) -> str:  # noqa: ANN001
    """SHA-256 of the map's polygons (WKB), the clearance and the query points."""
    h = hashlib.sha256(repr(float(clearance)).encode())
    polys = np.array([world.boundary, *world.obstacles], dtype=object)
    for blob in shapely.to_wkb(polys, byte_order=1):
        h.update(len(blob).to_bytes(8, "little"))
        h.update(blob)
    h.update(np.ascontiguousarray(pts, dtype=float).tobytes())
    return h.hexdigest()


def optimum(env, a, b) -> float:  # noqa: ANN001
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            _, length = env.find_shortest_path(tuple(a), tuple(b))
        except Exception:  # noqa: BLE001 - a query point outside its free space
            return np.nan
    return length if length is not None else np.nan


def run(name: str, world, clearance: float, queries: int, seed: int = 5) -> None:  # noqa: ANN001
    pts = free_points(world, 2 * queries, clearance, seed=seed)
    # the reference takes minutes on dense maps: its lengths are kept, keyed by the map's
    # content, the clearance and the query points
    key = reference_key(world, clearance, pts)
    store = RESULTS / f"optimum_{key[:16]}.json"
    if store.exists():
        ref, note = np.array(json.loads(store.read_text()), dtype=float), "kept from an earlier run"
    else:
        t0 = time.perf_counter()
        env = visibility_environment(world, clearance)
        ref = np.array([optimum(env, pts[2 * k], pts[2 * k + 1]) for k in range(queries)])
        note = f"visibility graph built and queried in {time.perf_counter() - t0:.1f} s"
        RESULTS.mkdir(exist_ok=True)
        store.write_text(json.dumps([None if np.isnan(v) else v for v in ref.tolist()]) + "\n")
    print(f"\n{name}: {queries} queries, clearance {clearance:g} m (reference: {note})")
    print(f"  {'planner':<28}{'median':>8}{'worst':>8}{'fail':>6}{'build s':>9}"
          f"{'query ms (median, max)':>26}")  # fmt: skip
    for label, refine in (("before: roadmap, taut", False), ("after: + visibility refine", True)):
        t0 = time.perf_counter()
        planner = GlobalPlanner(world, clearance, refine=refine, cache=None)
        build = time.perf_counter() - t0
        lengths, times, failures = [], [], 0
        for k in range(queries):
            t0 = time.perf_counter()
            try:
                lengths.append(planner.plan(pts[2 * k], pts[2 * k + 1]).length)
            except NoPathError:
                failures += 1
                lengths.append(np.nan)
            times.append(time.perf_counter() - t0)
        ratio = np.array(lengths) / ref
        print(f"  {label:<28}{np.nanmedian(ratio):8.3f}{np.nanmax(ratio):8.3f}{failures:6d}"
              f"{build:9.2f}{np.median(times) * 1e3:14.1f}, {max(times) * 1e3:.1f}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=20)
    parser.add_argument("--chart", help="also a GeoJSON chart")
    parser.add_argument("--clearance", type=float, default=50.0, help="on the chart (m)")
    parser.add_argument("--skip-random", action="store_true")
    parser.add_argument("--only-50", action="store_true", help="the 50-polygon map alone")
    args = parser.parse_args()
    if not args.skip_random:
        run("50 polygons", random_map(50, seed=3), CLEARANCE, args.queries)
        if args.only_50:
            return
        run("200 polygons", random_map(200, seed=3, radius=(8, 30), gap=22), CLEARANCE,
            args.queries)  # fmt: skip
    if args.chart:
        run(args.chart, load_geojson(args.chart), args.clearance, args.queries)


if __name__ == "__main__":
    main()
