"""Summary, trajectory table and plots of a voyage (as the thesis' Fig. 9.7 and 9.8).

summary.json is strict JSON (a figure that does not exist or is not finite is ``null``); the
trajectory is written as CSV, Parquet or NPZ (:data:`TRAJECTORY_FORMATS`), every step; the
plots draw decimated series (at most :data:`PLOT_POINTS` points a line), so a long voyage
plots as fast as a short one.
"""

from __future__ import annotations

import contextlib
import json
import math
from pathlib import Path

import numpy as np

from autovoyage.beside import Helper, beside
from autovoyage.sim.metrics import check_targets, guidance_metrics, outline_distances
from autovoyage.sim.metrics import wrap_angle as _wrap
from autovoyage.errors import InputError
from autovoyage.outputs import json_safe
from autovoyage.sim.voyage import VoyageResult
from autovoyage.symbolic.layout import LOG, STATE
from autovoyage.types import FloatArray
from autovoyage.vessel import Azimuths
from autovoyage.vessel.outline import hull_outline

__all__ = ["OUTPUT_FILES", "PLOT_POINTS", "TRAJECTORY_FORMATS", "json_safe", "summarize",
           "write_outputs", "write_trajectory"]  # fmt: skip

TRAJECTORY_FORMATS = ("csv", "parquet", "npz")
"""Formats of the trajectory file: ``trajectory.csv``, ``.parquet`` (pyarrow) or ``.npz``."""

OUTPUT_FILES = ("summary.json", *(f"trajectory.{f}" for f in TRAJECTORY_FORMATS), "map.png",
                "timeseries.png", "animation.gif", "animation.mp4")  # fmt: skip
"""Every file a voyage's results folder can hold."""

PLOT_POINTS = 4000
"""Most points of one plotted line; longer series are decimated keeping each bin's extremes."""


def summarize(r: VoyageResult) -> dict[str, object]:
    """Return the summary.json content.

    Parameters
    ----------
    r : VoyageResult

    Returns
    -------
    dict
        Whether and why the voyage ended, times, path length, closest approaches, tracking
        errors, C^3 continuity at joints, allocation statistics, events, and under
        ``targets`` the figures of :func:`~autovoyage.sim.metrics.guidance_metrics` with the
        targets they miss (``missed``, :func:`~autovoyage.sim.metrics.check_targets`).
    """
    eta = r.eta
    n = r.log.shape[1]
    p_d = r.eta_d[:2]
    err = eta[:2, :n] - p_d
    tangent = np.gradient(p_d, axis=1) if n >= 2 else np.zeros_like(p_d)  # n < 2: no tangent
    norm = np.linalg.norm(tangent, axis=0)
    ok = norm > 1e-12
    cross = np.abs(err[0] * tangent[1] - err[1] * tangent[0])[ok] / norm[ok]
    heading_err = _wrap(eta[2, :n] - r.eta_d[2])
    d_static, d_moving = outline_distances(r) if n else (np.inf, np.inf)
    targets = guidance_metrics(r, d_static=d_static) if n else {}
    thrust = r.thrust
    jumps = r.path.joint_jumps() if len(r.path.segments) > 1 else np.zeros(5)
    steps = r.X.shape[1] - 1
    sim_time = float(r.t[-1])
    summary: dict[str, object] = {
        "scenario": r.scenario.name,
        "reached": bool(r.reached),
        "reason": r.reason,
        "interrupted": bool(r.interrupted),
        "diverged": bool(r.diverged),
        "backend": r.backend,
        "sim_time_s": sim_time,
        "wall_time_s": r.wall_time_s,
        "real_time_factor": sim_time / r.wall_time_s if r.wall_time_s > 0 and steps else None,
        "steps": int(steps),
        "path_length_m": float(np.sum(np.linalg.norm(np.diff(eta[:2], axis=1), axis=0))),
        "route_waypoints": len(r.route),
        "local_waypoints": len(r.waypoints),
        # None where there is no such obstacle (JSON has no infinity)
        "min_obstacle_distance_m": float(d_static) if np.isfinite(d_static) else None,
        "min_moving_obstacle_distance_m": float(d_moving) if np.isfinite(d_moving) else None,
        # the hull touched an obstacle or a vessel (a figure of 0 is not a safe pass)
        "contact": bool(min(d_static, d_moving) <= 0.0),
        # None: no step was logged, so there is no such figure
        "max_cross_track_error_m": float(np.max(cross)) if cross.size else None,
        "max_position_error_m": float(np.max(np.linalg.norm(err, axis=0))) if n else None,
        "rms_heading_error_rad": float(np.sqrt(np.mean(heading_err**2))) if n else None,
        "continuity": dict(
            zip(("p", "p_s", "p_ss", "p_sss", "psi_d"), map(float, jumps), strict=True)
        ),  # fmt: skip
        "allocation": {
            "solver": r.scenario.allocator,
            "saturated_steps": int(np.sum(r.unmet > 1e-9)),
            "failures": int(np.sum(r.tier > 1.5)),
            "qp_steps": int(np.sum(np.abs(r.tier - 1.0) < 0.5)),
            "largest_limit_violation_N": float(
                max(np.max(thrust, initial=0.0) - Azimuths().thrust_max, 0.0)
            ),  # fmt: skip
        },
        "events": [{"t": t, "kind": kind, "text": text} for t, kind, text in r.events],
        "targets": {**targets, "missed": check_targets(targets) if targets else []},
    }
    if r.scenario.scale != 1:  # a Froude-scaled voyage: the figures at full scale too
        from autovoyage.sim.froude import full_scale_figures

        summary["full_scale"] = full_scale_figures(summary, r.scenario.scale)
    return summary


# trajectory.csv: (layout, field) per group of columns; the column names are the layouts'
# element labels (x, y, psi, ..., tau_X, thrust_1, ...).
_CSV = ((STATE, "eta"), (STATE, "nu"), (LOG, "eta_d"), (STATE, "s"), (LOG, "tau_commanded"),
        (LOG, "thrust"), (LOG, "alpha"), (STATE, "eta_hat"), (LOG, "unmet"))  # fmt: skip


def write_trajectory(r: VoyageResult, path: Path, trajectory_format: str = "csv") -> None:
    """Write the trajectory file of a voyage: every step's columns, named by the layouts' labels.

    Parameters
    ----------
    r : VoyageResult
    path : Path
        The file to write (``trajectory.csv`` in a results folder).
    trajectory_format : {"csv", "parquet", "npz"}
        CSV (``%.9g``), Parquet (pyarrow) or NPZ (one array per column, exact).
    """
    fmt = trajectory_format
    if fmt not in TRAJECTORY_FORMATS:
        raise InputError(f"`trajectory_format` must be one of {', '.join(TRAJECTORY_FORMATS)}, "
                         f"got {fmt!r}")  # fmt: skip
    n = r.log.shape[1]
    cols = {"t": r.t[:n]}
    for layout, name in _CSV:
        rows = np.atleast_2d(getattr(r, name))[:, :n]
        cols.update(zip(layout.labels_of(name), rows, strict=True))
    if fmt == "npz":
        np.savez(path, **cols)
    elif fmt == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        pq.write_table(pa.table(cols), path)
    else:
        data = np.column_stack(list(cols.values()))
        np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")


def _decimate(t: FloatArray, y: FloatArray, points: int = PLOT_POINTS) -> tuple:
    """Return ``t``, ``y`` (y: (n,) or (m, n)) with at most ``points`` columns.

    Each of ``points // 2`` bins keeps its smallest and largest value, drawn at the bin's
    first and last instants (so a spike stays visible, within one bin of where it was); a
    series already short enough is returned as it is.
    """
    y = np.asarray(y)
    n = t.size
    if n <= points:
        return t, y
    bins = points // 2
    edges = np.linspace(0, n, bins + 1).astype(int)
    rows = np.atleast_2d(y)
    keep = []
    for row in rows:
        lo = np.minimum.reduceat(row, edges[:-1])
        hi = np.maximum.reduceat(row, edges[:-1])
        keep.append((lo, hi))
    # the time of each kept point: the bin's first and last instants
    tt = np.column_stack([t[edges[:-1]], t[edges[1:] - 1]]).ravel()
    yy = np.array([np.column_stack([lo, hi]).ravel() for lo, hi in keep])
    return tt, (yy if y.ndim > 1 else yy[0])


#: What drawing the plots imports: a :class:`~autovoyage.beside.Helper` forked early imports
#: these while the voyage runs.
PLOT_MODULES = ("matplotlib.figure", "matplotlib.backends.backend_agg")
_PNG = {"compress_level": 1}  # PNG compression: 60 ms less a plot for 25 % larger files


def _figure(**kw: object) -> object:
    """A matplotlib Figure drawn off-screen (Agg), without pyplot's machinery."""
    from matplotlib.figure import Figure

    return Figure(**kw)


def _plot_all(r: VoyageResult, out: Path) -> None:
    """map.png and timeseries.png into ``out`` (the work of the plots' child process)."""
    _plot_map(r, out / "map.png")
    _plot_series(r, out / "timeseries.png")


def _plot_map(r: VoyageResult, path: Path, every_s: float = 20.0) -> None:
    fig = _figure(figsize=(8, 8))
    ax = fig.subplots()
    if r.world is not None:
        bx, by = r.world.boundary.exterior.xy
        ax.plot(by, bx, "k-", lw=1)
        for i, o in enumerate(r.world.obstacles):
            ox, oy = o.exterior.xy
            ax.fill(oy, ox, fc="0.6", ec="0.3", label="obstacles" if i == 0 else None)
    for i, o in enumerate(r.local_obstacles):
        ox, oy = o.exterior.xy
        ax.fill(oy, ox, fc="tab:orange", ec="k", alpha=0.6,
                label="unknown to the global planner" if i == 0 else None)  # fmt: skip
    ax.plot(r.route[:, 1], r.route[:, 0], "k--o", lw=0.8, ms=4, label="global route")
    ax.plot(r.waypoints[:, 1], r.waypoints[:, 0], "g.", ms=5, label="local waypoints")
    n = r.log.shape[1]
    every = max(1, r.eta.shape[1] // PLOT_POINTS)  # a smooth track: every k-th point
    ax.plot(r.eta_d[1, ::every], r.eta_d[0, ::every], "c-", lw=1, label="path p_d(s)")
    ax.plot(r.eta[1, ::every], r.eta[0, ::every], "b-", lw=1.2, label="CSAD")
    step = max(1, int(round(every_s / r.scenario.dt)))
    for k in range(0, n + 1, step):
        hull = hull_outline(r.eta[:, k])
        ax.fill(hull[1], hull[0], fc="none", ec="b", lw=0.7)
        for j in range(r.moving.shape[0]):
            ax.plot(r.moving[j, k, 1], r.moving[j, k, 0], "rs", ms=3)
    for j in range(r.moving.shape[0]):
        ax.plot(r.moving[j, ::every, 1], r.moving[j, ::every, 0], "r:", lw=1,
                label="moving obstacle" if j == 0 else None)  # fmt: skip
    if r.moving.shape[0] and r.moving.shape[1]:  # each vessel at the closest approach
        from autovoyage.colregs.plots import draw_closest_approaches

        draw_closest_approaches(ax, r)
    scale = r.scenario.scale
    full = "" if scale == 1 else f" (1:{scale:g} model; full scale x {scale:g})"
    ax.set(xlabel=f"East y (m){full}", ylabel="North x (m)",
           title=f"{r.scenario.name}: {'reached' if r.reached else r.reason}")  # fmt: skip
    ax.set_aspect("equal")
    ax.legend(fontsize=8, loc="best")
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.07, top=0.95)  # tight_layout: +0.15 s
    fig.savefig(path, dpi=110, pil_kwargs=_PNG)


def _plot_series(r: VoyageResult, path: Path) -> None:
    n = r.log.shape[1]
    t = r.t[:n]
    fig = _figure(figsize=(10, 11))
    axes = fig.subplots(4, 1, sharex=True)
    series = [  # (axes, label, values): each line decimated on its own, extremes kept
        *((0, lab, e) for lab, e in zip(("x - x_d", "y - y_d"), r.eta[:2, :n] - r.eta_d[:2],
                                        strict=True)),
        (1, "psi - psi_d", _wrap(r.eta[2, :n] - r.eta_d[2])),
        (2, "|nu_xy| (m/s)", np.hypot(r.nu[0, :n], r.nu[1, :n])),
        *((3, lab, row) for lab, row in zip(("tau_X", "tau_Y", "tau_N"), r.tau_commanded,
                                            strict=True)),
    ]  # fmt: skip
    for i, label, values in series:
        axes[i].plot(*_decimate(t, values), label=label)
    axes[0].set(ylabel="position error (m)")
    axes[1].set(ylabel="heading error (rad)")
    axes[2].axhline(r.scenario.speed, color="k", ls="--", lw=0.8, label="u_d")
    axes[2].set(ylabel="speed (m/s)")
    axes[3].set(ylabel="commanded tau (N, N m)", xlabel="t (s)")
    for ax in axes:
        ax.grid(True)
        ax.legend(fontsize=8, loc="upper right")
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.05, top=0.98, hspace=0.08)
    fig.savefig(path, dpi=110, pil_kwargs=_PNG)


def write_outputs(
    r: VoyageResult, out: Path, *, trajectory_format: str = "csv", plots: bool = True,
    animation: str | None = None, helper: Helper | None = None,
) -> dict[str, object]:
    """Write summary.json, the trajectory, map.png and timeseries.png into ``out``.

    The files are written in place; the command line writes them into a temporary folder
    and swaps it in whole (:func:`autovoyage.outputs.results_folder`), so that a reader
    never sees a mix of two runs.

    Parameters
    ----------
    r : VoyageResult
    out : Path
        Folder; created if missing.
    trajectory_format : {"csv", "parquet", "npz"}
        ``trajectory.csv`` (default), ``trajectory.parquet`` (needs pyarrow) or
        ``trajectory.npz`` (one array per column).
    plots : bool
        Draw map.png and timeseries.png (default True).
    animation : {"gif", "mp4"}, optional
        Also write animation.gif or animation.mp4
        (:func:`~autovoyage.sim.animate.write_animation`).
    helper : Helper, optional
        The child process to draw the plots in while the summary and trajectory are written
        (:class:`autovoyage.beside.Helper`; the command line forks one before the voyage,
        which imports matplotlib meanwhile). Default: one forked here where one can fork.

    Returns
    -------
    dict
        The summary (as :func:`summarize`, strict JSON: non-finite figures are None).

    Raises
    ------
    InputError
        An unknown format, or Parquet without pyarrow.
    """
    if not isinstance(r, VoyageResult):
        raise InputError(f"`r` must be a VoyageResult (simulate_voyage), got {type(r).__name__}")
    if not isinstance(out, str | Path):
        raise InputError(f"`out` must be a folder's path, got {type(out).__name__}")
    out = Path(out)
    for above in (out, *out.parents):  # a file in the way: one line, not an OSError
        if above.exists():
            if not above.is_dir():
                raise InputError(f"`out` {out}: {above} is a file, not a folder")
            break
    if trajectory_format not in TRAJECTORY_FORMATS:
        raise InputError(f"`trajectory_format` must be one of {', '.join(TRAJECTORY_FORMATS)}, "
                         f"got {trajectory_format!r}")  # fmt: skip
    if animation is not None and animation not in ("gif", "mp4"):  # checked before any file
        raise InputError(f"`animation` must be 'gif' or 'mp4', got {animation!r}")
    if trajectory_format == "parquet":
        try:
            import pyarrow.parquet  # noqa: F401
        except ImportError:
            raise InputError("the parquet format needs pyarrow (pip install pyarrow)") from None
    out.mkdir(parents=True, exist_ok=True)
    # the plots (matplotlib's import and two figures) are drawn in a child process where
    # one can fork, while this one writes the summary and the trajectory
    if helper is not None and not isinstance(helper, Helper):
        raise InputError(f"`helper` must be an autovoyage.beside.Helper, got "
                         f"{type(helper).__name__}")  # fmt: skip
    if not plots:
        plotting = contextlib.nullcontext()
    elif helper is not None:  # forked earlier (the command line's): the work is pickled to it
        plotting = helper.beside(_plot_all, r, out)
    else:  # a child forked now, which has the voyage in memory already
        plotting = beside(_plot_all, r, out)
    with plotting:
        summary = json_safe(summarize(r))
        (out / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n")
        write_trajectory(r, out / f"trajectory.{trajectory_format}", trajectory_format)
    if animation is not None:
        from autovoyage.sim.animate import write_animation


        write_animation(r, out / f"animation.{animation}")
    return summary
