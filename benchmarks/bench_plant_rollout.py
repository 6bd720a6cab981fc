"""Open-water manoeuvre of CSAD, the same RK4 steps three ways, timed side by side.

1. ``casadi``: a Python loop calling the CasADi SX step function;
2. ``c-step``: a Python loop calling the generated C step through ``Function.buffer()``;
3. ``c``: the generated C rollout (``mapaccum``, 1000 steps per call).

Run: ``.venv/bin/python benchmarks/bench_plant_rollout.py [--steps N] [--repeat R]``.
Targets (issue 2): ``c`` at least 100x faster than ``casadi``, and within 3x of 0.1 us/step.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from autovoyage import simulate_open_water
from autovoyage.sim import default_manoeuvre


def _time(backend: str, U: np.ndarray, repeat: int) -> tuple[float, np.ndarray]:
    x0 = np.zeros(6)
    simulate_open_water(x0, U[:, :10], backend=backend)  # load and warm up
    best, result = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = simulate_open_water(x0, U, v_c=[0.01, 0.01], backend=backend)
        best = min(best, time.perf_counter() - t0)
    return best, result.x


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    dt = 0.02
    U = default_manoeuvre(args.steps * dt, dt)
    n = U.shape[1]
    rows = {}
    repeats = {"casadi": 1, "c-step": max(1, args.repeat // 2), "c": args.repeat}
    for backend, repeat in repeats.items():
        rows[backend] = _time(backend, U, repeat)
    ref = rows["casadi"][1]
    us = {b: t / n * 1e6 for b, (t, _) in rows.items()}
    print(f"CSAD open-water RK4, {n} steps of {dt} s (best of repeats)\n")
    print(f"{'backend':<10}{'us/step':>10}{'speed-up vs casadi':>21}{'max |x - x_casadi|':>21}")
    for b in ("casadi", "c-step", "c"):
        err = np.max(np.abs(rows[b][1] - ref))
        print(f"{b:<10}{us[b]:>10.3f}{us['casadi'] / us[b]:>20.1f}x{err:>21.2e}")
    ratio = us["casadi"] / us["c"]
    verdict = "met" if ratio >= 100 else "MISSED"
    print(f"\nrollout vs SX loop: {ratio:.0f}x (target >= 100x): {verdict}")
    print(
        f"rollout: {us['c']:.3f} us/step = {us['c'] / 0.1:.2f}x of 0.1 us (target <= 3x): "
        f"{'met' if us['c'] <= 0.3 else 'MISSED'}"
    )
    print(f"real-time factor of the rollout: {dt / (us['c'] * 1e-6):,.0f}x")


if __name__ == "__main__":
    main()
