"""The area the hull sweeps along one path segment, and its clearance from static obstacles.

A local waypoint is only as good as the segment to it: the BINN (thesis ch. 6) chooses cells,
but the vessel follows the C^3 segment (ch. 7.2) at its heading psi_d, and its 2.6 m hull
reaches well outside a 1 m cell. :func:`swept_hull` places the hull outline
(:func:`autovoyage.vessel.outline.hull_outline`) at sampled poses (p_d(theta), psi_d(theta)),
evaluated through the generated ``path_point`` and ``path_heading`` as
:meth:`~autovoyage.pathgen.StepwisePath.sample` does, and joins the convex hulls of consecutive
outlines.

How close that is to the continuous sweep. Let delta be the most any point of the hull moves
between two consecutive samples (m). A body point at radius r from the body origin moves at
most

    v(theta) = |p_d^theta| + r_max |psi_d^theta|     (m per unit theta)

(r_max: the outline's farthest corner, 1.31 m for CSAD), so the samples are chosen from the
segment's arc length and turning: 17 probes at uniform theta, which are samples themselves,
and in each probe interval h enough uniform sub-intervals m that h max(v at its ends) / m <=
SWEEP_STEP. That keeps delta <= SWEEP_STEP as far as the probes resolve the smooth v of a
7th-order segment (they are no proof: between two probes a peak of v can exceed both ends by
up to |v''| h^2 / 8). Then:

1. Consecutive outlines overlap (delta < beam / 2, the centreline's half-width), so the
   sweep has no gaps.
2. The outline is convex, so for straight motion at constant heading (a path's first segment,
   which leaves along its chord) the convex hull of two outlines *is* the area swept between
   them: the union is exact.
3. Otherwise every point of the continuous sweep lies within delta / 2 of the union (a body
   point's track between two samples is a curve of length <= delta between two points of the
   hull, so it stays inside the ellipse on them, at most delta / 2 from their chord). The
   miss is only on the outside of a turn and is about delta^2 kappa / 8 for a track of
   curvature kappa: 5 mm for SWEEP_STEP = 0.2 m on a track of 1 m radius, and at most 2.1 cm
   measured on 600 random segments with legs of 1-8 m, lambda up to 1 and turns up to 150
   degrees (``tests/pathgen/test_sweep.py`` holds it below 3 cm).

A caller that needs a hard guarantee adds delta / 2 (0.1 m) to its clearance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from autovoyage.errors import InputError
from autovoyage.geometry import union_all
from autovoyage.pathgen.stepwise import PathSegment
from autovoyage.types import FloatArray
from autovoyage.vessel.csad import CSADParameters
from autovoyage.vessel.outline import hull_outline

__all__ = ["SWEEP_STEP", "hull_clearance", "swept_hull"]

#: [m] The most any hull point moves between two samples of :func:`swept_hull`; below CSAD's
#: beam / 2 (0.222 m), so consecutive outlines overlap (a narrower hull gets its beam / 2).
SWEEP_STEP = 0.2
_PROBES = 17  # uniform theta probes of the hull's speed bound


def _call_many(name: str, backend: str, *args: object) -> list[FloatArray]:
    from autovoyage.codegen.load import call_many  # late: codegen's targets import symbolic

    return call_many(name, backend, *args)


def _check_segment(segment: object) -> FloatArray:
    if not isinstance(segment, PathSegment):
        raise InputError(f"`segment` must be a PathSegment, got {segment!r}")
    return np.asarray(segment.c, dtype=float)


def _poses(c: FloatArray, thetas: FloatArray, backend: str) -> tuple[FloatArray, FloatArray]:
    """Poses (3, N) [m, m, rad] and the hull-speed terms |p^theta|, |psi^theta| (2, N)."""
    theta = np.asarray(thetas, dtype=float)[None, :]
    p, p_t, _, _ = _call_many("path_point", backend, c, theta)  # one call for all thetas
    psi, psi_t, _ = _call_many("path_heading", backend, c, theta)
    return np.vstack([p, psi]), np.vstack([np.hypot(p_t[0], p_t[1]), np.abs(psi_t[0])])


def _adaptive_poses(c: FloatArray, params: CSADParameters | None, backend: str) -> FloatArray:
    """Poses (3, N) with no hull point moving more than SWEEP_STEP (or B/2) between two.

    The probes are samples too; probe interval j gets m_j uniform sub-intervals, enough for
    the larger hull-speed bound at its two ends.
    """
    r_max = float(np.max(np.hypot(*hull_outline(np.zeros(3), params))))
    step = min(SWEEP_STEP, (params or CSADParameters()).hull.beam / 2)  # outlines overlap
    theta = np.linspace(0.0, 1.0, _PROBES)
    eta, rates = _poses(c, theta, backend)
    speed = rates[0] + r_max * rates[1]  # m per unit theta, bounds every hull point's speed
    bound = np.maximum(speed[:-1], speed[1:]) * np.diff(theta)
    parts = np.maximum(np.ceil(bound / step).astype(int), 1)
    inner = np.concatenate(
        [np.linspace(a, b, m + 1)[1:-1] for a, b, m in zip(theta, theta[1:], parts, strict=False)]
    )
    if inner.size == 0:
        return eta
    eta_in, _ = _poses(c, inner, backend)
    allt = np.concatenate([theta, inner])
    return np.concatenate([eta, eta_in], axis=1)[:, np.argsort(allt, kind="stable")]


def swept_hull(
    segment: PathSegment, *, params: CSADParameters | None = None, samples: int | None = None,
    backend: str = "c",
) -> shapely.Polygon:  # fmt: skip
    """Return the area the hull outline covers while it follows ``segment`` at psi_d.

    The union of the convex hulls of the outlines at consecutive sampled poses
    (p_d(theta), psi_d(theta)), theta in [0, 1]; see the module notes for how close it is to
    the continuous sweep (exact on a straight segment, within SWEEP_STEP / 2 otherwise).

    Parameters
    ----------
    segment : PathSegment
        The segment, e.g. from :meth:`~autovoyage.pathgen.StepwisePath.preview` [m, NED].
    params : CSADParameters, optional
        Vessel whose length and beam give the outline (default: CSAD's).
    samples : int, optional
        Poses at uniform theta, at least 2. Default: enough that no hull point moves more
        than :data:`SWEEP_STEP` (0.2 m; half the beam if that is less) between two of them,
        from the segment's arc length and turning.
    backend : {"c", "casadi"}, optional
        Evaluate the path through the generated C (default) or CasADi's functions.

    Returns
    -------
    shapely.Polygon
        The swept area [m, NED].

    Raises
    ------
    InputError
        ``segment`` is not a PathSegment, or ``samples`` is below 2.

    Examples
    --------
    A path's first segment is straight: the hull sweeps a 10 m + L by B hexagon exactly.

    >>> from autovoyage.pathgen import StepwisePath
    >>> area = swept_hull(StepwisePath([0.0, 0.0]).preview([10.0, 0.0]))
    >>> [round(v, 3) for v in area.bounds]
    [-1.289, -0.222, 11.289, 0.222]
    >>> swept_hull(StepwisePath([0.0, 0.0]).preview([10.0, 0.0]), samples=1)
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: `samples` must be an integer >= 2, got 1
    """
    return union_all(_swept_pieces(segment, params, samples, backend))


def _swept_pieces(segment: PathSegment, params: CSADParameters | None, samples: int | None,
                  backend: str) -> np.ndarray:  # fmt: skip
    """The convex hulls of the outlines at consecutive sampled poses, (N - 1,) polygons:
    their union is :func:`swept_hull`."""
    c = _check_segment(segment)
    if samples is not None and not (isinstance(samples, int | np.integer) and samples >= 2):
        raise InputError(f"`samples` must be an integer >= 2, got {samples!r}")
    if backend not in ("c", "casadi"):
        raise InputError(f"`backend` must be 'c' or 'casadi', got {backend!r}")
    if samples is None:
        eta = _adaptive_poses(c, params, backend)
    else:
        eta, _ = _poses(c, np.linspace(0.0, 1.0, int(samples)), backend)
    corners = hull_outline(eta, params)  # (2, 6, N)
    pairs = np.concatenate([corners[:, :, :-1], corners[:, :, 1:]], axis=1)  # (2, 12, N - 1)
    return shapely.convex_hull(shapely.multipoints(pairs.transpose(2, 1, 0)))  # (N - 1,)


def hull_clearance(
    segment: PathSegment, obstacles: Sequence[BaseGeometry] | BaseGeometry, *,
    params: CSADParameters | None = None, samples: int | None = None, backend: str = "c",
) -> float:  # fmt: skip
    """Return the smallest distance from the hull swept along ``segment`` to the obstacles.

    Parameters
    ----------
    segment : PathSegment
        The segment the hull follows at psi_d [m, NED].
    obstacles : shapely geometry or sequence of them
        Static obstacles [m, NED]; ``None`` and empty geometries are skipped.
    params : CSADParameters, optional
        Vessel whose length and beam give the outline (default: CSAD's).
    samples : int, optional
        Poses along the segment, as for :func:`swept_hull`.
    backend : {"c", "casadi"}, optional
        Generated C (default) or CasADi's functions.

    Returns
    -------
    float
        Distance [m] from :func:`swept_hull` (measured piece by piece: the distance to a
        union is the least distance to its pieces) to ``obstacles``: 0 where they touch
        or overlap, ``inf`` without obstacles. The continuous sweep's clearance is at least
        this less SWEEP_STEP / 2 (module notes), and equal to it on a straight segment.

    Raises
    ------
    InputError
        As :func:`swept_hull`, or an obstacle that is not a shapely geometry.

    Examples
    --------
    Abeam of a straight 10 m segment, a wall 1 m off the track is 1 - B/2 from the hull; with
    nothing around the clearance is infinite:

    >>> from shapely.geometry import box
    >>> from autovoyage.pathgen import StepwisePath
    >>> segment = StepwisePath([0.0, 0.0]).preview([10.0, 0.0])
    >>> round(hull_clearance(segment, [box(2.0, 1.0, 8.0, 2.0)]), 3)
    0.778
    >>> hull_clearance(segment, [])
    inf
    """
    items = [obstacles] if isinstance(obstacles, BaseGeometry) else list(obstacles)
    for k, g in enumerate(items):
        if g is not None and not isinstance(g, BaseGeometry):
            raise InputError(f"obstacle {k} must be a shapely geometry, got {g!r}")
    geoms = np.array([g for g in items if g is not None and not g.is_empty], dtype=object)
    # the distance to a union is the least distance to its pieces: no union is built; a tree
    # of the pieces gives each obstacle its nearest one (fast on a detailed coastline too)
    pieces = _swept_pieces(segment, params, samples, backend)
    if geoms.size == 0:
        return math.inf
    _, d = shapely.STRtree(pieces).query_nearest(geoms, return_distance=True, all_matches=False)
    return float(np.min(d))
