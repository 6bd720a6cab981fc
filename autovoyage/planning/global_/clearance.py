"""Clearance of straight legs, done geometrically (Algorithm 2 without binary images).

A leg keeps clearance c when the leg buffered by c touches no obstacle and stays inside the
boundary: its distance to every obstacle is at least c and it lies in the boundary shrunk by c.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely import STRtree

from autovoyage.planning.global_.maps import Map
from autovoyage.types import FloatArray

__all__ = ["ClearanceChecker"]

LEG_MEMORY = 65_536  # legs whose answer a checker keeps (then it starts afresh)


class ClearanceChecker:
    """Answers "does this leg keep clearance c?" for one map, with an STRtree of obstacles.

    Parameters
    ----------
    world : Map
        Boundary and obstacles.
    clearance : float
        Required distance c [m] from every leg to every obstacle and to the boundary.
    """

    def __init__(self, world: Map, clearance: float) -> None:
        self.world = world
        self.clearance = float(clearance)
        # the boundary's holes are land too: they count in the distances
        self._obstacles = np.array(world.land(), dtype=object)
        self._tree = STRtree(self._obstacles) if len(self._obstacles) else None
        # A leg from a point outside the land comes within c of it only by coming within c of
        # its outline: the outlines cut into two-point segments, in a tree, make that test
        # cost the same for a coastline of 10^4 vertices as for a square.
        rings = [r for p in self._obstacles for r in (p.exterior, *p.interiors)]
        if rings:
            xy = [shapely.get_coordinates(r) for r in rings]
            seg = np.concatenate([np.stack([c[:-1], c[1:]], axis=1) for c in xy])
            self._segments = shapely.linestrings(seg)
            self._segment_tree = STRtree(self._segments)
        inner = world.boundary.buffer(-self.clearance) if self.clearance > 0 else world.boundary
        self._inner = inner
        shapely.prepare(self._inner)
        self._legs: dict[tuple[float, float, float, float], bool] = {}  # leg_ok's answers

    def legs_ok(self, starts: FloatArray, ends: FloatArray) -> np.ndarray:
        """Check the legs ``starts[k] -> ends[k]`` all at once (vectorised).

        Parameters
        ----------
        starts, ends : array_like, shape (K, 2)
            First and last point of each leg [m, NED].

        Returns
        -------
        ndarray of bool, shape (K,)
            True where the leg lies in the boundary shrunk by c and is at least c from every
            obstacle (exactly c is allowed); with c = 0, where it touches no obstacle.
        """
        starts, ends = np.atleast_2d(starts), np.atleast_2d(ends)
        lines = shapely.linestrings(np.stack([starts, ends], axis=1))
        ok = shapely.covers(self._inner, lines)
        if self._tree is None or not np.any(ok):
            return ok
        idx = np.flatnonzero(ok)
        if self.clearance > 0:
            hits = self._segment_tree.query(lines[idx], predicate="dwithin",
                                            distance=self.clearance)  # fmt: skip
            # dwithin counts a distance of exactly c as a hit; touching at c is allowed.
            if hits.size:
                d = shapely.distance(lines[idx[hits[0]]], self._segments[hits[1]])
                ok[idx[hits[0][d < self.clearance * (1 - 1e-12)]]] = False
        else:
            hits = self._segment_tree.query(lines[idx], predicate="intersects")
            ok[idx[hits[0]]] = False
        # a leg that starts on land and never nears its outline lies inside it
        idx = np.flatnonzero(ok)
        if idx.size:
            inside = self._tree.query(shapely.points(starts[idx]), predicate="intersects")
            ok[idx[inside[0]]] = False
        return ok

    def leg_ok(self, a: FloatArray, b: FloatArray) -> bool:
        """Check one leg a -> b.

        Parameters
        ----------
        a, b : array_like, shape (2,)
            Its ends (north, east) [m].

        Returns
        -------
        bool
            Whether it keeps the clearance, as in :meth:`legs_ok`; a leg asked before is
            answered from memory (a plan asks about half its legs twice).
        """
        a, b = np.asarray(a, float), np.asarray(b, float)
        if a.shape != (2,) or b.shape != (2,):
            return bool(self.legs_ok(a[None], b[None])[0])
        key = (float(a[0]), float(a[1]), float(b[0]), float(b[1]))
        known = self._legs.get(key)
        if known is None:
            known = bool(self.legs_ok(a[None], b[None])[0])
            if len(self._legs) >= LEG_MEMORY:
                self._legs.clear()
            self._legs[key] = known
        return known

    def first_violation(self, waypoints: FloatArray) -> int | None:
        """Return the first leg waypoints[k] -> waypoints[k+1] that violates the clearance.

        Parameters
        ----------
        waypoints : array_like, shape (n, 2)
            Route [m, NED].

        Returns
        -------
        int or None
            Its index k; None when every leg keeps the clearance.
        """
        wp = np.asarray(waypoints, dtype=float)
        ok = self.legs_ok(wp[:-1], wp[1:])
        bad = np.flatnonzero(~ok)
        return int(bad[0]) if bad.size else None

    def point_ok(self, p: FloatArray) -> bool:
        """Return whether a point keeps the clearance to every obstacle and the boundary.

        Parameters
        ----------
        p : array_like, shape (2,)
            Point to test [m, NED].

        Returns
        -------
        bool

            True in the boundary shrunk by c and at least c from every obstacle (c = 0:
            touching none).
        """
        pt = shapely.points(np.asarray(p, dtype=float))
        if not shapely.covers(self._inner, pt):
            return False
        if self._tree is None:
            return True
        if self.clearance == 0:
            return not np.any(self._tree.query(pt, predicate="intersects"))
        near = self._tree.query(pt, predicate="dwithin", distance=self.clearance)
        d = shapely.distance(pt, self._obstacles[near])
        return not np.any(d < self.clearance * (1 - 1e-12))

    def points_in_water(self, points: FloatArray) -> np.ndarray:
        """Return which points lie inside the boundary and outside every land polygon.

        Parameters
        ----------
        points : array_like, shape (K, 2)
            Points [m, NED].

        Returns
        -------
        ndarray of bool, shape (K,)
            True where covered by the boundary (holes excluded) and touching no obstacle;
            no clearance is asked.
        """
        pts = shapely.points(np.atleast_2d(np.asarray(points, dtype=float)))
        ok = shapely.covers(self.world.boundary, pts)
        if self._tree is not None and np.any(ok):
            idx = np.flatnonzero(ok)
            hits = self._tree.query(pts[idx], predicate="intersects")
            ok[idx[hits[0]]] = False
        return ok

    def min_distance(self, waypoints: FloatArray) -> float:
        """Return the smallest distance from any leg of the route to any obstacle.

        Parameters
        ----------
        waypoints : array_like, shape (n, 2)
            The route's polyline [m, NED].

        Returns
        -------
        float
            That distance [m]; inf on a map without obstacles or holes.
        """
        if self._tree is None:
            return float("inf")
        route = shapely.linestrings(np.asarray(waypoints, dtype=float))
        return float(np.min(shapely.distance(route, self._obstacles)))
