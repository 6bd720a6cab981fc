"""Thrust allocation for CSAD: solvers side by side on one slowly varying demand.

The demand turns slowly through all directions of [X, Y, N] with a slowly varying size; in
bursts it goes well beyond what the thrusters can give, so that about 10 % of the steps are
unattainable (counted, not assumed). Every allocator solves the same sequence, statically
(no rate limit), and the script prints per-solve time (the QP solve alone, and the whole
``allocate`` call), |B f - tau| on attainable steps, the largest limit violation and the
solver failures, next to the unconstrained pseudo-inverse that users have today.

Run: ``.venv/bin/python benchmarks/bench_allocation.py [--steps N]``.
Targets (issue 7): zero limit violations and unhandled failures for every solver offered,
|B f - tau| < 1e-6 of the capacity on attainable steps, the simulator's default < 10 us per
solve at the 99th percentile.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from autovoyage.allocation import ThrustAllocator
from autovoyage.vessel import Azimuths

CAPACITY = 9.0  # N: six azimuths at 1.5 N


def demand_sequence(n: int, seed: int = 7) -> np.ndarray:
    """Slowly varying tau (n, 3): direction on a slow spiral, size 20-80 % of capacity,
    raised to 250 % in bursts covering 10 % of the steps."""
    t = np.arange(n)
    direction = np.column_stack(
        [np.sin(t / 1500.0) * np.cos(t / 700.0), np.sin(t / 1500.0) * np.sin(t / 700.0),
         np.cos(t / 1500.0)]
    )  # fmt: skip
    size = 0.5 + 0.3 * np.sin(t / 430.0)
    rng = np.random.default_rng(seed)
    burst = np.zeros(n, dtype=bool)
    for start in rng.choice(n // 100, size=n // 1000, replace=False) * 100:
        burst[start : start + 100] = True
    size = np.where(burst, 2.5, size)
    scale = np.array([1.0, 1.0, 1.1644])  # yaw moment in N m per N of lever 1.16 m
    return direction * size[:, None] * 0.6 * CAPACITY * scale


def run(solver: str, taus: np.ndarray) -> dict[str, object]:
    alloc = ThrustAllocator(solver=solver)
    solve_times: list[float] = []
    original = alloc.solver.solve

    def timed(step):  # noqa: ANN001, ANN202
        t0 = time.perf_counter()
        out = original(step)
        solve_times.append(time.perf_counter() - t0)
        return out

    alloc.solver.solve = timed
    produced, sat, over = np.empty_like(taus), np.empty(len(taus), bool), 0.0
    t0 = time.perf_counter()
    for k, tau in enumerate(taus):
        a = alloc.allocate(tau)
        produced[k], sat[k] = a.tau, a.saturated
        over = max(over, float(np.max(a.thrust)) - alloc.thrusters.thrust_max)
    wall = (time.perf_counter() - t0) / len(taus)
    us = np.array(solve_times) * 1e6
    return {
        "median": np.median(us), "mean": us.mean(), "p99": np.percentile(us, 99),
        "call": wall * 1e6,
        "produced": produced, "saturated": sat, "violation": max(over, 0.0),
        "fallbacks": alloc.stats.fallbacks, "statuses": alloc.stats.statuses,
    }  # fmt: skip


def run_pinv(taus: np.ndarray) -> dict[str, object]:
    """Unconstrained least-norm Cartesian forces: T+ tau, no limits at all."""
    thr = Azimuths()
    lx, ly = thr.positions.T
    B = np.zeros((3, 12))
    B[0, 0::2], B[1, 1::2], B[2, 0::2], B[2, 1::2] = 1.0, 1.0, -ly, lx
    B_pinv = np.linalg.pinv(B)
    times, over, produced = [], 0.0, np.empty_like(taus)
    for k, tau in enumerate(taus):
        t0 = time.perf_counter()
        f = B_pinv @ tau
        times.append(time.perf_counter() - t0)
        over = max(over, float(np.max(np.hypot(f[0::2], f[1::2]))) - thr.thrust_max)
        produced[k] = B @ f
    us = np.array(times) * 1e6
    return {"median": np.median(us), "mean": us.mean(), "p99": np.percentile(us, 99),
            "call": np.median(us),
            "produced": produced, "violation": max(over, 0.0), "fallbacks": 0}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000)
    args = parser.parse_args()
    taus = demand_sequence(args.steps)
    rows = {s: run(s, taus) for s in ("c", "osqp", "daqp", "quadprog")}
    rows["pinv (no limits)"] = run_pinv(taus)
    unattainable = rows["daqp"]["saturated"]
    feasible = ~unattainable
    print(
        f"{args.steps} steps, {unattainable.mean():.1%} beyond capacity "
        f"(judged by DAQP, an exact active-set solver)\n"
    )
    header = (
        f"{'solver':<18}{'solve med us':>13}{'mean':>7}{'p99':>8}{'call us':>9}"
        f"{'max|Bf-tau|/cap':>17}{'max over limit N':>18}{'fallbacks':>10}"
    )
    print(header)
    for name, r in rows.items():
        err = np.max(np.abs(r["produced"][feasible] - taus[feasible])) / CAPACITY
        print(
            f"{name:<18}{r['median']:>13.1f}{r['mean']:>7.1f}{r['p99']:>8.1f}{r['call']:>9.1f}"
            f"{err:>17.2e}{r['violation']:>18.3g}{r['fallbacks']:>10d}"
        )
    c = rows["c"]
    print(f"\nstatuses of the generated allocation: {c['statuses']}")
    fastest = min(("c", "osqp", "daqp", "quadprog"), key=lambda s: rows[s]["p99"])
    verdict = "met" if rows[fastest]["p99"] < 10.0 else "MISSED"
    print(f"fastest at p99: {fastest}, {rows[fastest]['p99']:.1f} us (target < 10 us): {verdict}")
    ratio = rows["osqp"]["median"] / rows["c"]["median"]
    print(f"median solve, osqp / c: {ratio:.1f}x")


if __name__ == "__main__":
    main()
