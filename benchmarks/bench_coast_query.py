"""A second query on a real coastline (issue 15's target: <= 100 ms), on a warm planner.

The committed Oslofjord chart (``scenarios/oslofjord.geojson``) at 50 m clearance: ``--pairs``
random pairs of free points (seeded), each planned twice on one planner; the figure is the
second query's time (the roadmap built once, the query's own work only). Prints the median
and the largest.

Run: ``.venv/bin/python benchmarks/bench_coast_query.py [--pairs N] [--seed S]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from autovoyage.errors import InputError, NoPathError
from autovoyage.planning import GlobalPlanner, load_geojson

CHART = Path(__file__).resolve().parents[1] / "scenarios" / "oslofjord.geojson"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=12)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    world = load_geojson(CHART)
    planner = GlobalPlanner(world, 50.0)
    rng = np.random.default_rng(args.seed)
    x0, y0, x1, y1 = world.boundary.bounds
    points: list[np.ndarray] = []
    while len(points) < 2 * args.pairs:
        q = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
        try:
            planner.check_endpoints(q, q + 1.0)
        except InputError:
            continue
        points.append(q)
    times, lengths = [], []
    for a, b in zip(points[::2], points[1::2], strict=True):
        try:
            planner.plan(a, b)  # the first query of the pair
        except NoPathError:
            continue
        t0 = time.perf_counter()
        route = planner.plan(a, b)
        times.append(time.perf_counter() - t0)
        lengths.append(route.length)
    print(f"second query on the Oslofjord chart (50 m clearance), {len(times)} pairs: median "
          f"{np.median(times) * 1e3:.0f} ms, largest {max(times) * 1e3:.0f} ms (target 100 ms); "
          f"routes {sum(lengths) / 1e3:.1f} km in all")


if __name__ == "__main__":
    main()
