"""Gain tuning: the gradient method against the derivative-free one, side by side.

Both tune the backstepping gains on the first ``--horizon`` seconds of a scenario; the cost
reached is the true voyage cost (generated-C simulation) of the gains each method returns.

Run: ``.venv/bin/python benchmarks/bench_tuning.py [--scenario FILE] [--horizon S] [--maxiter N]``.
"""

from __future__ import annotations

import argparse

from autovoyage.sim.scenario import load_scenario
from autovoyage.tuning import tune


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="scenarios/complete_fig9_7.toml")
    parser.add_argument("--horizon", type=float, default=150.0)
    parser.add_argument("--maxiter", type=int, default=20)
    args = parser.parse_args()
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


if __name__ == "__main__":
    main()
