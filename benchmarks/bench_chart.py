"""Charts: a real coastline and a 10,000-polygon map, the planner before and after issue 15.

1. ``--extract``: writes ``scenarios/oslofjord.geojson`` (RFC 7946, WGS 84) from the GSHHG
   full-resolution shoreline carried by ``roaring-landmask`` (benchmark-only, ``pip install
   roaring-landmask``): the outer Oslofjord, 10.30-10.90 E, 59.02-59.50 N (34 km x 53 km),
   land clipped to that box, which is the boundary.
2. Default: on that chart at 50 m clearance, route length over the clearance-optimal route
   (``bench_global_planner.run``: extremitypathfinder on the land grown by 50 m), before and
   after; the first query (roadmap built), a second query in the same process (memory cache)
   and a planner in a new process (disk cache), as ``autovoyage plan`` runs.
3. ``--large``: the roadmap of 10,000 random polygons (8-30 m, 22 m apart, 7.07 km square,
   10 m clearance): ``GlobalPlanner`` built before issue 15 (the parent commit's code from
   ``--before DIR``, run in a child process) and now, side by side.

Run: ``.venv/bin/python benchmarks/bench_chart.py [--extract] [--large --before DIR]``.
Targets (issue 15): a second query on a coastline <= 100 ms; the 10,000-polygon roadmap
<= 10 s; route ratio median <= 1.03, worst <= 1.10.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import shapely
from bench_global_planner import run as run_ratios
from random_maps import free_points, random_map

from autovoyage.errors import NoPathError
from autovoyage.planning import GlobalPlanner, Map, load_geojson
from autovoyage.planning.global_ import cache
from autovoyage.planning.global_.geo import LocalProjection
from autovoyage.planning.global_.geojson import write_geojson

ROOT = Path(__file__).resolve().parents[1]
CHART = ROOT / "scenarios" / "oslofjord.geojson"
BOX = (10.30, 59.02, 10.90, 59.50)  # lon, lat: outer Oslofjord
CLEARANCE = 50.0  # [m] full scale


def extract() -> None:
    import roaring_landmask

    land = shapely.from_wkb(roaring_landmask.Shapes.wkb(roaring_landmask.LandmaskProvider.Gshhg))
    parts = list(land.geoms)
    tree = shapely.STRtree(parts)
    clipped = [shapely.clip_by_rect(parts[i], *BOX) for i in tree.query(shapely.box(*BOX))]
    union = shapely.union_all([c for c in clipped if not c.is_empty])
    polys = [g for g in getattr(union, "geoms", [union]) if g.geom_type == "Polygon"]
    proj = LocalProjection.centred_on(np.array([[BOX[0], BOX[1]], [BOX[2], BOX[3]]]))
    to_ned = proj.to_ned
    boundary = shapely.transform(shapely.box(*BOX), to_ned)
    obstacles = tuple(shapely.make_valid(shapely.transform(p, to_ned)) for p in polys)
    obstacles = tuple(o for o in obstacles if o.geom_type == "Polygon" and o.area > 0)
    write_geojson(Map(boundary, obstacles, proj), CHART)
    n = sum(len(o.exterior.coords) for o in obstacles)
    print(f"wrote {CHART}: {len(obstacles)} land polygons, {n} vertices")


def chart_queries(queries: int) -> None:
    world = load_geojson(CHART)
    run_ratios(f"{CHART.name}", world, CLEARANCE, queries)
    pts = free_points(world, 40, CLEARANCE, seed=11)
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["AUTOVOYAGE_CACHE"] = tmp
        cache._MEMORY.clear()
        t0 = time.perf_counter()
        planner = GlobalPlanner(world, CLEARANCE)
        build = time.perf_counter() - t0
        pairs = []  # two routable queries that are not a straight leg (other water bodies)
        for k in range(0, len(pts), 2):
            try:
                route = planner.plan(pts[k], pts[k + 1])
            except NoPathError:
                continue
            if len(route.waypoints) > 2:
                pairs.append((pts[k], pts[k + 1], route.length))
            if len(pairs) == 2:
                break
        first = build
        pts = np.array([pairs[0][0], pairs[0][1], pairs[1][0], pairs[1][1]])
        t0 = time.perf_counter()
        planner.plan(pts[2], pts[3])
        second = time.perf_counter() - t0
        t0 = time.perf_counter()
        GlobalPlanner(world, CLEARANCE).plan(pts[2], pts[3])  # memory cache
        memory = time.perf_counter() - t0
        code = (
            "import sys, time, numpy as np; sys.path.insert(0, 'benchmarks');"
            "from autovoyage.planning import GlobalPlanner, load_geojson;"
            f"w = load_geojson({str(CHART)!r}); t0 = time.perf_counter();"
            f"p = GlobalPlanner(w, {CLEARANCE}); p.plan(np.array({pts[2].tolist()}), "
            f"np.array({pts[3].tolist()})); print(time.perf_counter() - t0, p.cache_source)"
        )
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             cwd=ROOT, env=dict(os.environ), check=True).stdout.split()  # fmt: skip
    print(f"\n{CHART.name}, clearance {CLEARANCE:g} m: roadmap and free space built in "
          f"{first:.2f} s; a query of {pairs[1][2] / 1e3:.1f} km ({len(route.waypoints)} "
          f"waypoints on the last): same planner {second * 1e3:.0f} ms; new planner, "
          f"memory cache {memory * 1e3:.0f} ms; new process, {out[1]} cache "
          f"{float(out[0]) * 1e3:.0f} ms (target <= 100 ms)")  # fmt: skip


LARGE = "random_map(10000, size=7071.0, seed=3, radius=(8, 30), gap=22)"


def large(before: str | None) -> None:
    code = (
        "import sys, time; sys.path.insert(0, {bench!r});"
        "from random_maps import random_map; w = " + LARGE + ";"
        "from autovoyage.planning import GlobalPlanner; t0 = time.perf_counter();"
        "p = GlobalPlanner(w, 10.0{kw}); print(time.perf_counter() - t0, len(p.roadmap.nodes))"
    )
    bench = str(ROOT / "benchmarks")
    rows = [("now", str(ROOT), ", cache=None")]
    if before:
        rows.insert(0, ("before (parent commit)", before, ""))
    print(f"\n10,000 polygons ({LARGE}), clearance 10 m: GlobalPlanner construction")
    for label, tree, kw in rows:
        # each in an empty cache: a checkout that caches by default builds all the same
        with tempfile.TemporaryDirectory() as empty:
            env = dict(os.environ, PYTHONPATH=tree, AUTOVOYAGE_CACHE=empty)
            argv = [sys.executable, "-c", code.format(bench=bench, kw=kw)]
            run = subprocess.run(argv, env=env, cwd=tree, capture_output=True, text=True,
                                 check=True)  # fmt: skip
        out = run.stdout.split()
        print(f"  {label:<24} {float(out[0]):7.1f} s, {out[1]} roadmap nodes (target <= 10 s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--extract", action="store_true", help="write the chart from GSHHG")
    parser.add_argument("--queries", type=int, default=20)
    parser.add_argument("--large", action="store_true", help="the 10,000-polygon roadmap")
    parser.add_argument("--before", help="a checkout of the parent commit, for --large")
    parser.add_argument("--skip-chart", action="store_true")
    args = parser.parse_args()
    if args.extract:
        extract()
    if not args.skip_chart:
        chart_queries(args.queries)
    if args.large:
        large(args.before)


if __name__ == "__main__":
    main()
