"""Run a sweep: voyages grouped into tasks on a Dask client (or in this process), resumable.

Each finished voyage's row is appended to ``OUT/rows.jsonl`` as soon as its task returns
(flushed and synced), so an interrupted sweep loses at most the tasks in flight. A second
run with the same ``OUT`` reads that file and skips every run whose fingerprint (its scenario
document and gains, :class:`~autovoyage.sweep.spec.SweepRun`) already has a row; a changed
run is run again. Failed voyages have rows too and are not retried unless asked; the voyages
of a task whose worker died (``status = "lost"``) are.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from autovoyage.sweep.spec import SweepRun, SweepSpec
from autovoyage.sweep.worker import VoyageTask, _values_columns, gains_of, run_tasks

__all__ = ["SweepOutcome", "finished_rows", "pending_runs", "read_rows", "run_sweep",
           "task_size"]

ROWS = "rows.jsonl"


@dataclass(frozen=True)
class SweepOutcome:
    """What a call of :func:`run_sweep` did.

    Parameters
    ----------
    rows : list of dict
        One row per run of the spec, in its order (reused rows included).
    ran : int
        Voyages run by this call.
    reused : int
        Runs whose row an earlier call had written.
    failed : int
        Rows whose ``status`` is not ``"ok"`` (of all rows): ``"failed"``, the voyage raised;
        ``"lost"``, its worker died (run again by the next call).
    tasks : int
        Tasks submitted by this call.
    task_size : int
        Voyages per task.
    workers : int
        Worker processes (1 in this process).
    wall_time_s : float
        Wall time of this call [s].
    """

    rows: list[dict[str, Any]]
    ran: int
    reused: int
    failed: int
    tasks: int
    task_size: int
    workers: int
    wall_time_s: float


def read_rows(out: Path) -> dict[str, dict[str, Any]]:
    """Read the rows an earlier run wrote, by fingerprint (the last row of each wins).

    Parameters
    ----------
    out : Path
        The sweep's results folder.

    Returns
    -------
    dict of str to dict
        A line cut short by an interruption is ignored.
    """
    path = out / ROWS
    rows: dict[str, dict[str, Any]] = {}
    if not path.is_file():
        return rows
    for line in path.read_text().splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue  # the last line of an interrupted write
        if isinstance(row, dict) and "fingerprint" in row:
            rows[row["fingerprint"]] = row
    return rows


def _finished(out: Path, retry_failed: bool) -> dict[str, dict[str, Any]]:
    retry = {"lost", "failed"} if retry_failed else {"lost"}  # lost: its worker died
    return {fp: r for fp, r in read_rows(out).items() if r.get("status") not in retry}


def pending_runs(spec: SweepSpec, out: Path | str, retry_failed: bool = False) -> list[SweepRun]:
    """Return the runs of ``spec`` that ``out`` has no finished row for.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    out : path-like
        Its results folder.
    retry_failed : bool, optional
        Count failed rows as not finished.

    Returns
    -------
    list of SweepRun
    """
    done = _finished(Path(out), retry_failed)
    return [run for run in spec.runs if run.fingerprint not in done]


def finished_rows(spec: SweepSpec, out: Path | str) -> list[dict[str, Any]]:
    """Return the rows ``out`` has for runs of ``spec``, in run order (an interrupted sweep's).

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    out : path-like
        Its results folder.

    Returns
    -------
    list of dict
        One row per run that has one (``lost`` rows included, as in :func:`run_sweep`),
        with ``run``, ``grid_point`` and ``sample``.
    """
    done = read_rows(Path(out))
    rows = []
    return [_row_of(run, done[run.fingerprint]) for run in spec.runs if run.fingerprint in done]


def _row_of(run: SweepRun, row: dict[str, Any]) -> dict[str, Any]:
    """``run``'s row from the row of the voyage it shares (by fingerprint) with other runs.

    Runs whose scenarios are the same (a variable that only derived keys or the table read,
    or one that leaves the scenario unchanged) are simulated once; each keeps its own index,
    grid point, sample and values.
    """
    out = dict(row)
    out.update(run=run.index, grid_point=run.grid_point, sample=run.sample,
               **_values_columns(run.values))  # fmt: skip
    return out


def task_size(pending: int, workers: int, per_worker: int = 4, cap: int = 16) -> int:
    """Voyages per task: about ``per_worker`` tasks per worker, at most ``cap`` voyages each.

    Parameters
    ----------
    pending : int
        Voyages to run.
    workers : int
        Worker processes.
    per_worker : int, optional
        Tasks per worker to aim for (load balance at the end of the batch).
    cap : int, optional
        Largest task (the rows a worker lost on interruption).

    Returns
    -------
    int

    Examples
    --------
    >>> task_size(200, 2), task_size(10, 4), task_size(10_000, 8)
    (16, 1, 16)
    """
    return max(1, min(cap, math.ceil(pending / max(1, workers * per_worker))))


class _Bar:
    """Sweep progress on stderr, only on a terminal: voyages done, failed, time left."""

    def __init__(self, total: int, done: int, enabled: bool | None) -> None:
        self.total, self.done, self.failed = total, done, 0
        self.start_done, self.t0 = done, time.perf_counter()
        self.on = sys.stderr.isatty() if enabled is None else enabled
        self.show()

    def add(self, rows: list[dict[str, Any]]) -> None:
        self.done += len(rows)
        self.failed += sum(r.get("status") != "ok" for r in rows)
        self.show()

    def show(self) -> None:
        if not self.on:
            return
        frac = self.done / max(self.total, 1)
        elapsed = time.perf_counter() - self.t0
        rate = (self.done - self.start_done) / elapsed if elapsed > 0 else 0.0
        left = f"{(self.total - self.done) / rate:6.0f} s left" if rate > 0 else "          "
        bar = "#" * int(25 * frac)
        sys.stderr.write(f"\rsweep [{bar:<25}] {self.done}/{self.total} voyages, "
                         f"{self.failed} failed, {left}")  # fmt: skip
        sys.stderr.flush()

    def close(self) -> None:
        if self.on:
            sys.stderr.write("\n")


def _chunks(items: list[VoyageTask], size: int) -> Iterator[list[VoyageTask]]:
    for i in range(0, len(items), size):
        yield items[i : i + size]


def _lost(chunk: list[VoyageTask], exc: BaseException) -> list[dict[str, Any]]:
    """Rows for a task that died with its worker (the voyages themselves never raise)."""
    text = str(exc).splitlines()[0] if str(exc) else ""
    return [{"run": t.index, "fingerprint": t.fingerprint, "status": "lost",
             "error": f"task lost: {type(exc).__name__}: {text}", "reached": False,
             "reason": "error"} for t in chunk]  # fmt: skip


def _variants(spec: SweepSpec) -> tuple[tuple[str, str, str], ...]:
    if spec.tracking:  # path-following variants are generated at run time, per process
        return ()
    found = set()
    for run in spec.runs:
        scn = spec.scenario(run)
        found.add((scn.law, scn.damping, scn.allocator))
    return tuple(sorted(found))


def run_sweep(
    spec: SweepSpec, out: Path | str, *, client: Any = None, size: int | None = None,
    keep_trajectories: bool = False, retry_failed: bool = False, progress: bool | None = None,
    on_rows: Callable[[list[dict[str, Any]]], None] | None = None,
) -> SweepOutcome:  # fmt: skip
    """Run every run of ``spec`` that ``out`` has no row for; return all rows.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    out : path-like
        Results folder: ``rows.jsonl`` (appended), ``trajectories/`` with
        ``keep_trajectories``.
    client : distributed.Client, optional
        Where to run the tasks; None runs them one after another in this process.
    size : int, optional
        Voyages per task; default :func:`task_size`.
    keep_trajectories : bool, optional
        Write each voyage's ``trajectories/run-NNNNN.csv``.
    retry_failed : bool, optional
        Run failed runs again instead of keeping their rows.
    progress : bool, optional
        Progress bar on stderr; default: when stderr is a terminal.
    on_rows : callable, optional
        Called with the rows of each finished task (after they are written).

    Returns
    -------
    SweepOutcome
    """
    t0 = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = _finished(out, retry_failed)
    pending = [run for run in spec.runs if run.fingerprint not in done]
    reused = len(spec.runs) - len(pending)
    gains_cache: dict[Path, dict | None] = {}

    def task(run: SweepRun) -> VoyageTask:
        if run.gains is not None and run.gains not in gains_cache:
            gains_cache[run.gains] = gains_of(run.gains)
        return VoyageTask(run.index, run.fingerprint, f"{spec.name}-{run.index:05d}",
                          run.document, str(spec.scenario_path.parent), run.values,
                          gains_cache.get(run.gains) if run.gains else None,
                          keep_trajectories, spec.encounters is not None)  # fmt: skip

    tasks = [task(r) for r in pending]
    workers = 1
    if client is not None:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
    size = size or task_size(len(tasks), workers)
    chunks = list(_chunks(tasks, size))
    bar = _Bar(len(spec.runs), reused, progress)
    if keep_trajectories:
        (out / "trajectories").mkdir(exist_ok=True)
    with (out / ROWS).open("a") as log:

        def record(rows: list[dict[str, Any]]) -> None:
            for row in rows:
                text = row.pop("_trajectory", None)
                if text is not None:
                    (out / "trajectories" / f"run-{row['run']:05d}.csv").write_text(text)
                log.write(json.dumps(row) + "\n")
                done[row["fingerprint"]] = row
            log.flush()
            os.fsync(log.fileno())
            bar.add(rows)
            if on_rows is not None:
                on_rows(rows)

        try:
            if client is None:
                for chunk in chunks:
                    record(run_tasks(chunk))
            elif chunks:
                _run_on(client, spec, chunks, record)
        finally:
            bar.close()
    rows = [_row_of(run, done[run.fingerprint]) for run in spec.runs]
    failed = sum(r.get("status") != "ok" for r in rows)
    return SweepOutcome(rows, len(tasks), reused, failed, len(chunks), size, workers,
                        time.perf_counter() - t0)  # fmt: skip


def _run_on(client: Any, spec: SweepSpec, chunks: list[list[VoyageTask]],
            record: Callable[[list[dict[str, Any]]], None]) -> None:  # fmt: skip
    from distributed import as_completed

    from autovoyage.sweep.plugin import WarmLibraries

    client.register_plugin(WarmLibraries(_variants(spec)))
    futures = {client.submit(run_tasks, chunk, pure=False): chunk for chunk in chunks}
    try:
        for future in as_completed(futures):
            try:
                rows = future.result()
            except Exception as exc:  # noqa: BLE001 - a worker lost with its task
                rows = _lost(futures[future], exc)
            record(rows)
    except BaseException:
        client.cancel(list(futures))
        raise
