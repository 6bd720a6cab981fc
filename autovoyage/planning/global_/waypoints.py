"""Waypoint processing: collinear removal, reduction (Algorithm 3) and a shortening pass.

Every step keeps the clearance: a waypoint is removed or moved only when the legs that result
pass :class:`ClearanceChecker`.
"""

from __future__ import annotations

import numpy as np

from autovoyage.planning.global_.clearance import ClearanceChecker
from autovoyage.types import FloatArray

__all__ = ["merge_close_turns", "path_length", "reduce_waypoints", "remove_collinear", "shorten"]


def path_length(waypoints: FloatArray) -> float:
    """Return the length of the polyline through ``waypoints``.

    Parameters
    ----------
    waypoints : array_like, shape (n, 2)
        Its vertices [m].

    Returns
    -------
    float
        Sum of the leg lengths [m]; 0 for a single point.
    """
    wp = np.asarray(waypoints, dtype=float)
    return float(np.sum(np.linalg.norm(np.diff(wp, axis=0), axis=1)))


def remove_collinear(
    waypoints: FloatArray, checker: ClearanceChecker, *, angle_tol: float = np.deg2rad(3.0)
) -> FloatArray:
    """Drop waypoints where the route turns by less than ``angle_tol``, if legal.

    Legal: the leg that replaces the waypoint's two keeps the clearance. Repeated points are
    always dropped.

    Parameters
    ----------
    waypoints : array_like, shape (n, 2)
        Route [m, NED]; its first and last point are kept.
    checker : ClearanceChecker
        Judges each replacing leg.
    angle_tol : float, optional
        Largest turn that counts as straight [rad].

    Returns
    -------
    ndarray, shape (k, 2)
        The waypoints kept, k <= n, in order.
    """
    wp = [np.asarray(p, dtype=float) for p in waypoints]
    out = [wp[0]]
    for k in range(1, len(wp) - 1):
        a, b, c = out[-1], wp[k], wp[k + 1]
        u, v = b - a, c - b
        nu, nv = np.linalg.norm(u), np.linalg.norm(v)
        if nu < 1e-12 or nv < 1e-12:
            continue  # a repeated point
        turn = np.arccos(np.clip(np.dot(u, v) / (nu * nv), -1.0, 1.0))
        if turn < angle_tol and checker.leg_ok(a, c):
            continue
        out.append(b)
    out.append(wp[-1])
    return np.array(out)


def reduce_waypoints(waypoints: FloatArray, checker: ClearanceChecker) -> FloatArray:
    """Remove P between Q1 and Q2 whenever the leg Q1 -> Q2 is legal (Algorithm 3).

    Parameters
    ----------
    waypoints : array_like, shape (n, 2)
        Route to thin out [m, NED].
    checker : ClearanceChecker
        Clearance test of each shortcut Q1 -> Q2.

    Returns
    -------
    ndarray, shape (k, 2)
        Remaining waypoints, the two ends unchanged.
    """
    wp = [np.asarray(p, dtype=float) for p in waypoints]
    i = 0
    while i + 2 < len(wp):
        if checker.leg_ok(wp[i], wp[i + 2]):
            del wp[i + 1]
        else:
            i += 1
    return np.array(wp)


def shorten(
    waypoints: FloatArray, checker: ClearanceChecker, *, passes: int = 30, tol: float = 1e-3
) -> FloatArray:
    """Go past the thesis: pull the route taut without breaking the clearance.

    1. Visibility pass: from each kept waypoint jump to the farthest later waypoint that is
       reachable by a legal leg.
    2. Corner pulling: move each interior waypoint towards the chord of its neighbours as far
       as the clearance allows (bisection), dropping it when it reaches the chord; repeat
       until the length changes by less than ``tol`` [m].

    Parameters
    ----------
    waypoints : array_like, shape (n, 2)
        Route to pull taut [m, NED].
    checker : ClearanceChecker
        Keeps every moved or new leg legal.
    passes : int, optional
        Most corner-pulling passes.
    tol : float, optional
        Length gain [m] below which the corner pulling stops.

    Returns
    -------
    ndarray, shape (k, 2)
        The taut route: same ends, k <= n, no longer than ``waypoints``.
    """
    wp = [np.asarray(p, dtype=float) for p in waypoints]
    taut = [wp[0]]
    i = 0
    while i < len(wp) - 1:
        j = len(wp) - 1
        while j > i + 1 and not checker.leg_ok(wp[i], wp[j]):
            j -= 1
        taut.append(wp[j])
        i = j
    wp = taut
    for _ in range(passes):
        before = path_length(np.array(wp))
        k = 1
        while k < len(wp) - 1:
            a, p, b = wp[k - 1], wp[k], wp[k + 1]
            ab = b - a
            t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0)
            target = a + t * ab
            if checker.leg_ok(a, b):
                del wp[k]
                continue
            lo, hi = 0.0, 1.0
            for _ in range(20):
                mid = 0.5 * (lo + hi)
                q = p + mid * (target - p)
                if checker.leg_ok(a, q) and checker.leg_ok(q, b):
                    lo = mid
                else:
                    hi = mid
            wp[k] = p + lo * (target - p)
            k += 1
        if before - path_length(np.array(wp)) < tol:
            break
    return np.array(wp)


def merge_close_turns(
    waypoints: FloatArray, checker: ClearanceChecker, *, distance: float, budget: float
) -> FloatArray:
    """Replace two turns closer than ``distance`` by one, where the legs' lines meet.

    A route that hugs a corner turns at two or more close vertices (the octagon corners of
    the visibility refinement); a vessel sails one turn better. For waypoints b, c closer
    than ``distance`` between a and d, the point X where the lines a-b and c-d meet, ahead
    of both, replaces them when a -> X -> d keeps the clearance. Cheapest merges first,
    while the length added stays within ``budget``.

    Parameters
    ----------
    waypoints : array_like, shape (n, 2)
        Route [m, NED]; the ends are kept.
    checker : ClearanceChecker
        Judges the two new legs.
    distance : float
        Turns closer than this [m] are merged.
    budget : float
        Most length [m] the merges may add together.

    Returns
    -------
    ndarray, shape (k, 2)
        The route, k <= n, keeping the clearance where the input did.
    """
    wp = [np.asarray(p, dtype=float) for p in waypoints]
    spent = 0.0
    while True:
        best = None
        for k in range(1, len(wp) - 2):
            a, b, c, d = wp[k - 1], wp[k], wp[k + 1], wp[k + 2]
            if np.linalg.norm(c - b) >= distance:
                continue
            u, v = b - a, d - c
            den = u[0] * v[1] - u[1] * v[0]
            if abs(den) < 1e-12:
                continue
            w = c - a
            s = (w[0] * v[1] - w[1] * v[0]) / den  # X = a + s u = c + t v
            t = (w[0] * u[1] - w[1] * u[0]) / den
            if s < 1.0 or t > 0.0:
                continue  # the lines meet behind b or past c: no single turn there
            x = a + s * u
            old = np.linalg.norm(b - a) + np.linalg.norm(c - b) + np.linalg.norm(d - c)
            cost = np.linalg.norm(x - a) + np.linalg.norm(d - x) - old
            if spent + cost <= budget and (best is None or cost < best[0]):
                if checker.leg_ok(a, x) and checker.leg_ok(x, d):
                    best = (cost, k, x)
        if best is None:
            return np.array(wp)
        cost, k, x = best
        spent += cost
        wp[k : k + 2] = [x]
