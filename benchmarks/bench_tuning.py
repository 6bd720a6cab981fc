"""Gain tuning: the gradient method against the derivative-free one, and robust tuning on Dask.

Default mode: both methods tune the backstepping gains on the first ``--horizon`` seconds of
a scenario; the cost reached is the true voyage cost (generated-C simulation) of the gains
each method returns.

``--robust``: robust tuning over a sweep (``autovoyage sweep SWEEP.toml --tune``), one
iteration of each method over the sweep's first ``--runs`` runs (the first ``--horizon`` s of
each), in this process and on a LocalCluster of ``--workers`` processes, side by side and
repeated ``--rounds`` times in turn (so a drifting load on a shared machine falls on both).
The cluster starts once before the rounds, and an untimed warm-up iteration on it loads the
libraries and builds the twins; the two runs' gains and costs must agree to 1e-9.

Run: ``.venv/bin/python benchmarks/bench_tuning.py [--scenario FILE] [--horizon S] [--maxiter N]``
or ``.venv/bin/python benchmarks/bench_tuning.py --robust [--sweep FILE] [--runs 8]
[--workers 2] [--horizon 20] [--rounds 2]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

import numpy as np

from autovoyage.sim.scenario import load_scenario
from autovoyage.tuning import tune


def _single(args: argparse.Namespace) -> None:
    scn = load_scenario(args.scenario)
    print(f"{scn.name}, first {args.horizon:g} s, backstepping gains, maxiter {args.maxiter}\n")
    print(f"{'method':<13}{'J before':>10}{'J after':>10}{'change':>9}{'iters':>7}{'evals':>7}"
          f"{'wall s':>8}{'twin J before -> after':>26}")  # fmt: skip
    for method in ("gradient", "nelder-mead"):
        r = tune(scn, method=method, horizon=args.horizon, maxiter=args.maxiter)
        twin = (f"{r.surrogate_before:.4g} -> {r.surrogate_after:.4g}"
                if r.surrogate_before is not None else "-")  # fmt: skip
        change = (r.cost_after - r.cost_before) / r.cost_before
        print(f"{method:<13}{r.cost_before:>10.4g}{r.cost_after:>10.4g}{change:>9.1%}"
              f"{r.iterations:>7d}{r.evaluations:>7d}{r.wall_time_s:>8.1f}{twin:>26}")  # fmt: skip


def _robust(args: argparse.Namespace) -> None:
    from distributed import Client, LocalCluster

    from autovoyage.control.gains import pack_gains
    from autovoyage.sweep import load_sweep
    from autovoyage.sweep.robust import tune_over_sweep

    spec = load_sweep(args.sweep)
    spec = dataclasses.replace(spec, runs=spec.runs[: args.runs])
    load = os.getloadavg()[0]
    print(f"robust tuning over the first {len(spec.runs)} runs of {args.sweep} (first "
          f"{args.horizon:g} s each), 1 iteration; {os.cpu_count()} CPUs, load {load:.1f}")
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                           dashboard_address="127.0.0.1:0")  # fmt: skip
    client = Client(cluster)
    print(f"cluster of {args.workers} workers started in {time.perf_counter() - t0:.1f} s")
    kw = {"horizon": args.horizon, "maxiter": 1}
    try:
        for method in ("gradient", "nelder-mead"):
            # untimed: libraries on the workers, twins built (here and there), caches warm
            tune_over_sweep(spec, method=method, client=client, **kw)
            tune_over_sweep(spec, method=method, **kw)
            times: dict[str, list[float]] = {"serial": [], "dask": []}
            results = {}
            for _ in range(args.rounds):
                for mode in ("serial", "dask"):
                    t = time.perf_counter()
                    r = tune_over_sweep(spec, method=method,
                                        client=client if mode == "dask" else None, **kw)
                    times[mode].append(time.perf_counter() - t)
                    results[mode] = r.result
            a, b = results["serial"], results["dask"]
            same = (np.allclose(pack_gains(a.backstepping, a.pid),
                                pack_gains(b.backstepping, b.pid), rtol=1e-9, atol=0)
                    and abs(a.cost_after - b.cost_after) <= 1e-9 * abs(a.cost_after))
            s, d = np.median(times["serial"]), np.median(times["dask"])
            print(f"{method:<12} serial {s:7.1f} s  {args.workers} workers {d:7.1f} s  "
                  f"speed-up {s / d:4.2f}x  ({a.evaluations} evaluations; rounds serial "
                  f"{', '.join(f'{x:.1f}' for x in times['serial'])}, dask "
                  f"{', '.join(f'{x:.1f}' for x in times['dask'])}); same result to 1e-9: "
                  f"{same}; mean cost {a.cost_before / len(spec.runs):.4g} -> "
                  f"{a.cost_after / len(spec.runs):.4g}")  # fmt: skip
    finally:
        client.close()
        cluster.close()
    print(f"load average at the end {os.getloadavg()[0]:.1f} (a shared machine: other "
          "processes take CPU from both modes)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="scenarios/complete_fig9_7.toml")
    parser.add_argument("--horizon", type=float, default=None,
                        help="seconds tuned on (default 150; 20 with --robust)")
    parser.add_argument("--maxiter", type=int, default=20)
    parser.add_argument("--robust", action="store_true",
                        help="robust tuning over a sweep, serial against a LocalCluster")
    parser.add_argument("--sweep", default="scenarios/sweeps/current_noise.toml")
    parser.add_argument("--runs", type=int, default=8, help="the sweep's first N runs")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    if args.robust:
        args.horizon = args.horizon or 20.0
        _robust(args)
    else:
        args.horizon = args.horizon or 150.0
        _single(args)


if __name__ == "__main__":
    main()
