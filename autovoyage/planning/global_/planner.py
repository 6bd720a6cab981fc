"""Global route from p0 to pt (thesis ch. 5): roadmap, A*, clearance, reduction, shortening."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from shapely.geometry import Point

from autovoyage.errors import InputError, NoPathError
from autovoyage.pathgen.stepwise import _finite_point as _point  # one check of a point (x, y)
from autovoyage.planning.global_.astar import astar, lazy_theta_star
from autovoyage.planning.global_.clearance import ClearanceChecker
from autovoyage.planning.global_.maps import Map
from autovoyage.planning.global_.voronoi import Roadmap, build_roadmap
from autovoyage.planning.global_.waypoints import (
    path_length,
    reduce_waypoints,
    remove_collinear,
    shorten,
)
from autovoyage.types import FloatArray

__all__ = ["GlobalPlanner", "Route", "plan_route"]

_CONNECT = 12  # roadmap nodes tried when connecting p0 or pt, nearest first


@dataclass(frozen=True)
class Route:
    """Global route from p0 to pt.

    Parameters
    ----------
    waypoints : ndarray, shape (n, 2)
        North, east positions [m] in NED; ``waypoints[0]`` is p0, ``waypoints[-1]`` is pt.
    length : float
        Length of the route [m].
    clearance : float
        Smallest distance [m] from any leg to any obstacle.
    astar_path : ndarray, shape (m, 2)
        The A* path on the roadmap, before collinear removal and reduction.
    reduced : ndarray, shape (k, 2)
        After collinear removal and Algorithm 3, before shortening.
    plan_time_s : float
        Wall time of the query [s], roadmap included when it was built for it.
    """

    waypoints: FloatArray
    length: float
    clearance: float
    astar_path: FloatArray
    reduced: FloatArray
    plan_time_s: float

    def to_json(self) -> dict[str, object]:
        """Return the ``route.json`` content.

        Returns
        -------
        dict
            ``waypoints`` as a list of [x, y], ``length``, ``clearance`` and ``plan_time_s``;
            the A* and reduced paths are left out.
        """
        return {
            "waypoints": self.waypoints.tolist(), "length": self.length,
            "clearance": self.clearance, "plan_time_s": self.plan_time_s,
        }  # fmt: skip


class GlobalPlanner:
    """Roadmap built once per map and clearance; :meth:`plan` answers queries.

    Parameters
    ----------
    world : Map
        The map to plan on.
    clearance : float
        Required distance [m] from the route to obstacles and to the boundary.
    prune : bool, optional
        Prune the roadmap by the clearance (default). With False, the thesis' roadmap is
        used and Algorithm 2's check with re-search does the work.
    """

    def __init__(self, world: Map, clearance: float, *, prune: bool = True) -> None:
        if not (np.isfinite(clearance) and clearance >= 0):
            raise InputError(f"`clearance` must be >= 0, got {clearance!r}")
        t0 = time.perf_counter()
        self.world = world
        self.clearance = float(clearance)
        self.checker = ClearanceChecker(world, self.clearance)
        self.roadmap: Roadmap = build_roadmap(world, self.clearance, prune=prune)
        self._adjacency = self.roadmap.adjacency()
        self.build_time_s = time.perf_counter() - t0

    def check_endpoints(self, p0: FloatArray, pt: FloatArray) -> None:
        """Check that p0 and pt can start and end a route.

        Parameters
        ----------
        p0, pt : array_like, shape (2,)
            Start and goal (north, east) [m].

        Raises
        ------
        InputError
            Unless both lie inside the boundary, outside every obstacle and at least the
            clearance from both.
        """
        self._check_endpoint(_point(p0, "p0"), "p0")
        self._check_endpoint(_point(pt, "pt"), "pt")

    def _check_endpoint(self, p: FloatArray, name: str) -> None:
        pt = Point(p)
        label = "start" if name == "p0" else "goal"
        if not self.world.boundary.covers(pt):
            raise InputError(f"{label} `{name}` = ({p[0]:g}, {p[1]:g}) lies outside the boundary")
        for i, obstacle in enumerate(self.world.obstacles):
            if obstacle.covers(pt):
                raise InputError(
                    f"{label} `{name}` = ({p[0]:g}, {p[1]:g}) lies inside obstacle {i}; move it"
                )
        if not self.checker.point_ok(p):
            d_obs = min((o.distance(pt) for o in self.world.obstacles), default=np.inf)
            d_bnd = self.world.boundary.exterior.distance(pt)
            raise InputError(
                f"{label} `{name}` = ({p[0]:g}, {p[1]:g}) is {min(d_obs, d_bnd):.3g} m from "
                f"an obstacle or the boundary, closer than `clearance` ({self.clearance:g} m); "
                "move it or reduce the clearance"
            )

    def _connect(self, p: FloatArray) -> list[tuple[int, float]]:
        nodes = self.roadmap.nodes
        if len(nodes) == 0:
            return []
        d = np.linalg.norm(nodes - p, axis=1)
        order = np.argsort(d)[:_CONNECT]
        ok = self.checker.legs_ok(np.repeat(p[None], len(order), axis=0), nodes[order])
        return [(int(k), float(d[k])) for k in order[ok]]

    def plan(self, p0: FloatArray, pt: FloatArray) -> Route:
        """Plan the route from ``p0`` to ``pt``.

        Parameters
        ----------
        p0 : array_like, shape (2,)
            Start (north, east) [m].
        pt : array_like, shape (2,)
            Goal [m, NED].

        Returns
        -------
        Route
            The final waypoints with the A* and reduced paths; ``plan_time_s`` times this
            query alone (the roadmap is the planner's).

        Raises
        ------
        InputError
            p0 or pt outside the boundary, inside an obstacle or closer than the clearance.
        NoPathError
            No route keeps the clearance.
        """
        t0 = time.perf_counter()
        p0, pt = _point(p0, "p0"), _point(pt, "pt")
        self.check_endpoints(p0, pt)
        if self.checker.leg_ok(p0, pt):
            direct = np.array([p0, pt])
            return self._route(direct, direct, direct, t0)
        n = len(self.roadmap.nodes)
        start, goal = n, n + 1
        adjacency = [list(a) for a in self._adjacency] + [[], []]
        nodes = np.vstack([self.roadmap.nodes, p0, pt]) if n else np.array([p0, pt])
        for end, p in ((start, p0), (goal, pt)):
            links = self._connect(p)
            if not links:
                raise NoPathError(
                    f"no path: {'start' if end == start else 'goal'} ({p[0]:g}, {p[1]:g}) "
                    f"cannot reach the roadmap while keeping {self.clearance:g} m clearance"
                )
            for k, w in links:
                adjacency[end].append((k, w))
                adjacency[k].append((end, w))
        banned: set[tuple[int, int]] = set()
        for _ in range(len(self.roadmap.edges) + 2):
            ids = astar(nodes, adjacency, start, goal, banned)
            if ids is None:
                raise NoPathError(
                    f"no path from ({p0[0]:g}, {p0[1]:g}) to ({pt[0]:g}, {pt[1]:g}) keeps "
                    f"{self.clearance:g} m clearance"
                )
            path = nodes[ids]
            bad = self.checker.first_violation(path)  # Algorithm 2 on the A* path
            if bad is None:
                break
            banned.add((ids[bad], ids[bad + 1]))  # drop the violating edge, search again
        reduced = reduce_waypoints(remove_collinear(path, self.checker), self.checker)
        # Past the thesis: an any-angle search over the same roadmap finds the passage whose
        # taut route is shortest; both candidates are pulled taut and the shorter is kept.
        blocked = {tuple(sorted(e)) for e in banned}

        def sees(i: int, j: int) -> bool:
            return tuple(sorted((i, j))) not in blocked and self.checker.leg_ok(nodes[i], nodes[j])

        any_angle = lazy_theta_star(nodes, adjacency, start, goal, sees)
        candidates = [shorten(reduced, self.checker)]
        if any_angle is not None:  # its fallback edges are roadmap edges: check them too
            taut = shorten(nodes[any_angle], self.checker)
            if self.checker.first_violation(taut) is None:
                candidates.append(taut)
        best = min(candidates, key=path_length)
        return self._route(path, reduced, best, t0)

    def _route(self, astar_path, reduced, waypoints, t0) -> Route:  # noqa: ANN001
        if self.checker.first_violation(waypoints) is not None:  # pragma: no cover - guard
            raise RuntimeError("internal error: the final route violates the clearance")
        return Route(
            waypoints, path_length(waypoints), self.checker.min_distance(waypoints), astar_path,
            reduced, time.perf_counter() - t0,
        )  # fmt: skip


def plan_route(
    world: Map, p0: FloatArray, pt: FloatArray, *, clearance: float = 1.0, prune: bool = True
) -> Route:
    """Plan one route (the roadmap built for it is included in ``plan_time_s``).

    Parameters
    ----------
    world : Map
        Boundary and obstacles; the roadmap is built for this one query.
    p0, pt : array_like, shape (2,)
        Start and goal of the route [m, NED].
    clearance : float, optional
        Distance [m] the route keeps from obstacles and the boundary.

    prune : bool, optional
        Prune the roadmap by the clearance, as for :class:`GlobalPlanner`.

    Returns
    -------
    Route
        As :meth:`GlobalPlanner.plan` returns it, with the roadmap's build time included.

    Examples
    --------
    >>> from autovoyage.planning import Map
    >>> world = Map.from_coordinates([[[4, -1], [6, -1], [6, 1], [4, 1]]],
    ...                              boundary=[[-2, -5], [12, -5], [12, 5], [-2, 5]])
    >>> route = plan_route(world, (0, 0), (10, 0), clearance=0.5)
    >>> bool(route.clearance >= 0.5), len(route.waypoints) >= 3
    (True, True)
    >>> plan_route(world, (5, 0), (10, 0), clearance=0.5)
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: start `p0` = (5, 0) lies inside obstacle 0; move it
    """
    t0 = time.perf_counter()
    planner = GlobalPlanner(world, clearance, prune=prune)
    route = planner.plan(p0, pt)
    return Route(route.waypoints, route.length, route.clearance, route.astar_path,
                 route.reduced, time.perf_counter() - t0)  # fmt: skip
