"""Closest point of approach (CPA) and time to it (TCPA) of two vessels at constant velocity.

With the other vessel at ``p_t`` moving at ``v_t`` and the own ship at ``p_o`` moving at
``v_o`` (NED, x north, y east), the relative position is ``d = p_t - p_o`` and the relative
velocity ``w = v_t - v_o``. The centre distance ``|d + w t|`` is least at

    t_cpa = -(d . w) / |w|^2        (0 when |w| = 0: the distance never changes)
    d_cpa = |d + w t_cpa|,

a negative ``t_cpa`` means the vessels are already opening. The safety distance of the
issue is between hull outlines, not centres, so :func:`outline_cpa` samples the predicted
outlines (own hull, the other's rectangle) over a horizon and returns the least distance.
"""

from __future__ import annotations

import numpy as np
import shapely

from autovoyage.types import FloatArray
from autovoyage.vessel.outline import hull_outline

__all__ = ["cpa_tcpa", "outline_cpa", "rectangle_outline"]


def cpa_tcpa(p_own: FloatArray, v_own: FloatArray, p_other: FloatArray,
             v_other: FloatArray) -> tuple[float, float]:  # fmt: skip
    """Return the centre distance at the closest point of approach and the time to it.

    Parameters
    ----------
    p_own, p_other : array_like, shape (2,)
        Positions (north, east) [m], NED.
    v_own, v_other : array_like, shape (2,)
        Velocities over ground (north, east) [m/s], NED.

    Returns
    -------
    d_cpa : float
        Centre distance at the CPA [m].
    t_cpa : float
        Time to the CPA [s]; negative when the vessels are opening, 0 when their relative
        velocity is zero.

    Examples
    --------
    Head-on along the x axis, 20 m apart, closing at 0.2 m/s:

    >>> d, t = cpa_tcpa([0, 0], [0.1, 0], [20, 0], [-0.1, 0])
    >>> round(d, 9), round(t, 9)
    (0.0, 100.0)
    >>> cpa_tcpa([0, 0], [0.1, 0], [0, 3], [0.1, 0])  # same velocity: never closer
    (3.0, 0.0)
    """
    d = np.asarray(p_other, float) - np.asarray(p_own, float)
    w = np.asarray(v_other, float) - np.asarray(v_own, float)
    ww = float(w @ w)
    t = 0.0 if ww < 1e-18 else -float(d @ w) / ww
    return float(np.linalg.norm(d + w * t)), t


def rectangle_outline(position: FloatArray, heading: float, size: tuple[float, float]
                      ) -> FloatArray:  # fmt: skip
    """Return the corners of an L x B rectangle about ``position`` along ``heading``.

    Parameters
    ----------
    position : array_like, shape (2,)
        Centre (north, east) [m].
    heading : float
        Direction of the long axis, from north towards east [rad].
    size : (float, float)
        Length L and beam B [m].

    Returns
    -------
    ndarray, shape (4, 2)
        Corners (north, east) [m].

    Examples
    --------
    >>> rectangle_outline([0, 0], 0.0, (2.0, 1.0)).tolist()
    [[-1.0, -0.5], [1.0, -0.5], [1.0, 0.5], [-1.0, 0.5]]
    """
    f = np.array([np.cos(heading), np.sin(heading)])
    s = np.array([-f[1], f[0]])  # starboard: heading + 90 degrees in NED
    half_l, half_b = size[0] / 2, size[1] / 2
    corners = [(-half_l, -half_b), (half_l, -half_b), (half_l, half_b), (-half_l, half_b)]
    return np.array([np.asarray(position, float) + a * f + b * s for a, b in corners])


def outline_cpa(p_own: FloatArray, psi_own: float, v_own: FloatArray, p_other: FloatArray,
                psi_other: float, v_other: FloatArray, size_other: tuple[float, float], *,
                horizon: float, samples: int = 41) -> tuple[float, float]:  # fmt: skip
    """Return the least predicted distance between the hull outlines and when it occurs.

    Both vessels keep their velocity and heading; the own ship is CSAD's outline
    (:func:`~autovoyage.vessel.outline.hull_outline`), the other an L x B rectangle.

    Parameters
    ----------
    p_own, p_other : array_like, shape (2,)
        Positions (north, east) [m], NED.
    psi_own, psi_other : float
        Headings [rad].
    v_own, v_other : array_like, shape (2,)
        Velocities (north, east) [m/s], NED.
    size_other : (float, float)
        The other vessel's length and beam [m].
    horizon : float
        Prediction horizon [s], > 0.
    samples : int, optional
        Times sampled in [0, horizon], with the centre CPA added when it lies inside.

    Returns
    -------
    distance : float
        Least outline distance [m] (0 on contact).
    t : float
        The first sampled time it occurs [s], in [0, horizon].

    Examples
    --------
    >>> d, t = outline_cpa([0, 0], 0.0, [0.1, 0], [20, 0], np.pi, [-0.1, 0], (2.5, 0.4),
    ...                    horizon=200.0)
    >>> round(d, 3), round(t)
    (0.0, 90)
    """
    _, t_c = cpa_tcpa(p_own, v_own, p_other, v_other)
    t = np.linspace(0.0, horizon, samples)
    if 0.0 < t_c < horizon:
        t = np.sort(np.append(t, t_c))
    p_o = np.asarray(p_own, float)[:, None] + np.asarray(v_own, float)[:, None] * t
    own = hull_outline(np.vstack([p_o, np.full_like(t, psi_own)]))  # (2, 6, n)
    own_polys = shapely.polygons(own.transpose(2, 1, 0))
    ring = rectangle_outline((0.0, 0.0), psi_other, size_other)
    p_t = np.asarray(p_other, float)[:, None] + np.asarray(v_other, float)[:, None] * t
    other_polys = shapely.polygons(ring[None] + p_t.T[:, None, :])
    dist = shapely.distance(own_polys, other_polys)
    k = int(np.argmin(dist))
    return float(dist[k]), float(t[k])
