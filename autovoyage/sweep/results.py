"""A sweep's results: one table (Parquet and CSV), rates and percentiles, plots.

``results.parquet`` (pyarrow) and ``results.csv`` hold one row per voyage: ``run``,
``grid_point``, ``sample``, a column per varied key (named by the key; a vector key gets one
column per element, ``environment.current[0]``), ``status`` and ``error``, then the voyage's
summary.json figures flattened (:func:`~autovoyage.sweep.worker.flatten_summary`).
``summary.json`` has the success rates and the percentiles of the distance and error
figures; ``parameters.png`` plots success and the least distances against each varied key,
``errors.png`` the distributions of the tracking errors. Each file is written whole (through
a temporary file renamed over it), so a reader never sees half of a table.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["FIGURES", "results_table", "summarize_sweep", "varied_columns", "write_results"]

#: The figures whose percentiles ``summary.json`` reports.
FIGURES = (
    "sim_time_s", "wall_time_s", "path_length_m", "min_obstacle_distance_m",
    "min_moving_obstacle_distance_m", "max_cross_track_error_m", "max_position_error_m",
    "rms_heading_error_rad", "targets.rms_heading_error_rad", "targets.max_position_error_m",
    "targets.max_tau_ratio", "targets.saturated_fraction", "targets.time_ratio",
    "allocation.saturated_steps", "encounter.min_distance_m", "encounter.delay",
    "tracking.final_position_error_m", "tracking.max_position_error_m",
    "tracking.rms_position_error_m", "tracking.final_heading_error_rad", "tracking.z1_ratio",
    "tracking.s_dot_error", "tracking.bias_error",
)  # fmt: skip
_FIRST = ("run", "grid_point", "sample")
_AFTER = ("status", "error", "reached", "reason")
_PERCENTILES = (5, 50, 95)


def _columns(rows: list[dict[str, Any]], varied: list[str]) -> list[str]:
    seen: dict[str, None] = {}
    for row in rows:
        for k in row:
            if not k.startswith("_"):
                seen.setdefault(k, None)
    head = [*_FIRST, *(c for c in varied if c in seen), *(c for c in _AFTER if c in seen)]
    return head + [c for c in seen if c not in head]


def varied_columns(spec_varied: tuple[str, ...], rows: list[dict[str, Any]]) -> list[str]:
    """Return the columns of the varied keys (vector keys split by element).

    Parameters
    ----------
    spec_varied : tuple of str
        :attr:`SweepSpec.varied <autovoyage.sweep.spec.SweepSpec.varied>`.
    rows : list of dict
        The rows.

    Returns
    -------
    list of str
    """
    present = {k for r in rows for k in r}
    out = []
    for key in spec_varied:
        if key in present:
            out.append(key)
        else:
            out += sorted((c for c in present if c.startswith(f"{key}[")),
                          key=lambda c: int(c[len(key) + 1 : -1]))  # fmt: skip
    return out


def results_table(rows: list[dict[str, Any]], varied: list[str]) -> Any:
    """Return the rows as a ``pyarrow.Table`` (columns in the documented order).

    Parameters
    ----------
    rows : list of dict
        One per voyage; keys starting with ``_`` are left out.
    varied : list of str
        The varied columns (:func:`varied_columns`), placed after ``run``.

    Returns
    -------
    pyarrow.Table
    """
    import pyarrow as pa

    cols = _columns(rows, varied)
    data = {}
    for c in cols:
        values = [r.get(c) for r in rows]
        if any(isinstance(v, float) for v in values) and all(
            v is None or (isinstance(v, int | float) and not isinstance(v, bool)) for v in values
        ):  # ints and floats in one column: floats (an int first would fix the type)
            values = [None if v is None else float(v) for v in values]
        elif any(isinstance(v, str) for v in values):
            values = [None if v is None else str(v) for v in values]
        data[c] = values
    return pa.table(data)


def _numbers(rows: list[dict[str, Any]], key: str) -> np.ndarray:
    vals = [r.get(key) for r in rows]
    return np.array([v for v in vals if isinstance(v, int | float) and not isinstance(v, bool)
                     and math.isfinite(v)], dtype=float)  # fmt: skip


def summarize_sweep(rows: list[dict[str, Any]], varied: list[str]) -> dict[str, Any]:
    """Return summary.json: counts, rates and percentiles over the batch.

    Parameters
    ----------
    rows : list of dict
        One per voyage.
    varied : list of str
        The varied columns.

    Returns
    -------
    dict
        ``voyages``, ``failed`` (raised or lost), ``reached`` and ``reached_rate``,
        ``targets_met_rate`` (voyages with no missed target among those that ran), under
        ``figures`` the count, mean, min, p5, p50, p95 and max of each of :data:`FIGURES`
        present, ``errors`` (the first 20 failures: run and error), ``varied`` and, for an
        encounter sweep, ``encounters``
        (:func:`~autovoyage.sweep.encounters.encounter_summary`).
    """
    n = len(rows)
    ok = [r for r in rows if r.get("status") == "ok"]
    reached = sum(bool(r.get("reached")) for r in rows)
    figures = {}
    for key in FIGURES:
        x = _numbers(ok, key)
        if x.size:
            figures[key] = {"count": int(x.size), "mean": float(x.mean()), "min": float(x.min()),
                            **{f"p{p}": float(np.percentile(x, p)) for p in _PERCENTILES},
                            "max": float(x.max())}  # fmt: skip
    met = sum(1 for r in ok if not r.get("targets.missed"))
    from autovoyage.sweep.encounters import encounter_summary

    encounters = encounter_summary(rows)
    extra = {} if encounters is None else {"encounters": encounters}
    return {
        "voyages": n,
        "failed": n - len(ok),
        "reached": reached,
        "reached_rate": reached / n if n else None,
        "targets_met_rate": met / len(ok) if ok else None,
        "figures": figures,
        "errors": [{"run": r["run"], "error": r.get("error")} for r in rows
                   if r.get("status") != "ok"][:20],  # fmt: skip
        "varied": varied,
        **extra,
    }


def _plot_parameters(rows: list[dict[str, Any]], varied: list[str], path: Path) -> None:
    import matplotlib.pyplot as plt

    scalar = [c for c in varied if _numbers(rows, c).size == len(rows) and rows]
    panels = (("reached", "reached (1) or not (0)"),
              ("min_obstacle_distance_m", "hull to static obstacles (m)"),
              ("min_moving_obstacle_distance_m", "hull to moving obstacles (m)"))  # fmt: skip
    n = max(1, len(scalar))
    fig, axes = plt.subplots(n, 3, figsize=(12, 3 * n), squeeze=False)
    for i, col in enumerate(scalar):
        x = np.array([r[col] for r in rows], dtype=float)
        for j, (fig_key, label) in enumerate(panels):
            ax = axes[i, j]
            y = np.array([np.nan if r.get(fig_key) is None else float(r[fig_key]) for r in rows])
            ax.plot(x, y, "o", ms=3, alpha=0.6)
            u = np.unique(x)
            if np.isnan(y).all():
                ax.text(0.5, 0.5, "none in this sweep", ha="center", transform=ax.transAxes)
            elif fig_key == "reached" and len(u) <= 12 and len(u) < len(x):  # rate per value
                ax.plot(u, [np.nanmean(y[x == v]) for v in u], "k-", lw=1, label="rate")
                ax.legend(fontsize=8)
            ax.set(xlabel=col, ylabel=label)
            ax.grid(True)
    if not scalar:
        for ax in axes[0]:
            ax.text(0.5, 0.5, "no scalar varied key", ha="center", transform=ax.transAxes)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_errors(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib.pyplot as plt

    keys = (("max_cross_track_error_m", "max cross-track error (m)"),
            ("max_position_error_m", "max |p - p_d| (m)"),
            ("rms_heading_error_rad", "rms heading error (rad)"))  # fmt: skip
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.5))
    ok = [r for r in rows if r.get("status") == "ok"]
    for ax, (key, label) in zip(axes, keys, strict=True):
        x = _numbers(ok, key)
        if x.size:
            ax.hist(x, bins=min(30, max(5, x.size // 3)))
        ax.set(xlabel=label, ylabel="voyages")
        ax.grid(True)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_results(rows: list[dict[str, Any]], varied: list[str], out: Path,
                  plots: bool = True, interrupted: bool = False) -> dict[str, Any]:  # fmt: skip
    """Write results.parquet, results.csv, summary.json and the plots into ``out``.

    Parameters
    ----------
    rows : list of dict
        One per voyage, in run order.
    varied : list of str
        The varied columns (:func:`varied_columns`).
    out : Path
        Folder; created if missing.
    plots : bool, optional
        Also write parameters.png and errors.png.
    interrupted : bool, optional
        The sweep was interrupted: ``rows`` are the runs that finished, and summary.json
        says ``"interrupted": true``.

    Returns
    -------
    dict
        The summary (as :func:`summarize_sweep`, with ``interrupted``).
    """
    import pyarrow.csv as pcsv
    import pyarrow.parquet as pq

    out.mkdir(parents=True, exist_ok=True)
    table = results_table(rows, varied)
    _atomic(out / "results.parquet", lambda p: pq.write_table(table, p))
    _atomic(out / "results.csv", lambda p: pcsv.write_csv(table, p))
    summary = {**summarize_sweep(rows, varied), "interrupted": interrupted}
    from autovoyage.outputs import json_safe

    text = json.dumps(json_safe(summary), indent=2, allow_nan=False) + "\n"  # strict JSON
    _atomic(out / "summary.json", lambda p: p.write_text(text))
    if plots:
        _atomic(out / "parameters.png", lambda p: _plot_parameters(rows, varied, p))
        _atomic(out / "errors.png", lambda p: _plot_errors(rows, p))
    return summary


def _atomic(path: Path, write: Any) -> None:
    """Write ``path`` through a temporary file beside it, renamed over it when whole.

    A reader sees the previous file or the new one, never half of one; a write that fails
    leaves the previous file and no temporary.
    """
    tmp = path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
