"""Thrust allocation for CSAD: every back-end side by side, against independent references.

Three sets of demands, all solved statically (no rate limit) by every back-end:

- ``sequence``: a slowly varying demand that turns through all directions of [X, Y, N], in
  bursts well beyond capacity (about 10 % of the steps), each step smooth with the last
  (f_prev is the previous answer), as in a voyage;
- ``near``: 1000 attainable demands at 0.95-0.998 of the round limits' capacity along random
  directions, each from rest (f_prev = 0);
- ``huge``: 300 unattainable demands, 1.01x to 1e12x the capacity along random directions,
  each from rest.

References share no code with the allocator (``tests/allocation/allocation_references.py``): the
capacity along a direction from two LPs on 1024-gons (inscribed and circumscribed), and the
least sum of f^2 under the round limits from SLSQP. The script prints, per back-end and set:
the largest |B f - tau| on attainable demands, the smallest produced size along the demand
as a fraction of the capacity on unattainable ones, wrong ``saturated`` flags, fallbacks,
limit violations, and the per-call cost of ``allocate`` (p50/p99, us, through Python). For
the generated allocations (DAQP and OSQP variants) it also times the generated function
itself from C (``benchmarks/c/time_generated.c``), call by call.

Run: ``.venv/bin/python benchmarks/bench_allocation.py [--steps N] [--near N] [--osqp-grid]``.
Targets (issue 20): produced size within 0.5 % of the capacity for every unattainable demand;
attainable ones to 1e-9 N; 0 limit violations; the default's p99 <= 10 us in C and <= 30 us
through Python; sum f^2 within 1 % of the round-limit optimum where limits bind; OSQP with 0
fallbacks on the near-capacity set and p99 <= 100 us.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "tests" / "allocation"))

from c_timing import time_in_c  # noqa: E402

from autovoyage.allocation import ThrustAllocator  # noqa: E402
from autovoyage.codegen.generate import generate_function  # noqa: E402
from autovoyage.codegen.build import cache_dir  # noqa: E402
from autovoyage.symbolic.allocation import allocation_qp  # noqa: E402
from allocation_references import circle_capacity, least_thrust  # noqa: E402

SOLVERS = ("c", "osqp", "daqp", "quadprog")
CAPACITY = 9.0  # N: six azimuths at 1.5 N, to express errors relative to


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


def static_sets(n_near: int, n_huge: int, seed: int = 3) -> dict[str, tuple]:
    """Near-capacity attainable and huge unattainable demands with their references."""
    rng = np.random.default_rng(seed)
    out = {}
    for name, n in (("near", n_near), ("huge", n_huge)):
        taus, caps = [], []
        for _ in range(n):
            d = rng.normal(size=3)
            d /= np.linalg.norm(d)
            lower, upper = circle_capacity(d)
            size = (rng.uniform(0.95, 0.998) * lower if name == "near"
                    else upper * 10 ** rng.uniform(np.log10(1.01), 12.0))  # fmt: skip
            taus.append(size * d)
            caps.append(upper)
        out[name] = (np.array(taus), np.array(caps))
    return out


def run(solver: str, taus: np.ndarray, from_rest: bool) -> dict[str, object]:
    """Allocate every demand; per-call times of ``allocate`` and what it produced."""
    alloc = ThrustAllocator(solver=solver)
    n = len(taus)
    produced, thrust = np.empty_like(taus), np.empty((n, 6))
    saturated, fallback = np.empty(n, bool), np.empty(n, bool)
    times = np.empty(n)
    for k, tau in enumerate(taus):
        if from_rest:
            alloc._f_prev[:] = 0.0
        t0 = time.perf_counter()
        a = alloc.allocate(tau)
        times[k] = time.perf_counter() - t0
        produced[k], thrust[k], saturated[k], fallback[k] = a.tau, a.thrust, a.saturated, a.fallback
    return {"produced": produced, "thrust": thrust, "saturated": saturated,
            "fallback": fallback, "us": times * 1e6}  # fmt: skip


def summarise(r: dict, taus: np.ndarray, attainable: np.ndarray, caps: np.ndarray | None) -> dict:
    """Exactness, flags and cost of one back-end on one set."""
    err = np.max(np.abs(r["produced"] - taus), axis=1)
    out = {
        "max_err_attainable_N": float(np.max(err[attainable], initial=0.0)),
        "wrong_flags": int(np.sum(r["saturated"] != ~attainable)),
        "fallbacks": int(np.sum(r["fallback"])),
        "violation_N": float(max(np.max(r["thrust"]) - 1.5, 0.0)),
        "p50_us": float(np.median(r["us"])), "p99_us": float(np.percentile(r["us"], 99)),
    }  # fmt: skip
    if caps is not None and np.any(~attainable):
        d = taus / np.linalg.norm(taus, axis=1, keepdims=True)
        along = np.sum(r["produced"] * d, axis=1)
        out["min_capacity_fraction"] = float(np.min(along[~attainable] / caps[~attainable]))
    return out


def time_generated(taus: np.ndarray, feedback: bool) -> dict[str, dict]:
    """p50/p99 of the generated allocations called from C, per tier and overall [us]."""
    out = {}
    rows = np.hstack([taus, np.zeros((len(taus), 12)), np.ones((len(taus), 6))])
    for plugin in ("daqp", "osqp"):
        folder = cache_dir() / "bench" / f"allocation_qp_{plugin}"
        generate_function(allocation_qp(plugin=plugin), folder)
        res, us = time_in_c("allocation_qp", rows, 14, folder,
                            feedback=(0, 3, 12) if feedback else None)  # fmt: skip
        tier = res[:, 13]
        stats = {"all": (np.median(us), np.percentile(us, 99), len(us))}
        for k, name in enumerate(("closed form", "QP", "projection")):
            if np.any(tier == k):
                stats[name] = (np.median(us[tier == k]), np.percentile(us[tier == k], 99),
                               int(np.sum(tier == k)))  # fmt: skip
        out[plugin] = stats
    return out


def thrust_optimality(taus: np.ndarray, thrust: np.ndarray, count: int) -> np.ndarray:
    """sum f^2 of the allocator over SLSQP's round-limit optimum, minus one, on ``count``."""
    idx = np.linspace(0, len(taus) - 1, count).astype(int)
    return np.array([np.sum(thrust[k] ** 2) / least_thrust(taus[k]) - 1.0 for k in idx])


def osqp_grid(taus: np.ndarray) -> None:
    """Fallbacks and cost of OSQP's settings on the near-capacity set (the choice of
    ``OSQP_SETTINGS``)."""
    from autovoyage.allocation import solvers

    base = dict(solvers.OSQP_SETTINGS)
    print("\nOSQP settings on the near-capacity set (fallbacks, p50/p99 us of allocate):")
    for eps in (1e-4, 1e-6):
        for scaling in (0, 10):
            for rho in (0.1, 1.0):
                solvers.OSQP_SETTINGS.update(eps_abs=eps, eps_rel=eps, scaling=scaling, rho=rho)
                r = run("osqp", taus, from_rest=True)
                print(f"  eps {eps:g} scaling {scaling} rho {rho}: {int(np.sum(r['fallback']))} "
                      f"fallbacks, {np.median(r['us']):.0f}/{np.percentile(r['us'], 99):.0f} us")
    solvers.OSQP_SETTINGS.clear()
    solvers.OSQP_SETTINGS.update(base)


def voyage_with_each_allocator() -> None:
    """Fig. 9.7's voyage with DAQP and with OSQP as the stretch's QP solver, side by side."""
    import dataclasses

    from autovoyage.resources import data_dir
    from autovoyage.sim.scenario import load_scenario
    from autovoyage.sim.voyage import simulate_voyage

    scn = load_scenario(data_dir("scenarios") / "complete_fig9_7.toml")
    print("\nFig. 9.7's voyage, generated stretch, each allocator (wall time excludes the build):")
    runs = {}
    for allocator in ("daqp", "osqp"):
        simulate_voyage(dataclasses.replace(scn, duration=1.0, allocator=allocator))  # build
        r = simulate_voyage(dataclasses.replace(scn, allocator=allocator))
        runs[allocator] = r
        qp = int(np.sum(np.abs(r.tier - 1.0) < 0.5))
        print(f"  {allocator}: {r.reason} at {r.t[-1]:.1f} s, wall {r.wall_time_s:.2f} s, "
              f"{qp} QP steps, {int(np.sum(r.tier > 1.5))} fallbacks, "
              f"{int(np.sum(r.unmet > 1e-9))} saturated steps")
    ratio = runs["osqp"].wall_time_s / runs["daqp"].wall_time_s
    print(f"  wall time osqp / daqp: {ratio:.1f}x")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000, help="length of the sequence")
    parser.add_argument("--near", type=int, default=1000, help="near-capacity demands")
    parser.add_argument("--huge", type=int, default=300, help="huge unattainable demands")
    parser.add_argument("--osqp-grid", action="store_true", help="also compare OSQP settings")
    parser.add_argument("--voyage", action="store_true",
                        help="also run Fig. 9.7's voyage with each allocator in the stretch")
    args = parser.parse_args()

    seq = demand_sequence(args.steps)
    sets = static_sets(args.near, args.huge)
    reference = run("daqp", seq, from_rest=False)  # an exact active-set solver judges the sequence
    attainable = {"sequence": ~reference["saturated"],
                  "near": np.ones(args.near, bool), "huge": np.zeros(args.huge, bool)}  # fmt: skip
    demands = {"sequence": (seq, None), **sets}
    print(f"sets: sequence {args.steps} steps ({np.mean(~attainable['sequence']):.1%} beyond "
          f"capacity, judged by DAQP), near {args.near}, huge {args.huge}\n")  # fmt: skip
    header = (f"{'set':<9}{'solver':<10}{'max|Bf-tau| N':>14}{'min cap frac':>13}"
              f"{'wrong sat':>10}{'fallbacks':>10}{'over N':>8}{'p50 us':>8}{'p99 us':>8}")
    print(header)
    default_near = None
    for set_name, (taus, caps) in demands.items():
        for solver in SOLVERS:
            r = run(solver, taus, from_rest=set_name != "sequence")
            s = summarise(r, taus, attainable[set_name], caps)
            if solver == "c" and set_name == "near":
                default_near = r
            frac = s.get("min_capacity_fraction")
            print(f"{set_name:<9}{solver:<10}{s['max_err_attainable_N']:>14.2e}"
                  f"{'' if frac is None else f'{frac:.5f}':>13}{s['wrong_flags']:>10d}"
                  f"{s['fallbacks']:>10d}{s['violation_N']:>8.1g}{s['p50_us']:>8.1f}"
                  f"{s['p99_us']:>8.1f}")  # fmt: skip
    excess = thrust_optimality(*(sets["near"][0], default_near["thrust"]), count=200)
    print(f"\nsum f^2 over the round-limit optimum (SLSQP), default solver, 200 near-capacity "
          f"demands: max {excess.max():.2%}, mean {excess.mean():.3%} (target <= 1 %)")
    print("\ngenerated allocation_qp called from C, per call [us] (p50 / p99 / calls):")
    for label, taus, fb in (("sequence, f_prev fed back", seq, True),
                            ("near, from rest", sets["near"][0], False),
                            ("huge, from rest", sets["huge"][0], False)):  # fmt: skip
        for plugin, stats in time_generated(taus, fb).items():
            cells = "; ".join(f"{k} {p50:.1f} / {p99:.1f} / {n}" for k, (p50, p99, n) in stats.items())
            print(f"  {label:<27}{plugin:<6}{cells}")
    if args.osqp_grid:
        osqp_grid(sets["near"][0])
    if args.voyage:
        voyage_with_each_allocator()


if __name__ == "__main__":
    main()
