"""Heat map of the activity landscape with the chosen cells (as the thesis' Fig. 6.1, 9.3)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from autovoyage.planning._plot import save_ned_map
from autovoyage.planning.binn.planner import LocalPlanner
from autovoyage.types import FloatArray

__all__ = ["plot_landscape"]


def plot_landscape(planner: LocalPlanner, waypoints: FloatArray, path: Path | str,
                   *, title: str = "BINN activity landscape") -> None:  # fmt: skip
    """Save log10 activity of every cell (obstacle cells dark) and the waypoints (NED).

    Parameters
    ----------
    planner : LocalPlanner
        Planner whose landscape, as it is now, is drawn.
    waypoints : array_like, shape (n, 2)
        Chosen path from the start, e.g. :meth:`LocalPlanner.plan_static`'s [m, NED].
    path : path-like
        PNG to write.
    title : str, optional
        Title of the plot.
    """
    grid = planner.grid
    centres = grid.centres()
    logx = planner.net.log_activity() / np.log(10.0)
    shown = np.where(np.isfinite(logx), logx, np.nan)
    fig, ax = plt.subplots(figsize=(8, 7))
    mesh = ax.scatter(centres[..., 1].ravel(), centres[..., 0].ravel(), c=shown.ravel(),
                      cmap="viridis", s=max(4.0, 2.2e4 / shown.size), marker="s")  # fmt: skip
    obs = planner.obstacle
    ax.scatter(centres[obs][:, 1], centres[obs][:, 0], c="k", s=max(4.0, 2.2e4 / obs.size),
               marker="s", label="obstacle neurons")  # fmt: skip
    wp = np.asarray(waypoints)
    ax.plot(wp[:, 1], wp[:, 0], "r.-", lw=1.2, ms=5, label=f"chosen cells ({len(wp)} waypoints)")
    ax.plot(wp[0, 1], wp[0, 0], "ws", mec="k", ms=8, label="start")
    ax.plot(grid.p_next[1], grid.p_next[0], "w*", mec="k", ms=14, label="target")
    fig.colorbar(mesh, ax=ax, label="log10 activity")
    save_ned_map(fig, ax, path, title=title, legend_loc="upper left", dpi=110)
