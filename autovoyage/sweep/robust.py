"""Gains tuned over a sweep's family of voyages: the cost is the mean over the batch.

:func:`tune_over_sweep` hands every run's scenario to :func:`~autovoyage.tuning.tune`,
whose cost is the sum of the voyages' costs J (and whose gradient method sums each twin's
exact gradient); the sum is the batch size times the mean, so the tuned gains are those of
the mean, and the mean before and after is what is reported. The voyages are evaluated one
after another in this process: spreading them over a Dask client needs the tuner to take a
map function (not done yet).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from autovoyage.errors import InputError
from autovoyage.sweep.spec import SweepSpec

__all__ = ["RobustTuning", "tune_over_sweep"]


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
    """

    result: Any
    runs: int
    mean_before: float
    mean_after: float
    sources: list[dict[str, Any]]


def tune_over_sweep(spec: SweepSpec, *, law: str | None = None, method: str = "gradient",
                    horizon: float | None = None, maxiter: int = 30,
                    weights: tuple | None = None) -> RobustTuning:  # fmt: skip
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

    if any(key == "gains" for key, _ in spec.grid):
        raise InputError("a sweep that varies `gains` cannot be tuned: the gains are what is "
                         "tuned; leave `sweep.grid.gains` out")  # fmt: skip
    start = gains_of(spec.gains) or {}
    kw: dict[str, Any] = {"weights": tuple(weights)} if weights is not None else {}
    scns = [spec.scenario(run) for run in spec.runs]
    result = tune(scns, law=law, method=method, horizon=horizon, maxiter=maxiter,
                  backstepping=start.get("backstepping"), pid=start.get("pid"),
                  observer=start.get("observer"), **kw)  # fmt: skip
    n = len(scns)
    sources = [{"sweep": spec.name, "run": run.index, "values": run.values} for run in spec.runs]
    return RobustTuning(result, n, result.cost_before / n, result.cost_after / n, sources)
