"""Pictures of encounters: the hulls at each closest approach, drawn on a voyage's map.

The map axes follow :mod:`autovoyage.sim.report`: east ``y`` on the horizontal axis, north
``x`` on the vertical (``ax.plot(y, x)``). For every other vessel the closest approach is the
least distance between the own hull outline (:func:`~autovoyage.vessel.outline.hull_outline`)
and the vessel's L x B rectangle over the voyage, found on a coarse pass (every
:data:`COARSE_S` seconds) and refined at every step around the coarse minimum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from autovoyage.colregs.cpa import rectangle_outline
from autovoyage.types import FloatArray
from autovoyage.vessel.outline import hull_outline

__all__ = ["COARSE_S", "ClosestApproach", "closest_approaches", "draw_closest_approaches"]

COARSE_S = 1.0  # [s] spacing of the coarse search for each closest approach


@dataclass(frozen=True)
class ClosestApproach:
    """One other vessel's closest approach to the own hull.

    Parameters
    ----------
    vessel : int
        The vessel's index among the scenario's moving obstacles.
    step : int
        The step of the closest approach (``result.t[step]`` is its time).
    t : float
        Its time [s].
    distance : float
        Least distance between the outlines [m] (0 when they touch or overlap).
    own : ndarray, shape (2, 6)
        Own hull outline then, north and east rows [m] (:func:`hull_outline`).
    other : ndarray, shape (4, 2)
        The other vessel's rectangle then, corners (north, east) [m].
    nearest : ndarray, shape (2, 2)
        The nearest points, own first, each (north, east) [m].
    """

    vessel: int
    step: int
    t: float
    distance: float
    own: FloatArray
    other: FloatArray
    nearest: FloatArray


def _distances(result: object, j: int, steps: FloatArray) -> tuple[FloatArray, list, list]:
    r = result
    spec = r.scenario.moving_obstacles[j]  # type: ignore[attr-defined]
    ring = rectangle_outline((0.0, 0.0), spec.heading, spec.size)
    own = hull_outline(r.eta[:, steps])  # type: ignore[attr-defined]  # (2, 6, n)
    hulls = shapely.polygons(own.transpose(2, 1, 0))
    rects = ring[None] + r.moving[j, steps][:, None, :]  # type: ignore[attr-defined]
    return shapely.distance(hulls, shapely.polygons(rects)), hulls, list(rects)


def closest_approaches(result: object) -> list[ClosestApproach]:
    """Return each other vessel's closest approach to the own hull over a voyage.

    Parameters
    ----------
    result : VoyageResult
        The voyage (:func:`~autovoyage.sim.voyage.simulate_voyage`): ``eta`` (3, N + 1),
        ``moving`` (k, N + 1, 2), ``t`` and ``scenario.moving_obstacles`` (the sizes).

    Returns
    -------
    list of ClosestApproach
        One per moving obstacle, in the scenario's order; empty without moving obstacles.
    """
    r = result
    n = r.eta.shape[1]  # type: ignore[attr-defined]
    if n == 0:
        return []
    dt = float(r.t[1] - r.t[0]) if n > 1 else 1.0  # type: ignore[attr-defined]
    every = max(1, int(round(COARSE_S / dt)))
    out = []
    for j in range(len(r.scenario.moving_obstacles)):  # type: ignore[attr-defined]
        coarse = np.arange(0, n, every)
        d, _, _ = _distances(r, j, coarse)
        k = int(coarse[int(np.argmin(d))])
        fine = np.arange(max(k - every, 0), min(k + every + 1, n))
        d, hulls, rects = _distances(r, j, fine)
        i = int(np.argmin(d))
        line = shapely.shortest_line(hulls[i], shapely.Polygon(rects[i]))
        nearest = np.asarray(line.coords, float)
        out.append(ClosestApproach(j, int(fine[i]), float(r.t[fine[i]]), float(d[i]),  # type: ignore[attr-defined]
                                   hull_outline(r.eta[:, fine[i]]), rects[i], nearest))  # type: ignore[attr-defined]  # fmt: skip
    return out


def draw_closest_approaches(ax: object, result: object, *, colour: str = "tab:red",
                            own_colour: str = "tab:blue") -> list[ClosestApproach]:  # fmt: skip
    """Draw each other vessel's hull and the own hull at their closest approach, on a map.

    For every moving obstacle: its rectangle and the own hull outline at the time of the
    least outline distance, a line between the nearest points, and the distance (and time)
    as text. East is the horizontal axis, north the vertical (``ax.plot(y, x)``), as
    :mod:`autovoyage.sim.report` draws its map.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The map axes.
    result : VoyageResult
        The voyage (:func:`closest_approaches`).
    colour, own_colour : str, optional
        Colours of the other vessels and of the own hull.

    Returns
    -------
    list of ClosestApproach
        What was drawn.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> from types import SimpleNamespace
    >>> from autovoyage.sim.scenario import MovingObstacleSpec
    >>> t = np.arange(0.0, 101.0)
    >>> eta = np.stack([0.1 * t, 0 * t, 0 * t])  # north at 0.1 m/s
    >>> moving = np.stack([20 - 0.1 * t, 3 + 0 * t], axis=-1)[None]  # south, 3 m east
    >>> spec = MovingObstacleSpec(start=(20.0, 3.0), heading=np.pi, speed=0.1)
    >>> r = SimpleNamespace(t=t, eta=eta, moving=moving,
    ...                     scenario=SimpleNamespace(moving_obstacles=(spec,)))
    >>> fig, ax = plt.subplots()
    >>> [round(a.distance, 2) for a in draw_closest_approaches(ax, r)]  # 3 m - 0.22 - 0.2
    [2.58]
    >>> plt.close(fig)
    """
    approaches = closest_approaches(result)
    for a in approaches:
        label = "closest approach" if a.vessel == 0 else None
        ax.fill(a.other[:, 1], a.other[:, 0], fc=colour, ec="k", lw=0.8, alpha=0.5,  # type: ignore[attr-defined]
                label=label)  # fmt: skip
        ax.fill(a.own[1], a.own[0], fc=own_colour, ec="k", lw=0.8, alpha=0.35)  # type: ignore[attr-defined]
        (n0, e0), (n1, e1) = a.nearest
        ax.plot([e0, e1], [n0, n1], "k-", lw=1.0)  # type: ignore[attr-defined]
        ax.annotate(f"{a.distance:.2f} m\n(t = {a.t:.0f} s)", ((e0 + e1) / 2, (n0 + n1) / 2),  # type: ignore[attr-defined]
                    xytext=(6, 6), textcoords="offset points", fontsize=8,
                    bbox={"boxstyle": "round,pad=0.2", "fc": "white", "alpha": 0.8})  # fmt: skip
    return approaches
