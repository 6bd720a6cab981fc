"""Summary, trajectory CSV and plots of a voyage (as the thesis' Fig. 9.7 and 9.8)."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from autovoyage.sim.metrics import check_targets, guidance_metrics, outline_distances
from autovoyage.sim.metrics import wrap_angle as _wrap
from autovoyage.sim.plots import hull_outline
from autovoyage.sim.voyage import VoyageResult
from autovoyage.symbolic.layout import LOG, STATE
from autovoyage.vessel import Azimuths

__all__ = ["summarize", "write_outputs"]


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
    d_static, d_moving = outline_distances(r)
    targets = guidance_metrics(r)
    thrust = r.thrust
    jumps = r.path.joint_jumps() if len(r.path.segments) > 1 else np.zeros(5)
    steps = r.X.shape[1] - 1
    sim_time = float(r.t[-1])
    return {
        "scenario": r.scenario.name,
        "reached": bool(r.reached),
        "reason": r.reason,
        "backend": r.backend,
        "sim_time_s": sim_time,
        "wall_time_s": r.wall_time_s,
        "real_time_factor": sim_time / r.wall_time_s if r.wall_time_s > 0 else None,
        "steps": int(steps),
        "path_length_m": float(np.sum(np.linalg.norm(np.diff(eta[:2], axis=1), axis=0))),
        "route_waypoints": len(r.route),
        "local_waypoints": len(r.waypoints),
        # None where there is no such obstacle (JSON has no infinity)
        "min_obstacle_distance_m": float(d_static) if np.isfinite(d_static) else None,
        "min_moving_obstacle_distance_m": float(d_moving) if np.isfinite(d_moving) else None,
        "max_cross_track_error_m": float(np.max(cross)) if cross.size else 0.0,
        "max_position_error_m": float(np.max(np.linalg.norm(err, axis=0))) if n else 0.0,
        "rms_heading_error_rad": float(np.sqrt(np.mean(heading_err**2))) if n else 0.0,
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
        "targets": {**targets, "missed": check_targets(targets)},
    }


# trajectory.csv: (layout, field) per group of columns; the column names are the layouts'
# element labels (x, y, psi, ..., tau_X, thrust_1, ...).
_CSV = ((STATE, "eta"), (STATE, "nu"), (LOG, "eta_d"), (STATE, "s"), (LOG, "tau_commanded"),
        (LOG, "thrust"), (LOG, "alpha"), (STATE, "eta_hat"), (LOG, "unmet"))  # fmt: skip


def _trajectory_csv(r: VoyageResult, path: Path) -> None:
    n = r.log.shape[1]
    cols = {"t": r.t[:n]}
    for layout, name in _CSV:
        rows = np.atleast_2d(getattr(r, name))[:, :n]
        cols.update(zip(layout.labels_of(name), rows, strict=True))
    data = np.column_stack(list(cols.values()))
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")


def _plot_map(r: VoyageResult, path: Path, every_s: float = 20.0) -> None:
    fig, ax = plt.subplots(figsize=(8, 8))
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
    ax.plot(r.eta_d[1], r.eta_d[0], "c-", lw=1, label="path p_d(s)")
    ax.plot(r.eta[1], r.eta[0], "b-", lw=1.2, label="CSAD")
    step = max(1, int(round(every_s / r.scenario.dt)))
    for k in range(0, n + 1, step):
        hull = hull_outline(r.eta[:, k])
        ax.fill(hull[1], hull[0], fc="none", ec="b", lw=0.7)
        for j in range(r.moving.shape[0]):
            ax.plot(r.moving[j, k, 1], r.moving[j, k, 0], "rs", ms=3)
    for j in range(r.moving.shape[0]):
        ax.plot(r.moving[j, :, 1], r.moving[j, :, 0], "r:", lw=1,
                label="moving obstacle" if j == 0 else None)  # fmt: skip
    ax.set(xlabel="East y (m)", ylabel="North x (m)",
           title=f"{r.scenario.name}: {'reached' if r.reached else r.reason}")  # fmt: skip
    ax.set_aspect("equal")
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_series(r: VoyageResult, path: Path) -> None:
    n = r.log.shape[1]
    t = r.t[:n]
    fig, axes = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    err = r.eta[:2, :n] - r.eta_d[:2]
    axes[0].plot(t, err[0], label="x - x_d")
    axes[0].plot(t, err[1], label="y - y_d")
    axes[0].set(ylabel="position error (m)")
    axes[1].plot(t, _wrap(r.eta[2, :n] - r.eta_d[2]), label="psi - psi_d")
    axes[1].set(ylabel="heading error (rad)")
    speed = np.hypot(r.nu[0, :n], r.nu[1, :n])
    axes[2].plot(t, speed, label="|nu_xy| (m/s)")
    axes[2].axhline(r.scenario.speed, color="k", ls="--", lw=0.8, label="u_d")
    axes[2].set(ylabel="speed (m/s)")
    for name, row in zip(("tau_X", "tau_Y", "tau_N"), r.tau_commanded, strict=True):
        axes[3].plot(t, row, label=name)
    axes[3].set(ylabel="commanded tau (N, N m)", xlabel="t (s)")
    for ax in axes:
        ax.grid(True)
        ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_outputs(r: VoyageResult, out: Path) -> dict[str, object]:
    """Write summary.json, trajectory.csv, map.png and timeseries.png into ``out``.

    Parameters
    ----------
    r : VoyageResult
    out : Path
        Folder; created if missing.

    Returns
    -------
    dict
        The summary (as :func:`summarize`).
    """
    out.mkdir(parents=True, exist_ok=True)
    summary = summarize(r)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    _trajectory_csv(r, out / "trajectory.csv")
    _plot_map(r, out / "map.png")
    _plot_series(r, out / "timeseries.png")
    return summary
