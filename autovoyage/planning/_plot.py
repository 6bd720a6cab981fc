"""What every planning plot shares: a north-east map (east to the right, north up), saved."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.axes import Axes
from matplotlib.figure import Figure

__all__ = ["save_ned_map"]


def save_ned_map(fig: Figure, ax: Axes, path: Path | str, *, title: str, legend_loc: str,
                 dpi: int) -> None:  # fmt: skip
    """Label the NED axes of ``ax`` at equal scale, add the legend, save ``fig`` and close it.

    Parameters
    ----------
    fig, ax : matplotlib Figure and Axes
        The map, plotted with east y (m) horizontal and north x (m) vertical.
    path : path
        The PNG to write.
    title : str
        Title of the axes.
    legend_loc : str
        Matplotlib legend location, e.g. ``"best"``.
    dpi : int
        Resolution of the PNG (dots per inch).
    """
    ax.set(xlabel="East y (m)", ylabel="North x (m)", title=title)
    ax.set_aspect("equal")
    ax.legend(loc=legend_loc, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
