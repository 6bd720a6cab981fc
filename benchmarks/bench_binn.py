"""BINN local planner: path length against grid A* and fast marching, and its cost.

1. On the thesis-like scenarios (``scenarios/binn_u_shape.geojson``, ``binn_maze.geojson``),
   the BINN path (through cell centres) against 8-connected grid A* with octile costs on the
   same obstacle cells, and against the continuous geodesic distance from fast marching
   (``scikit-fmm``, a benchmark-only dependency). Writes heat maps to ``--out``.
2. Cost per Euler step and per warm-started decision (100 steps) on 50x50, 200x200 and
   400x400 grids.

Run: ``.venv/bin/python benchmarks/bench_binn.py [--out out/binn]``.
Targets (issue 4): a 200x200 step under 1 ms; a warm-started decision in at most 100 steps.
"""

from __future__ import annotations

import argparse
import heapq
import json
import time
from pathlib import Path

import numpy as np
from shapely.geometry import shape

from autovoyage.planning.binn import LocalPlanner
from autovoyage.planning.binn.dynamics import ShuntingNetwork
from autovoyage.planning.binn.plot import plot_landscape


def grid_astar(free: np.ndarray, start: tuple, goal: tuple, cell: tuple) -> float:
    """Length (m) of the shortest 8-connected path (octile costs, no corner cutting)."""
    along, across = cell
    moves = [(di, dj, np.hypot(di * across, dj * along)) for di in (-1, 0, 1) for dj in (-1, 0, 1)
             if (di, dj) != (0, 0)]  # fmt: skip
    g = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, c = heapq.heappop(heap)
        if c == goal:
            return d
        if d > g[c]:
            continue
        for di, dj, w in moves:
            n = (c[0] + di, c[1] + dj)
            if not (0 <= n[0] < free.shape[0] and 0 <= n[1] < free.shape[1]) or not free[n]:
                continue
            if di and dj and not (free[c[0] + di, c[1]] and free[c[0], c[1] + dj]):
                continue
            if d + w < g.get(n, np.inf):
                g[n] = d + w
                heapq.heappush(heap, (d + w, n))
    return np.nan


def fmm_length(free: np.ndarray, start: tuple, goal: tuple, cell: tuple) -> float:
    import skfmm

    along, across = cell
    phi = np.ones(free.shape)
    phi[goal] = -1.0
    d = skfmm.distance(np.ma.MaskedArray(phi, ~free), dx=[across, along])
    return float(d[start])


def scenarios(out: Path) -> None:
    print("path length on the scenarios (m)")
    print(f"  {'scenario':<10}{'BINN':>8}{'grid A*':>9}{'FMM':>8}{'BINN/A*':>9}{'BINN/FMM':>10}"
          f"{'waypoints':>11}")  # fmt: skip
    for name in ("binn_u_shape", "binn_maze"):
        data = json.loads(Path(f"scenarios/{name}.geojson").read_text())
        spec, obstacles = data["autovoyage"], [shape(f["geometry"]) for f in data["features"]]
        lp = LocalPlanner(
            spec["start"], spec["goal"], cell=tuple(spec["cell"]), width=spec["width"],
            extension=spec["extension"], obstacles=obstacles,
        )  # fmt: skip
        wp = lp.plan_static(spec["start"], spec["heading"])
        binn = float(np.sum(np.linalg.norm(np.diff(wp, axis=0), axis=1)))
        free = ~lp.obstacle
        s, g = lp.grid.cell_of(np.array(spec["start"], float)), lp.target_cell
        astar = grid_astar(free, s, g, lp.grid.cell)
        fmm = fmm_length(free, s, g, lp.grid.cell)
        print(f"  {name[5:]:<10}{binn:>8.1f}{astar:>9.1f}{fmm:>8.1f}{binn / astar:>9.3f}"
              f"{binn / fmm:>10.3f}{len(wp):>11d}")  # fmt: skip
        plot_landscape(lp, wp, out / f"{name}.png", title=f"BINN, {name[5:]} scenario")


def costs() -> None:
    print("\ncost per Euler step and per warm-started decision")
    for n in (50, 200, 400):
        net = ShuntingNetwork((n, n), (1.0, 1.0))
        target = np.zeros((n, n), bool)
        target[n // 2, n - 1] = True
        obstacle = np.zeros((n, n), bool)
        obstacle[n // 4 : 3 * n // 4, n // 2] = True
        net.set_inputs(target, obstacle)
        net.step(2 * n)
        reps = max(5, 2000 // n)
        t0 = time.perf_counter()
        net.step(reps)
        per_step = (time.perf_counter() - t0) / reps
        verdict = "" if n != 200 else f" (target < 1 ms: {'met' if per_step < 1e-3 else 'MISSED'})"
        print(f"  {n:>3}x{n:<3} {per_step * 1e3:8.3f} ms/step{verdict}, "
              f"{100 * per_step * 1e3:8.1f} ms per decision (100 steps)")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/binn"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    scenarios(args.out)
    costs()
    print(f"\nheat maps in {args.out}/")


if __name__ == "__main__":
    main()
