"""Global route from p0 to pt (thesis ch. 5): roadmap, A*, clearance, reduction, shortening."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

from autovoyage.errors import InputError, NoPathError
from autovoyage.inputs import MAX_COORDINATE, real, show
from autovoyage.pathgen.stepwise import _finite_point as _point  # one check of a point (x, y)
from autovoyage.planning.global_.astar import astar, lazy_theta_star
from autovoyage.planning.global_.cache import cached_roadmap
from autovoyage.planning.global_.clearance import ClearanceChecker
from autovoyage.planning.global_.geo import LocalProjection
from autovoyage.planning.global_.maps import Map
from autovoyage.planning.global_.visibility import (
    FINE_QUAD_SEGS,
    FreeSpace,
    build_free_space,
    free_parts,
    shortest_visible_path,
)
from autovoyage.planning.global_.voronoi import (
    Roadmap,
    build_roadmap,
    check_size,
    default_spacing,
)
from autovoyage.planning.global_.waypoints import (
    path_length,
    merge_close_turns,
    reduce_waypoints,
    remove_collinear,
    shorten,
)
from autovoyage.types import FloatArray

__all__ = ["GlobalPlanner", "Route", "plan_route"]

_CONNECT = 12  # roadmap nodes tried when connecting p0 or pt, nearest first
MERGE_TURNS = 4.0  # turns of the refined route closer than this many clearances become one
REFINE_GAIN = 0.01  # [-] the refined route is taken when this much shorter than the roadmap's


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

    def to_json(self, projection: LocalProjection | None = None) -> dict[str, object]:
        """Return the ``route.json`` content: valid JSON, ``null`` where a figure is not finite.

        Parameters
        ----------
        projection : LocalProjection, optional
            The map's projection (geographic maps): adds ``waypoints_lonlat`` and the frame.

        Returns
        -------
        dict
            ``waypoints`` as a list of [x_north, y_east] [m], ``length`` [m], ``clearance`` [m]
            (None, JSON ``null``, on a map without land) and ``plan_time_s``; with a
            projection also ``waypoints_lonlat`` ([lon, lat] [deg]) and ``frame``. The A* and
            reduced paths are left out.
        """
        out: dict[str, object] = {
            "waypoints": self.waypoints.tolist(), "length": _finite(self.length),
            "clearance": _finite(self.clearance), "plan_time_s": self.plan_time_s,
        }  # fmt: skip
        if projection is not None:
            out["waypoints_lonlat"] = projection.to_lonlat(self.waypoints).tolist()
            out["frame"] = projection.to_json()
        return out


class _QueryAdjacency:
    """The roadmap's neighbour lists with a query's extra links, without copying them."""

    def __init__(self, base: list[list[tuple[int, float]]]) -> None:
        self._base = base
        self._extra: dict[int, list[tuple[int, float]]] = {}

    def __getitem__(self, n: int) -> list[tuple[int, float]]:
        if n in self._extra:
            return self._extra[n]
        return self._base[n] if n < len(self._base) else self._extra.setdefault(n, [])

    def __setitem__(self, n: int, value: list[tuple[int, float]]) -> None:
        self._extra[n] = value

    def link(self, a: int, b: int, w: float) -> None:
        for m, k in ((a, b), (b, a)):
            if m not in self._extra:
                self._extra[m] = list(self._base[m]) if m < len(self._base) else []
            self._extra[m].append((k, w))


def _finite(value: float) -> float | None:
    """Return ``value``, or None (JSON ``null``) where it is inf or NaN."""
    return float(value) if np.isfinite(value) else None


class GlobalPlanner:
    """Roadmap built once per map and clearance; :meth:`plan` answers queries.

    The roadmap and the free space of the visibility refinement come from the roadmap cache
    (:mod:`autovoyage.planning.global_.cache`) when it has them: a second planner on the same
    map and clearance, in this process or a later one, does not rebuild them.

    Parameters
    ----------
    world : Map
        The map to plan on.
    clearance : float
        Required distance [m] from the route to obstacles and to the boundary.
    prune : bool, optional
        Prune the roadmap by the clearance (default). With False, the thesis' roadmap is
        used and Algorithm 2's check with re-search does the work.
    refine : bool, optional
        Refine the roadmap's route by the visibility search among the clearance-inflated
        land corners (default; :mod:`autovoyage.planning.global_.visibility`). False gives
        the roadmap route pulled taut (the planner before the refinement).
    cache : {"disk", "memory", None}, optional
        Where built roadmaps are kept: memory and ``$AUTOVOYAGE_CACHE/roadmaps`` (default),
        memory only, or nowhere.

    Raises
    ------
    InputError
        A bad argument, or a map too detailed for a roadmap
        (:data:`~autovoyage.planning.global_.voronoi.MAX_GENERATORS`), before any work.
    """

    def __init__(
        self, world: Map, clearance: float, *, prune: bool = True, refine: bool = True,
        cache: str | None = "disk",
    ) -> None:  # fmt: skip
        if not isinstance(world, Map):
            raise InputError(f"`world` must be a Map, got {show(world)}")
        clearance = real(clearance, "clearance", lo=0, hi=MAX_COORDINATE, unit="m")  # 1e308: GEOS
        for name, value in (("prune", prune), ("refine", refine)):
            if not isinstance(value, bool | np.bool_):
                raise InputError(f"`{name}` must be True or False, got {show(value)}")
        if not (cache is None or isinstance(cache, str)) or cache not in ("disk", "memory", None):
            raise InputError(f"`cache` must be 'disk', 'memory' or None, got {cache!r}")
        check_size(world, default_spacing(world, float(clearance)))  # before any work
        t0 = time.perf_counter()
        self.world = world
        self.clearance = float(clearance)
        self.refine = bool(refine)
        self.checker = ClearanceChecker(world, self.clearance)

        def build() -> tuple[Roadmap, FreeSpace]:
            return (build_roadmap(world, self.clearance, prune=prune, checker=self.checker),
                    build_free_space(world, self.clearance))  # fmt: skip

        if cache is None:
            (self.roadmap, self.free_space), self.cache_source = build(), "built"
        else:
            self.roadmap, self.free_space, self.cache_source = cached_roadmap(
                world, self.clearance, prune, build, disk=cache == "disk"
            )
        self._adjacency = self.roadmap.neighbours  # read only: queries add links aside
        self._fine_free_space: FreeSpace | None = None  # the last resort's F, on first use
        self._fine_parts: list | None = None  # and its connected parts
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
        for k, hole in enumerate(self.world.boundary.interiors):
            if Polygon(hole).covers(pt):
                raise InputError(
                    f"{label} `{name}` = ({p[0]:g}, {p[1]:g}) lies in hole {k} of the boundary "
                    "(land); move it"
                )
        if not self.world.boundary.covers(pt):
            raise InputError(f"{label} `{name}` = ({p[0]:g}, {p[1]:g}) lies outside the boundary")
        for i, obstacle in enumerate(self.world.obstacles):
            if obstacle.covers(pt):
                raise InputError(
                    f"{label} `{name}` = ({p[0]:g}, {p[1]:g}) lies inside obstacle {i}; move it"
                )
        if not self.checker.point_ok(p):
            d_obs = min((o.distance(pt) for o in self.world.land()), default=np.inf)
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
        order = np.argsort(d)
        # nearest first; when none of those is visible, further out (a point deep in a bay)
        for lo, hi in ((0, _CONNECT), (_CONNECT, 16 * _CONNECT)):
            part = order[lo:hi]
            ok = self.checker.legs_ok(np.repeat(p[None], len(part), axis=0), nodes[part])
            if np.any(ok):
                return [(int(k), float(d[k])) for k in part[ok]]
        return []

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
            p0 or pt outside the boundary, inside an obstacle or closer than the clearance;
            p0 equal to pt (a route of no length is no route).
        NoPathError
            No route keeps the clearance.
        """
        t0 = time.perf_counter()
        p0, pt = _point(p0, "p0"), _point(pt, "pt")
        if np.array_equal(p0, pt):
            raise InputError(f"`p0` and `pt` are the same point ({show(p0[0])}, {show(p0[1])})")
        self.check_endpoints(p0, pt)
        if self.checker.leg_ok(p0, pt):
            direct = np.array([p0, pt])
            return self._route(direct, direct, direct, t0)
        n = len(self.roadmap.nodes)
        start, goal = n, n + 1
        adjacency = _QueryAdjacency(self._adjacency)  # the roadmap's, plus p0's and pt's links
        nodes = np.vstack([self.roadmap.nodes, p0, pt]) if n else np.array([p0, pt])
        for end, p in ((start, p0), (goal, pt)):
            links = self._connect(p)
            if not links:
                return self._without_roadmap(p0, pt, t0, (
                    f"no path: {'start' if end == start else 'goal'} ({p[0]:g}, {p[1]:g}) "
                    f"cannot reach the roadmap while keeping {self.clearance:g} m clearance"
                ))  # fmt: skip
            for k, w in links:
                adjacency.link(end, k, w)
        banned: set[tuple[int, int]] = set()
        for _ in range(len(self.roadmap.edges) + 2):
            ids = astar(nodes, adjacency, start, goal, banned)
            if ids is None:
                return self._without_roadmap(p0, pt, t0, (
                    f"no path from ({p0[0]:g}, {p0[1]:g}) to ({pt[0]:g}, {pt[1]:g}) keeps "
                    f"{self.clearance:g} m clearance"
                ))  # fmt: skip
            path = nodes[ids]
            bad = self.checker.first_violation(path)  # Algorithm 2 on the A* path
            if bad is None:
                break
            banned.add((ids[bad], ids[bad + 1]))  # drop the violating edge, search again
        reduced = reduce_waypoints(remove_collinear(path, self.checker), self.checker)
        best = self._taut(nodes, adjacency, start, goal, banned, reduced)
        if self.refine:
            # The roadmap fixed a route of length L; the visibility search among the inflated
            # land corners inside the ellipse of L finds the shortest, in any homotopy class.
            # It replaces the taut roadmap route only when REFINE_GAIN shorter: its octagon
            # corners come in close pairs, which a vessel sails worse than the roadmap's
            # fewer, spread-out turns; close pairs are merged for half the gain at most.
            # (Refining first and pulling taut only where that finds nothing was 4-7x faster
            # on a coastline, but its routes beat the reduced route, not the taut one: up to
            # 1 % longer, with turns close together that the BINN could not follow.)
            refined = shortest_visible_path(
                self.free_space, p0, pt, bound=path_length(best) * (1 - REFINE_GAIN),
                exact=self.checker.legs_ok, near=best,
            )
            if refined is not None:
                gain = path_length(best) - path_length(refined)
                refined = merge_close_turns(
                    reduce_waypoints(refined, self.checker), self.checker,
                    distance=MERGE_TURNS * max(self.clearance, 1e-3), budget=0.5 * gain,
                )  # fmt: skip
                if self.checker.first_violation(refined) is None:
                    best = refined
        return self._route(path, reduced, best, t0)

    def _without_roadmap(self, p0: FloatArray, pt: FloatArray, t0: float, message: str) -> Route:
        """Where the roadmap finds no route, search the visibility graph alone; else raise.

        The roadmap misses passages whose Voronoi ridges are pruned (generators a clearance
        apart along an outline put ridge vertices up to c / 8 nearer the outline than to
        the generators) or where p0 or pt sees none of its nodes; the visibility search has
        no such gaps, but F's octagons close passages narrower than 2 r = 2.16 c. So last,
        F is built again with corners of :data:`FINE_QUAD_SEGS` segments per quarter turn
        (2 r = 2.0006 c), once per planner: a passage between 2c and 2r wide is found there
        (issue 15: a route 8.008 m wide at c = 4 m between a corner and the boundary).
        """
        # the fine F also without the refinement: it answers whether a route exists at all
        for fine in (False, True) if self.refine else (True,):
            if fine and not self._share_fine_part(p0, pt):
                break  # no part of the fine F holds both: searching one would find nothing
            if fine and self._fine_free_space is None:
                self._fine_free_space = build_free_space(self.world, self.clearance,
                                                         quad_segs=FINE_QUAD_SEGS)  # fmt: skip
            free = self._fine_free_space if fine else self.free_space
            found = shortest_visible_path(free, p0, pt, bound=np.inf, exact=self.checker.legs_ok)
            if found is not None:
                found = reduce_waypoints(found, self.checker)
                if self.checker.first_violation(found) is None:
                    return self._route(found, found, found, t0)
        raise NoPathError(message)

    def _share_fine_part(self, p0: FloatArray, pt: FloatArray) -> bool:
        """Whether p0 and pt lie in (or within r - c of) one connected part of the fine F."""
        if self.clearance <= 0:
            return True  # F is the water itself: the searches above decided
        if self._fine_parts is None:
            self._fine_parts = free_parts(self.world, self.clearance, quad_segs=FINE_QUAD_SEGS)
        if not self._fine_parts:
            return False
        # p0 and pt keep the clearance but may lie between F's arcs and the clearance circles
        slack = self.clearance * (1 / np.cos(np.pi / (4 * FINE_QUAD_SEGS)) - 1) * 1.01 + 1e-9
        parts = np.array(self._fine_parts, dtype=object)
        near0 = shapely.dwithin(parts, Point(p0), slack)
        neart = shapely.dwithin(parts, Point(pt), slack)
        return bool(np.any(near0 & neart))

    def _taut(self, nodes, adjacency, start, goal, banned, reduced) -> FloatArray:  # noqa: ANN001
        """The roadmap's route pulled taut (the planner before the visibility refinement)."""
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
        return min(candidates, key=path_length)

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
    planner = GlobalPlanner(world, clearance, prune=prune, cache="memory")
    route = planner.plan(p0, pt)
    return Route(route.waypoints, route.length, route.clearance, route.astar_path,
                 route.reduced, time.perf_counter() - t0)  # fmt: skip
