"""CSAD's hull outline in the horizontal plane: the shape that plots draw and planners sweep."""

from __future__ import annotations

import numpy as np

from autovoyage.errors import InputError
from autovoyage.types import FloatArray
from autovoyage.vessel.csad import CSADParameters

__all__ = ["hull_outline"]


def _body_outline(params: CSADParameters | None) -> FloatArray:
    """Corners of the outline in the body frame, shape (2, 6) [m]: pointed bow, square stern."""
    h = (params or CSADParameters()).hull
    half_l, half_b = h.length_pp / 2, h.beam / 2
    return np.array(
        [[half_l, 0.7 * half_l, -half_l, -half_l, 0.7 * half_l, half_l],
         [0.0, half_b, half_b, -half_b, -half_b, 0.0]]
    )  # fmt: skip


def hull_outline(eta: FloatArray, params: CSADParameters | None = None) -> FloatArray:
    """Return the corners of a pointed-bow hull outline in NED at a pose, or at N poses.

    The outline is convex: a square stern, parallel sides to 0.7 L/2 forward of midships and a
    bow point on the centreline at L/2, about the body origin at Lpp/2. Its first and last
    corners are both the bow point, so the corners draw a closed line.

    Parameters
    ----------
    eta : array_like, shape (3,) or (3, N)
        Pose [x_n (m), y_e (m), psi (rad)], NED; component-major for N poses.
    params : CSADParameters, optional
        Vessel whose length and beam give the outline (default: CSAD's).

    Returns
    -------
    numpy.ndarray, shape (2, 6) or (2, 6, N)
        North and east coordinates of the corners [m], for each pose.

    Raises
    ------
    InputError
        ``eta`` has neither shape (3,) nor (3, N).

    Examples
    --------
    Heading east (psi = pi/2), the bow point lies L/2 = 1.289 m east of the origin:

    >>> hull_outline([0.0, 0.0, np.pi / 2])[:, 0].round(3).tolist()
    [0.0, 1.289]
    >>> hull_outline(np.zeros((3, 4))).shape
    (2, 6, 4)
    """
    pose = np.asarray(eta, dtype=float)
    if pose.ndim not in (1, 2) or pose.shape[0] != 3:
        raise InputError(f"`eta` must have shape (3,) or (3, N), got {pose.shape}")
    body = _body_outline(params)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    north = c[..., None] * body[0] - s[..., None] * body[1] + pose[0][..., None]
    east = s[..., None] * body[0] + c[..., None] * body[1] + pose[1][..., None]
    # (..., 6) per coordinate -> (2, 6) or (2, 6, N), component-major
    return np.stack([north, east]) if pose.ndim == 1 else np.stack([north.T, east.T])
