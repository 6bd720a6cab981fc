"""The 8-neighbourhood of a BINN cell: offsets, weights (eq. 6.3-6.4) and the corner rule.

One definition serves both the network (which neighbours a cell receives activity from,
:mod:`autovoyage.planning.binn.dynamics`) and the next-neuron choice (which neighbours the
vessel may move to, :mod:`autovoyage.planning.binn.planner`): activity flows exactly along
the moves the vessel may make.

Corner rule: a diagonal step from cell (i, j) by (di, dj) passes the corner shared by the
cells (i + di, j) and (i, j + dj); if either is an obstacle the step would clip it, so the two
cells are no neighbours (no corner cutting). Straight steps have no such corner.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DIRECTIONS", "corner_cut", "log_weights", "open_neighbours"]

#: Offsets (di across, dj along) of the 8 neighbours, in row-major order.
DIRECTIONS: tuple[tuple[int, int], ...] = tuple(
    (di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)
)


def log_weights(cell: tuple[float, float], mu: float, r0: float | None) -> list[float]:
    """Return log w_ij = log(mu / d_ij) for each of :data:`DIRECTIONS` (eq. 6.4).

    Parameters
    ----------
    cell : (float, float)
        Cell size (along, across) [m].
    mu : float
        Weight constant of eq. 6.4 [m/s], so that w is a rate [1/s] like A and E.
    r0 : float or None
        Neighbour radius [m]: a neighbour at d_ij >= r0 has weight 0 (log weight -inf).
        None: just past the cell diagonal, so all 8 neighbours are connected.

    Returns
    -------
    list of float
        One log weight per direction, in the order of :data:`DIRECTIONS`.
    """
    along, across = cell
    radius = r0 if r0 is not None else 1.01 * np.hypot(along, across)
    out = []
    for di, dj in DIRECTIONS:
        d = np.hypot(di * across, dj * along)
        out.append(float(np.log(mu / d)) if d < radius else -np.inf)
    return out


def corner_cut(obstacle: np.ndarray) -> dict[int, np.ndarray]:
    """Return, per diagonal direction, the cells whose step that way cuts an obstacle corner.

    Parameters
    ----------
    obstacle : ndarray of bool, shape (n_across, n_along)
        Obstacle cells.

    Returns
    -------
    dict of int to ndarray of bool, shape (n_across, n_along)
        Keyed by the index k into :data:`DIRECTIONS` of each diagonal direction (di, dj):
        True at (i, j) where (i + di, j) or (i, j + dj) is an obstacle cell. Cells outside
        the grid are no obstacles.
    """
    obstacle = np.asarray(obstacle, dtype=bool)
    n, m = obstacle.shape
    pad = np.zeros((n + 2, m + 2), dtype=bool)
    pad[1:-1, 1:-1] = obstacle
    return {
        k: pad[1 + di : 1 + di + n, 1 : 1 + m] | pad[1 : 1 + n, 1 + dj : 1 + dj + m]
        for k, (di, dj) in enumerate(DIRECTIONS)
        if di and dj
    }


def open_neighbours(
    obstacle: np.ndarray, cut: dict[int, np.ndarray], cell: tuple[int, int]
) -> list[tuple[int, int]]:
    """Return the neighbours of ``cell`` that it is connected to, in :data:`DIRECTIONS` order.

    Parameters
    ----------
    obstacle : ndarray of bool, shape (n_across, n_along)
        Obstacle cells.
    cut : dict of int to ndarray of bool
        :func:`corner_cut` of ``obstacle``.
    cell : (int, int)
        The cell [i across, j along].

    Returns
    -------
    list of (int, int)
        The cells inside the grid, not obstacles, and not past an obstacle corner.
    """
    n, m = obstacle.shape
    i0, j0 = cell
    out = []
    for k, (di, dj) in enumerate(DIRECTIONS):
        i, j = i0 + di, j0 + dj
        if not (0 <= i < n and 0 <= j < m) or obstacle[i, j]:
            continue
        if k in cut and cut[k][i0, j0]:
            continue  # a diagonal step past an obstacle corner would clip it
        out.append((i, j))
    return out
