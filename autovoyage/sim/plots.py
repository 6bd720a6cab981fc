"""Plots of simulation results (saved to files, never shown)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from autovoyage.sim.open_water import OpenWaterResult
from autovoyage.vessel.outline import hull_outline  # re-used here and by sim.report

__all__ = ["plot_open_water"]


def plot_open_water(result: OpenWaterResult, path: Path | str, *, every_s: float = 20.0) -> None:
    """Plot the north-east track with the hull outline, and the velocities, to a file.

    Parameters
    ----------
    result : OpenWaterResult
        The run to draw.
    path : path-like
        Image file to write (PNG).
    every_s : float
        Time between hull outlines on the track [s].
    """
    t, x = result.t, result.x
    fig, (ax_map, ax_vel) = plt.subplots(1, 2, figsize=(12, 5))
    ax_map.plot(x[1], x[0], "b-", lw=1, label="track")
    step = max(1, int(round(every_s / (t[1] - t[0]))))
    for k in range(0, len(t), step):
        outline = hull_outline(x[:3, k])
        ax_map.fill(outline[1], outline[0], fc="none", ec="k", lw=0.8)
    ax_map.set(xlabel="East y (m)", ylabel="North x (m)", title="CSAD open-water manoeuvre")
    ax_map.set_aspect("equal")
    ax_map.legend()
    for i, label in ((3, "u (m/s)"), (4, "v (m/s)"), (5, "r (rad/s)")):
        ax_vel.plot(t, x[i], label=label)
    ax_vel.set(xlabel="t (s)", title="Body velocities")
    ax_vel.grid(True)
    ax_vel.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
