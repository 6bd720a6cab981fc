"""The ``autovoyage sweep`` subcommand: a batch of voyages on Dask, one results table."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from autovoyage.errors import InputError

__all__ = ["add_parser"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``sweep`` to the command line's subcommands.

    Parameters
    ----------
    sub : argparse subparsers
        The ``autovoyage`` command's subcommands.
    """
    p = sub.add_parser(
        "sweep", help="run a batch of voyages (a sweep file) on Dask and write one table",
        description="Run every voyage of a sweep file (a base scenario, or `encounters = "
        "{...}` for the COLREG encounter generator's cases, or `tracking = {...}` for the "
        "path-following validation; [sweep.uniform], [sweep.grid], [sweep.derived] on top) "
        "on a Dask LocalCluster of --workers processes, or on "
        "the existing cluster at --scheduler; write results.parquet, results.csv (a row per "
        "voyage), summary.json, parameters.png and errors.png into --out. A second call with "
        "the same --out runs only the voyages it has no row for.",
    )  # fmt: skip
    p.add_argument("sweep", type=Path, metavar="SWEEP.toml")
    p.add_argument("--out", type=Path, default=Path("out/sweep"), help="results folder")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local cluster (default: the CPUs; 0: run "
                   "in this process, no Dask)")  # fmt: skip
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of an existing Dask scheduler (tcp://host:8786) instead of "
                   "a local cluster")  # fmt: skip
    p.add_argument("--task-size", type=int, default=None, metavar="N",
                   help="voyages per task (default: about 4 tasks per worker, at most 16)")
    p.add_argument("--keep-trajectories", action="store_true",
                   help="also write trajectories/run-NNNNN.csv for every voyage")  # fmt: skip
    p.add_argument("--retry-failed", action="store_true",
                   help="run voyages whose row records a failure again")  # fmt: skip
    p.add_argument("--no-plots", action="store_true", help="skip parameters.png, errors.png")
    tune = p.add_argument_group(
        "robust tuning", "--tune tunes the law's gains on the mean voyage cost over the "
        "sweep's runs instead of writing the table: every batch of voyages (and, with the "
        "gradient method, of the runs' exact gradients) runs on the same Dask workers "
        "(--workers, --scheduler, --task-size; --workers 0: in this process); writes "
        "gains.toml, tuning.json and convergence.png into --out")  # fmt: skip
    tune.add_argument("--tune", action="store_true", help="tune gains over the sweep")
    tune.add_argument("--method", choices=("gradient", "nelder-mead"), default="gradient",
                      help="as `autovoyage tune --method`")  # fmt: skip
    tune.add_argument("--law", choices=("backstepping", "pid"), default=None,
                      help="law to tune (default: the runs', which must agree)")  # fmt: skip
    tune.add_argument("--horizon", type=float, default=None, metavar="S",
                      help="tune on the first S seconds of each voyage")  # fmt: skip
    tune.add_argument("--maxiter", type=int, default=30, help="optimiser iterations")
    tune.add_argument("--weights", type=float, nargs=3, default=None,
                      metavar=("W_POS", "W_PSI", "W_TAU"),
                      help="cost weights (default 1 1 0.1)")  # fmt: skip
    p.set_defaults(run=_run)


def _tune(args: argparse.Namespace, spec) -> int:  # noqa: ANN001 - a SweepSpec
    from autovoyage.sweep.robust import tune_over_sweep
    from autovoyage.tuning.report import write_tuning

    laws = {spec.scenario(run).law for run in spec.runs}
    if args.law is None and len(laws) > 1:
        raise InputError(f"`--law`: the sweep's runs use {' and '.join(sorted(laws))}; choose "
                         "one with --law")  # fmt: skip
    dt = max(spec.scenario(run).dt for run in spec.runs)
    if args.horizon is not None and args.horizon < 2 * dt:
        raise InputError(f"`--horizon` {args.horizon:g} s is shorter than two steps of the "
                         f"runs (dt = {dt:g} s): there is nothing to tune over")  # fmt: skip
    weights = None if args.weights is None else tuple(args.weights)
    client = cluster = None
    if args.workers != 0:
        client, cluster = _client(args)
    try:
        r = tune_over_sweep(spec, law=args.law, method=args.method, horizon=args.horizon,
                            maxiter=args.maxiter, weights=weights, client=client,
                            task_size=args.task_size)  # fmt: skip
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    from autovoyage.interrupts import deferred
    from autovoyage.outputs import results_folder
    from autovoyage.tuning.command import TUNE_FILES

    with results_folder(args.out, "sweep --tune", owned=TUNE_FILES) as folder, deferred():
        write_tuning(r.result, folder.path, argv=args.argv, sources=r.sources)
        folder.commit()  # before a signal held back is raised
    where = "in this process" if client is None else f"on {r.workers} worker(s)"
    print(f"{r.result.law} gains by {r.result.method} over {r.runs} voyages of {spec.name} "
          f"{where}: mean cost {r.mean_before:.4g} -> {r.mean_after:.4g} in "
          f"{r.result.iterations} iterations, {r.result.wall_time_s:.1f} s; wrote "
          f"{args.out}/gains.toml, tuning.json, convergence.png")  # fmt: skip
    return 0


def _client(args: argparse.Namespace):  # noqa: ANN202 - distributed is imported lazily
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("`autovoyage sweep` on Dask needs the sweep extra: pip install "
                         "'autovoyage[sweep]' (or --workers 0 to run in this process)") from None
    if args.scheduler is not None:
        try:
            return Client(args.scheduler, timeout="20s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"`--scheduler`: cannot connect to {args.scheduler!r}: {exc}") from None
    import os

    n = args.workers or os.cpu_count() or 1
    # One thread per process: a voyage holds the GIL between stretches of generated C. The
    # dashboard (and /metrics) on a free local port: 8787 may be taken by another cluster.
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address="127.0.0.1:0")  # fmt: skip
    return Client(cluster), cluster


def _interrupted(args: argparse.Namespace, spec, exc: KeyboardInterrupt) -> int:  # noqa: ANN001
    """Write the table of the voyages that have rows, marked interrupted; one line; 130/143."""
    import sys

    from autovoyage.interrupts import deferred, exit_status, signal_of
    from autovoyage.sweep.results import varied_columns, write_results
    from autovoyage.sweep.runner import finished_rows

    rows = finished_rows(spec, args.out)
    name = "SIGTERM" if signal_of(exc) == 15 else "SIGINT"
    wrote = "nothing to tabulate"
    if rows:
        with deferred():  # a second signal waits until the files are whole
            write_results(rows, varied_columns(spec.varied, rows), args.out,
                          plots=not args.no_plots, interrupted=True)  # fmt: skip
        wrote = (f"wrote {args.out}/results.parquet, results.csv, summary.json for them "
                 '("interrupted": true)')  # fmt: skip
    print(f"\nautovoyage: error: {spec.name} interrupted by {name} after {len(rows)} of "
          f"{len(spec.runs)} voyages; {wrote}; the same command runs the rest",
          file=sys.stderr)  # fmt: skip
    return exit_status(exc)


def _run(args: argparse.Namespace) -> int:
    from autovoyage.sweep.results import varied_columns, write_results
    from autovoyage.sweep.runner import pending_runs, run_sweep
    from autovoyage.sweep.spec import load_sweep

    import os

    from autovoyage.tuning.command import TUNE_FILES, check_out_folder, check_tuning_options

    if args.workers is not None and args.workers < 0:
        raise InputError(f"`--workers` must be >= 0, got {args.workers}")
    cpus = os.cpu_count() or 1
    if args.workers is not None and args.workers > max(64, 4 * cpus):
        raise InputError(f"`--workers` {args.workers} is more than {max(64, 4 * cpus)} local "
                         f"processes ({cpus} CPUs here); for a larger cluster start one and "
                         "pass --scheduler")  # fmt: skip
    if args.task_size is not None and args.task_size < 1:
        raise InputError(f"`--task-size` must be >= 1, got {args.task_size}")
    if args.scheduler is not None and args.workers is not None:
        raise InputError("`--workers` and `--scheduler` exclude each other: the scheduler's "
                         "cluster has its own workers")  # fmt: skip
    if args.tune:
        check_tuning_options(args.horizon, args.maxiter, args.weights)
    spec = load_sweep(args.sweep)  # validated before any cluster starts
    if args.tune:  # results swapped in whole, as `autovoyage tune`'s (checked here first)
        from autovoyage.outputs import check_out

        check_out(args.out, owned=TUNE_FILES)
    else:  # the sweep's folder grows row by row (resumable): checked and created here
        check_out_folder(args.out)
    if args.tune:
        return _tune(args, spec)
    t0 = time.perf_counter()
    client = cluster = None
    if args.workers != 0 and pending_runs(spec, args.out, args.retry_failed):
        client, cluster = _client(args)  # no cluster to start when every row is there
    try:
        try:
            outcome = run_sweep(spec, args.out, client=client, size=args.task_size,
                                keep_trajectories=args.keep_trajectories,
                                retry_failed=args.retry_failed)  # fmt: skip
        finally:
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM: the finished rows are kept
        return _interrupted(args, spec, exc)
    varied = varied_columns(spec.varied, outcome.rows)
    summary = write_results(outcome.rows, varied, args.out, plots=not args.no_plots)
    where = "in this process" if client is None else f"on {outcome.workers} worker(s)"
    print(f"{spec.name}: {summary['voyages']} voyages ({outcome.ran} run now {where} "
          f"in {outcome.tasks} tasks, {outcome.reused} from an "
          f"earlier run), {summary['reached']} reached, {summary['failed']} failed, in "
          f"{time.perf_counter() - t0:.1f} s; wrote {args.out}/results.parquet, results.csv, "
          "summary.json" + ("" if args.no_plots else ", parameters.png, errors.png"))  # fmt: skip
    return 0
