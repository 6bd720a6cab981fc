"""Gains tuned over a sweep's family of voyages: the cost is the mean over the batch.

:func:`tune_over_sweep` hands every run's scenario to :func:`~autovoyage.tuning.tune`,
whose cost is the sum of the voyages' costs J (and whose gradient method sums each twin's
exact gradient); the sum is the batch size times the mean, so the tuned gains are those of
the mean, and the mean before and after is what is reported.

Given a ``distributed.Client``, every batch of the tuner's work (the batch's voyages for one
cost evaluation; the twins' J and gradients for one L-BFGS-B step) runs on its workers:
:func:`client_map` groups the runs into tasks (:func:`~autovoyage.sweep.runner.task_size`),
submits them with ``client.map`` and gathers the results in order, and the tuner sums them
in that order, so the gains and costs equal those of the serial run to the last bit.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from autovoyage.errors import AutoVoyageError, InputError
from autovoyage.sweep.spec import SweepSpec

__all__ = ["RobustTuning", "client_map", "tune_over_sweep"]


@dataclass(frozen=True)
class RobustTuning:
    """Gains tuned on a sweep.

    Parameters
    ----------
    result : autovoyage.tuning.TuningResult
        The tuner's result (summed costs, per-run costs, gains before and after).
    runs : int
        Voyages in the batch.
    mean_before, mean_after : float
        Mean voyage cost J over the batch with the starting and the tuned gains.
    sources : list of dict
        One entry per run for ``tuning.json``: the sweep file, the run and its varied values.
    workers : int
        Worker processes the batches ran on (1: in this process).
    """

    result: Any
    runs: int
    mean_before: float
    mean_after: float
    sources: list[dict[str, Any]]
    workers: int = 1


def _apply(func: Callable, items: list) -> list:
    """One task: ``func`` over a group of items (runs on a worker)."""
    return [func(item) for item in items]


def client_map(client: Any, size: int | None = None) -> Callable[[Callable, Iterable], list]:
    """Return a ``map_fn`` for :func:`~autovoyage.tuning.tune` that runs on a Dask client.

    Parameters
    ----------
    client : distributed.Client
        Where the work runs.
    size : int, optional
        Items per task; default :func:`~autovoyage.sweep.runner.task_size` of the batch
        over the client's workers.

    Returns
    -------
    callable
        ``map_fn(func, items)``: the items grouped into tasks, ``client.map`` over the
        groups, ``client.gather``; ``[func(item) for item in items]`` in their order. An
        exception in ``func`` is raised here, as in the builtin ``map``; workers lost on the
        way (``KilledWorker``, a closed connection) are an
        :class:`~autovoyage.errors.AutoVoyageError` of one line.
    """
    from distributed import KilledWorker

    from autovoyage.sweep.runner import task_size

    def map_fn(func: Callable, items: Iterable) -> list:
        items = list(items)
        if not items:
            return []
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        n = size or task_size(len(items), workers, per_worker=1)
        groups = [items[i : i + n] for i in range(0, len(items), n)]
        futures = client.map(_apply, [func] * len(groups), groups, pure=False)
        try:
            parts = client.gather(futures)
        except (KilledWorker, OSError) as exc:  # the cluster, not the voyages: one line
            text = str(exc).splitlines()[0] if str(exc) else ""
            text = text if len(text) <= 160 else text[:157] + "..."
            raise AutoVoyageError(f"robust tuning lost its workers ({type(exc).__name__}: "
                                  f"{text}); the tuning needs them for every iteration: run "
                                  "it again") from None  # fmt: skip
        finally:
            client.cancel(futures)
        return [y for part in parts for y in part]

    return map_fn


def tune_over_sweep(spec: SweepSpec, *, law: str | None = None, method: str = "gradient",
                    horizon: float | None = None, maxiter: int = 30,
                    weights: tuple | None = None, client: Any = None,
                    task_size: int | None = None) -> RobustTuning:  # fmt: skip
    """Tune the law's gains on the mean cost of every run of ``spec``.

    Parameters
    ----------
    spec : SweepSpec
        The family of voyages; it may not vary ``gains`` (the gains are what is tuned), and
        a ``[sweep] gains`` file is the starting point.
    law : {"backstepping", "pid"}, optional
        Default: the runs' (they must agree).
    method : {"gradient", "nelder-mead"}
        As :func:`~autovoyage.tuning.tune`.
    horizon : float, optional
        Seconds of each voyage the cost covers [s].
    maxiter : int
        Optimiser iterations at most.
    weights : (3,), optional
        Cost weights [w_pos, w_psi, w_tau]; default the tuner's.
    client : distributed.Client, optional
        Run the batches on its workers (:func:`client_map`); default in this process.
    task_size : int, optional
        Runs per task on the client (default: about one task per worker per batch).

    Returns
    -------
    RobustTuning

    Raises
    ------
    InputError
        The sweep varies ``gains``, or the tuner refuses its arguments.
    """
    from autovoyage.sweep.worker import gains_of
    from autovoyage.tuning import tune

    if law not in (None, "backstepping", "pid"):
        raise InputError(f"`law` must be 'backstepping' or 'pid', got {law!r}")
    if spec.tracking:
        raise InputError(f"sweep {spec.name} is a tracking sweep: robust tuning needs voyages "
                         "(a sweep with `scenario` or `encounters`)")  # fmt: skip
    if any(key == "gains" for key, _ in spec.grid):
        raise InputError("a sweep that varies `gains` cannot be tuned: the gains are what is "
                         "tuned; leave `sweep.grid.gains` out")  # fmt: skip
    start = gains_of(spec.gains) or {}
    kw: dict[str, Any] = {"weights": tuple(weights)} if weights is not None else {}
    scns = [spec.scenario(run) for run in spec.runs]
    workers = 1
    if client is not None:
        from autovoyage.sweep.plugin import WarmLibraries

        tuned = {law or s.law for s in scns}
        variants = tuple(sorted({(w, s.damping, s.allocator) for s in scns for w in tuned}))
        client.register_plugin(WarmLibraries(variants))
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        kw["map_fn"] = client_map(client, task_size)
    result = tune(scns, law=law, method=method, horizon=horizon, maxiter=maxiter,
                  backstepping=start.get("backstepping"), pid=start.get("pid"),
                  observer=start.get("observer"), **kw)  # fmt: skip
    n = len(scns)
    sources = [{"sweep": spec.name, "run": run.index, "values": run.values} for run in spec.runs]
    return RobustTuning(result, n, result.cost_before / n, result.cost_after / n, sources,
                        workers)  # fmt: skip
