"""The ``autovoyage tune`` subcommand: tune controller gains on a set of scenarios."""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from autovoyage.errors import InputError

__all__ = ["TUNE_FILES", "add_parser", "check_out_folder", "check_tuning_options", "check_weights"]

WEIGHT_MAX = 1e12  # largest cost weight (the cost's squares times 1e308 overflowed)

#: The files a tuning run writes into its results folder.
TUNE_FILES = ("gains.toml", "tuning.json", "convergence.png")

#: Most random voyages tuned on (each is simulated at every iteration).
RANDOM_MAX = 10_000


def check_out_folder(path: Path, option: str = "--out") -> None:
    """Refuse a results folder that cannot be written, before any work; create it.

    Parameters
    ----------
    path : Path
        The folder (created with its parents if missing).
    option : str, optional
        The option that named it, for the message.

    Raises
    ------
    InputError
        ``path`` is a file, lies under a file, or its folder cannot be written (the probe
        file cannot be created): one line naming the folder.
    """
    from autovoyage.outputs import check_folder  # light: the standard library only

    path = check_folder(Path(path), option)
    above = next(p for p in (path, *path.parents) if p.exists())
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=path, prefix=".autovoyage-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        where = path if path.is_dir() else above
        raise InputError(f"`{option}` {path}: cannot write into the folder {where}: "
                         f"{exc.strerror or exc}") from None  # fmt: skip


def check_tuning_options(horizon: float | None, maxiter: int,
                         weights: list[float] | None) -> None:  # fmt: skip
    """Refuse tuning options that name no tuning, in one line naming the option.

    Parameters
    ----------
    horizon : float or None
        ``--horizon`` [s]: positive and finite.
    maxiter : int
        ``--maxiter``: at least 1.
    weights : list of float or None
        ``--weights``: three finite numbers >= 0, not all 0.

    Raises
    ------
    InputError
        The first bad option, with its value.
    """
    if horizon is not None and not (math.isfinite(horizon) and horizon > 0):
        raise InputError(f"`--horizon` must be a positive, finite number of seconds, got "
                         f"{horizon:g}")  # fmt: skip
    if maxiter < 1:
        raise InputError(f"`--maxiter` must be an iteration count >= 1, got {maxiter}")
    if weights is not None:
        check_weights(weights, "--weights")


def check_weights(weights: object, name: str = "weights") -> tuple[float, float, float]:
    """Return the cost weights as three floats, or refuse them in one line.

    Parameters
    ----------
    weights : sequence of 3 numbers
        [w_pos, w_psi, w_tau]: in [0, :data:`WEIGHT_MAX`], not all 0.
    name : str
        The argument's name in the message.

    Returns
    -------
    tuple of 3 float

    Raises
    ------
    InputError
        Not three real numbers, one not finite, negative or above WEIGHT_MAX, or all 0.
    """
    try:
        ws = tuple(float(w) for w in weights)  # type: ignore[union-attr]
        if any(isinstance(w, bool | str) for w in weights):  # type: ignore[union-attr]
            raise TypeError
    except (TypeError, ValueError):
        raise InputError(f"`{name}` must be three numbers [w_pos, w_psi, w_tau], got "
                         f"{weights!r:.60}") from None  # fmt: skip
    text = " ".join(f"{w:g}" for w in ws)
    if len(ws) != 3 or not all(math.isfinite(w) and w >= 0 for w in ws):
        raise InputError(f"`{name}` must be three finite numbers >= 0, got {text}")
    if any(w > WEIGHT_MAX for w in ws):  # the cost sums weighted squares: 1e308 overflowed
        raise InputError(f"`{name}` must be at most {WEIGHT_MAX:g} each, got {text}")
    if not any(w > 0 for w in ws):
        raise InputError(f"`{name}` {text} make every cost 0: give one > 0")
    return ws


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
        "(the command line, scenarios, gains and costs before and after) and convergence.png. To "
        "tune on the mean cost over a sweep file's family of voyages, with the voyages run in "
        "parallel on Dask, use `autovoyage sweep SWEEP.toml --tune`.",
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

    from autovoyage.sim.scenario import load_scenario
    from autovoyage.tuning.report import write_tuning
    from autovoyage.tuning.tune import tune

    if not 0 <= args.random <= RANDOM_MAX:
        raise InputError(f"`--random` must be a count from 0 to {RANDOM_MAX}, got {args.random}")
    if args.random_seed < 0:
        raise InputError(f"`--random-seed` must be a seed >= 0, got {args.random_seed}")
    check_tuning_options(args.horizon, args.maxiter, args.weights)
    scns = [load_scenario(p) for p in args.scenario]
    sources: list[dict] = [{"file": str(p), "sha256": hashlib.sha256(p.read_bytes()).hexdigest()}
                           for p in args.scenario]  # fmt: skip
    laws = {s.law for s in scns}
    if args.law is None and len(laws) > 1:
        named = ", ".join(f"{p}: {s.law}" for p, s in zip(args.scenario, scns, strict=True))
        raise InputError(f"`--law`: the scenarios' laws differ ({named}); choose one with --law")
    if args.horizon is not None:
        dt = max(s.dt for s in scns)
        if args.horizon < 2 * dt:
            raise InputError(f"`--horizon` {args.horizon:g} s is shorter than two steps of the "
                             f"scenarios (dt = {dt:g} s): there is nothing to tune over")
    from autovoyage.interrupts import deferred
    from autovoyage.outputs import results_folder

    with results_folder(args.out, "tune", owned=TUNE_FILES) as folder:  # checked before work
        result = _tune(args, scns, sources, laws, tune)
        with deferred():  # a signal now waits until the results are whole and in place
            write_tuning(result, folder.path, argv=args.argv, sources=sources)
            folder.commit()
    for s in result.scenarios:
        print(f"  {s.name}: {s.cost_before:.4g} -> {s.cost_after:.4g}")
    print(
        f"{result.law} gains by {result.method} on {len(result.scenarios)} scenario(s): summed "
        f"cost {result.cost_before:.4g} -> {result.cost_after:.4g} in {result.iterations} "
        f"iterations, {result.wall_time_s:.1f} s; wrote {args.out}/gains.toml, tuning.json, "
        "convergence.png"
    )
    return 0


def _tune(args: argparse.Namespace, scns: list, sources: list[dict], laws: set,
          tune: Callable[..., Any]) -> Any:  # fmt: skip
    """The random voyages added, the tuning run (a TuningResult)."""
    if args.random:
        from autovoyage.sim.random_voyages import random_voyage

        law = args.law or (laws.pop() if len(laws) == 1 else None)
        kw = {"law": law} if law else {}
        for seed in range(args.random_seed, args.random_seed + args.random):
            scns.append(random_voyage(seed, **kw))
            sources.append({"random_voyage": {"seed": seed, **kw}})
    weights = {} if args.weights is None else {"weights": tuple(args.weights)}
    return tune(scns, law=args.law, method=args.method, horizon=args.horizon,
                maxiter=args.maxiter, **weights)  # fmt: skip
