"""The ``autovoyage tune`` subcommand: tune controller gains on a set of scenarios."""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["add_parser"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``tune`` to the command line's subcommands.

    Parameters
    ----------
    sub : argparse subparsers
        The ``autovoyage`` command's subcommands.
    """
    tune = sub.add_parser(
        "tune", help="tune controller gains on the summed cost of a set of scenarios",
        description="Tune the law's gains by optimisation on the sum of the voyage costs of "
        "the scenario files and of --random N random voyages; writes gains.toml, tuning.json "
        "(the command line, scenarios, gains and costs before and after) and convergence.png.",
    )  # fmt: skip
    tune.add_argument("scenario", type=Path, nargs="+", metavar="SCENARIO.toml",
                      help="scenario files, tuned on together")  # fmt: skip
    tune.add_argument("--random", type=int, default=0, metavar="N",
                      help="also tune on N random voyages (random_voyage(seed) for seeds "
                      "S, S+1, ..., S+N-1)")  # fmt: skip
    tune.add_argument("--random-seed", type=int, default=0, metavar="S",
                      help="first seed of the random voyages (default 0)")  # fmt: skip
    tune.add_argument("--out", type=Path, default=Path("out/tune"), help="results folder")
    tune.add_argument("--law", choices=("backstepping", "pid"), default=None,
                      help="law to tune (default: the scenarios', which must agree)")  # fmt: skip
    tune.add_argument("--method", choices=("gradient", "nelder-mead"), default="gradient",
                      help="exact gradients of a smooth twin (L-BFGS-B), or scipy's simplex "
                      "on the voyage itself")  # fmt: skip
    tune.add_argument("--horizon", type=float, default=None, metavar="S",
                      help="tune on the first S seconds of each voyage")  # fmt: skip
    tune.add_argument("--maxiter", type=int, default=30, help="optimiser iterations")
    tune.add_argument("--weights", type=float, nargs=3, default=None,
                      metavar=("W_POS", "W_PSI", "W_TAU"),
                      help="cost weights of position error, heading error and commanded "
                      "effort (default 1 1 0.1)")  # fmt: skip
    tune.set_defaults(run=_run)


def _run(args: argparse.Namespace) -> int:
    import hashlib

    from autovoyage.errors import InputError
    from autovoyage.sim.scenario import load_scenario
    from autovoyage.tuning.report import write_tuning
    from autovoyage.tuning.tune import tune

    if args.random < 0:
        raise InputError(f"`--random` must be a count >= 0, got {args.random}")
    scns = [load_scenario(p) for p in args.scenario]
    sources: list[dict] = [{"file": str(p), "sha256": hashlib.sha256(p.read_bytes()).hexdigest()}
                           for p in args.scenario]  # fmt: skip
    if args.random:
        from autovoyage.sim.random_voyages import random_voyage

        laws = {s.law for s in scns}
        law = args.law or (laws.pop() if len(laws) == 1 else None)
        kw = {"law": law} if law else {}
        for seed in range(args.random_seed, args.random_seed + args.random):
            scns.append(random_voyage(seed, **kw))
            sources.append({"random_voyage": {"seed": seed, **kw}})
    if args.weights is not None and not all(w >= 0 and w == w for w in args.weights):
        raise InputError(f"`--weights` must be three numbers >= 0, got {args.weights}")
    weights = {} if args.weights is None else {"weights": tuple(args.weights)}
    result = tune(scns, law=args.law, method=args.method, horizon=args.horizon,
                  maxiter=args.maxiter, **weights)  # fmt: skip
    write_tuning(result, args.out, argv=args.argv, sources=sources)
    for s in result.scenarios:
        print(f"  {s.name}: {s.cost_before:.4g} -> {s.cost_after:.4g}")
    print(
        f"{result.law} gains by {result.method} on {len(result.scenarios)} scenario(s): summed "
        f"cost {result.cost_before:.4g} -> {result.cost_after:.4g} in {result.iterations} "
        f"iterations, {result.wall_time_s:.1f} s; wrote {args.out}/gains.toml, tuning.json, "
        "convergence.png"
    )
    return 0
