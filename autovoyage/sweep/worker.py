"""What a worker does: run a group of voyages and return their rows; warm its libraries once.

A task is a list of :class:`VoyageTask`; :func:`run_tasks` runs each through
:func:`~autovoyage.sim.voyage.simulate_voyage` and :func:`~autovoyage.sim.report.summarize`
(never a voyage of its own) and returns one flat row per voyage. An exception in one voyage
becomes that voyage's row (``status = "failed"`` and the error in ``error``); the others run.
The generated libraries are loaded by the first voyage of a process and kept by
:mod:`autovoyage.codegen.load` for the next ones; :func:`warm` loads them when a worker
starts (:class:`~autovoyage.sweep.plugin.WarmLibraries`), so no task pays for it.
"""

from __future__ import annotations

import os
import socket
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains

__all__ = ["VoyageTask", "flatten_summary", "gains_of", "run_tasks", "warm"]


@dataclass(frozen=True)
class VoyageTask:
    """One voyage as sent to a worker: plain data, no open files.

    Parameters
    ----------
    index : int
        The run's index in the sweep.
    fingerprint : str
        The run's fingerprint (:class:`~autovoyage.sweep.spec.SweepRun`).
    name : str
        The scenario's name.
    document : dict
        The scenario document.
    base_dir : str
        Folder the document's relative paths are relative to.
    values : dict
        The varied keys and their values (copied into the row).
    gains : dict, optional
        ``backstepping``, ``pid`` and ``observer`` gains, read on the client.
    keep_trajectory : bool
        Return the trajectory CSV's text with the row.
    encounter : bool
        Also measure the encounter (an encounter sweep's run:
        :func:`~autovoyage.sweep.encounters.measure_encounter`).
    """

    index: int
    fingerprint: str
    name: str
    document: dict
    base_dir: str
    values: dict
    gains: dict | None = None
    keep_trajectory: bool = False
    encounter: bool = False


def gains_of(path: Path | None) -> dict | None:
    """Read a gains file into the keyword arguments of ``simulate_voyage``.

    Parameters
    ----------
    path : Path, optional
        A gains file (``[backstepping]``, ``[pid]``, ``[observer]``).

    Returns
    -------
    dict or None
        None for no file.
    """
    if path is None:
        return None
    return {"backstepping": BacksteppingGains.from_toml(path), "pid": PIDGains.from_toml(path),
            "observer": ObserverGains.from_toml(path)}  # fmt: skip


def _flatten(prefix: str, value: Any, out: dict[str, Any]) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}" if prefix else k, v, out)
    elif isinstance(value, list | tuple) and value and all(
        isinstance(v, int | float | None) and not isinstance(v, bool) for v in value
    ):
        for i, v in enumerate(value):
            out[f"{prefix}[{i}]"] = v
    elif isinstance(value, list | tuple):
        out[prefix] = "; ".join(map(str, value))
    else:
        out[prefix] = value


def flatten_summary(summary: dict[str, Any]) -> dict[str, Any]:
    """Flatten a voyage's summary.json into one row's columns.

    Parameters
    ----------
    summary : dict
        As :func:`~autovoyage.sim.report.summarize` returns.

    Returns
    -------
    dict
        Nested tables joined by dots (``allocation.saturated_steps``, ``targets.time_ratio``),
        number lists split by index (``targets.tau_ratio[0]``), other lists joined by ``"; "``
        (``targets.missed``; ``""`` when empty), and ``events`` replaced by their count.

    Examples
    --------
    >>> flatten_summary({"reached": True, "allocation": {"failures": 0},
    ...                  "targets": {"tau_ratio": [1.0, 0.5], "missed": ["a", "b"]},
    ...                  "events": [{"t": 1.0}]})
    {'reached': True, 'allocation.failures': 0, 'targets.tau_ratio[0]': 1.0, 'targets.tau_ratio[1]': 0.5, 'targets.missed': 'a; b', 'events': 1}
    """
    out: dict[str, Any] = {}
    for key, value in summary.items():
        if key == "events":
            out["events"] = len(value)
        else:
            _flatten(key, value, out)
    return out


def _values_columns(values: dict[str, Any]) -> dict[str, Any]:
    """The varied keys as columns: vectors split by index (``environment.current[0]``)."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        if isinstance(value, list):
            for i, v in enumerate(value):
                out[f"{key}[{i}]"] = v
        else:
            out[key] = value
    return out


def _run_one(task: VoyageTask) -> dict[str, Any]:
    from autovoyage.sim.report import summarize, write_trajectory
    from autovoyage.sim.voyage import simulate_voyage
    from autovoyage.sweep.spec import build_scenario

    row: dict[str, Any] = {"run": task.index, "fingerprint": task.fingerprint,
                           **_values_columns(task.values)}  # fmt: skip
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        if "tracking" in task.document:  # a tracking sweep's run (autovoyage.sweep.tracking)
            from autovoyage.sweep.tracking import run_tracking

            row.update(status="ok", error=None)
            row.update(run_tracking(task.document, task.gains))
            row["task_wall_s"] = time.perf_counter() - t0
            row["task_cpu_s"] = time.process_time() - c0
            row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
            return row
        scn = build_scenario(task.document, task.base_dir, task.name)
        result = simulate_voyage(scn, progress=False, **(task.gains or {}))
        summary = summarize(result)
        row.update(status="ok", error=None)
        row.update(flatten_summary(summary))
        if task.encounter:
            from autovoyage.sweep.encounters import measure_encounter

            row.update(measure_encounter(result, task.values, task.gains))
        if task.keep_trajectory:
            with tempfile.TemporaryDirectory() as tmp:
                path = Path(tmp) / "trajectory.csv"
                write_trajectory(result, path)  # as `autovoyage simulate` writes it
                row["_trajectory"] = path.read_text()
    except Exception as exc:  # noqa: BLE001 - one voyage's failure is its row's, not the batch's
        text = str(exc).splitlines()[0] if str(exc) else ""
        row.update(status="failed", error=f"{type(exc).__name__}: {text}", reached=False,
                   reason="error")  # fmt: skip
        row["_traceback"] = traceback.format_exc(limit=8)
    row["task_wall_s"] = time.perf_counter() - t0
    row["task_cpu_s"] = time.process_time() - c0  # below task_wall_s: the CPU was shared
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


def run_tasks(tasks: list[VoyageTask]) -> list[dict[str, Any]]:
    """Run a group of voyages; return one row per voyage (failed ones included).

    Parameters
    ----------
    tasks : list of VoyageTask

    Returns
    -------
    list of dict
        Each row: ``run``, ``fingerprint``, the varied keys, ``status`` (``"ok"`` or
        ``"failed"``), ``error``, the flattened summary (:func:`flatten_summary`),
        ``task_wall_s`` and ``task_cpu_s`` (the voyage's wall and CPU time with its summary
        [s]) and ``worker``.
    """
    return [_run_one(t) for t in tasks]


def warm(variants: tuple[tuple[str, str, str], ...]) -> int:
    """Load (and build into the cache if needed) the voyage's generated libraries.

    Parameters
    ----------
    variants : tuple of (law, damping, allocator)
        The closed-loop variants the sweep's voyages use (``control.law``,
        ``vessel.damping``, ``thrusters.solver``).

    Returns
    -------
    int
        The process id (so ``client.run`` shows which processes were warmed).
    """
    from autovoyage.sim.loop import LoopRunner
    from autovoyage.symbolic.closed_loop import LoopOptions

    for law, damping, allocator in variants:  # a runner loads its variant's library (cached)
        LoopRunner(LoopOptions(law, damping=damping, allocator=allocator))
    return os.getpid()
