"""BINN local planner: path length against grid A* and fast marching, and its cost.

1. On the thesis-like scenarios (``scenarios/binn_u_shape.geojson``, ``binn_maze.geojson``),
   the BINN path (through cell centres) against 8-connected grid A* with octile costs on the
   same obstacle cells, and against the continuous geodesic distance from fast marching
   (``scikit-fmm``, a benchmark-only dependency). Writes heat maps to ``--out``.
2. Cost per Euler step, the numpy step and the fused C kernel side by side, on 50x50,
   200x200 and 400x400 grids, and per warm decision (``LocalPlanner.decide`` on a settled
   landscape; and after a moving obstacle has moved, when up to 100 steps re-settle it).

Run: ``.venv/bin/python benchmarks/bench_binn.py [--out out/binn]``.
Targets (issue 14): BINN path within 1.10x of grid A*; a 200x200 step at most 0.5 ms; a
warm decision at most 2 ms at 200x200. (Issue 4: a 200x200 step under 1 ms.)
FMM needs ``scikit-fmm`` (the ``bench`` extra); without it that column is left out.
"""

from __future__ import annotations

import argparse
import heapq
import json
import time
from pathlib import Path

import numpy as np
from shapely.geometry import box, shape

from autovoyage.planning.binn import LocalPlanner, MovingObstacle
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
    try:
        import skfmm
    except ImportError:
        return np.nan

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
        verdict = "met" if binn / astar <= 1.10 else "MISSED"
        print(f"  {name[5:]:<10}{binn:>8.1f}{astar:>9.1f}{fmm:>8.1f}{binn / astar:>9.3f}"
              f"{binn / fmm:>10.3f}{len(wp):>11d}   (<= 1.10x A*: {verdict})")  # fmt: skip
        plot_landscape(lp, wp, out / f"{name}.png", title=f"BINN, {name[5:]} scenario")


def _scene(n: int) -> tuple[np.ndarray, np.ndarray]:
    target = np.zeros((n, n), bool)
    target[n // 2, n - 1] = True
    obstacle = np.zeros((n, n), bool)
    obstacle[n // 4 : 3 * n // 4, n // 2] = True
    return target, obstacle


def costs() -> None:
    print("\ncost per Euler step (ms), the numpy step and the C kernel in the same run")
    print(f"  {'grid':<9}{'numpy':>9}{'C':>9}{'speed-up':>10}")
    for n in (50, 200, 400):
        per = {}
        for backend in ("numpy", "c"):
            net = ShuntingNetwork((n, n), (1.0, 1.0), backend=backend)
            net.set_inputs(*_scene(n))
            net.step(2 * n)
            reps = max(5, 2000 // n) * (4 if backend == "c" else 1)
            best = np.inf
            for _ in range(3):
                t0 = time.perf_counter()
                net.step(reps)
                best = min(best, (time.perf_counter() - t0) / reps)
            per[backend] = best
        verdict = "" if n != 200 else f"   (C <= 0.5 ms: {'met' if per['c'] <= 5e-4 else 'MISSED'})"
        print(f"  {n:>3}x{n:<5}{per['numpy'] * 1e3:>9.3f}{per['c'] * 1e3:>9.3f}"
              f"{per['numpy'] / per['c']:>9.1f}x{verdict}")  # fmt: skip


def decisions() -> None:
    print("\ncost of a warm decision at 200x200 (LocalPlanner, 1 m cells, wall across)")
    wall = box(100, -50, 101, 50)  # across the middle half
    lp = LocalPlanner([0, 0], [197, 0], cell=(1.0, 1.0), width=200, extension=1.5,
                      obstacles=[wall])  # fmt: skip
    assert lp.grid.shape == (200, 200), lp.grid.shape
    pos = lp.grid.centre(100, 10)
    lp.decide(pos, 0.0)
    reps = 200
    t0 = time.perf_counter()
    for _ in range(reps):
        lp.decide(pos, 0.0)
    warm = (time.perf_counter() - t0) / reps
    print(f"  settled landscape, static scene: {warm * 1e3:.3f} ms per decision "
          f"(<= 2 ms: {'met' if warm <= 2e-3 else 'MISSED'})")
    other = MovingObstacle([60.0, 40.0], np.pi, 0.5)
    times, steps = [], []
    for k in range(20):
        lp.set_moving_obstacles([other.moved(2.0 * k)], pos, 0.0)
        t0 = time.perf_counter()
        dec = lp.decide(pos, 0.0)
        times.append(time.perf_counter() - t0)
        steps.append(dec.steps)
    print(f"  a moving obstacle moved since the last decision: median {np.median(times) * 1e3:.1f}"
          f" ms ({np.median(steps):.0f} Euler steps to re-settle; not the 2 ms target's case)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/binn"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    scenarios(args.out)
    costs()
    decisions()
    print(f"\nheat maps in {args.out}/")


if __name__ == "__main__":
    main()
