"""Random voyages: obstacle maps of the thesis' scale, start and goal far apart, one per seed.

A map is a rectangle of water (30 m x 30 m by default) with convex obstacles 1-4 m across,
none overlapping another, none within ``clearance + KEEP_OFF`` of the start or the goal. Half
of them are drawn near the straight line from start to goal, so the route has to bend; the
rest anywhere. The planner settings (clearance 2.5 m, BINN cells, acceptance radius, local
area, lambda, step) are those of ``scenarios/complete_fig9_7.toml``, read from the file.

With ``n_local`` > 0 the voyage also meets obstacles that only the local planner sees
(``Scenario.local_obstacles``), 1-2.5 m across like the thesis' local obstacles (Fig. 9.7-9.8):
each comes within ``LOCAL_NEAR`` of the global route (it may lie across it), so the BINN has to
react and the hull passes close to it; each stays ``LOCAL_KEEP_OFF`` from the start, the goal
and the route's turns (the local planner steers to those and refuses one inside an obstacle),
and leaves a passage ``LOCAL_PASSAGE`` wide to every other obstacle and to the boundary.
They are drawn after the route, from streams of their own (``(seed, attempt, LOCAL_STREAM, k)``,
``k < LOCAL_DRAWS``), so the known map of a seed is the same with or without them unless that
map has no room for them.

Each seed gives the same scenario every time. A draw whose obstacles cannot be placed, or on
which the global planner finds no route, is drawn again from the derived seed
``(seed, attempt)``; after ``MAX_ATTEMPTS`` draws that all failed, :class:`InputError` says
why.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPoint, Polygon

from autovoyage.errors import InputError, NoPathError
from autovoyage.inputs import real, show, vector
from autovoyage.planning import GlobalPlanner, Map
from autovoyage.resources import data_dir
from autovoyage.sim.metrics import GuidanceTargets, check_targets, guidance_metrics
from autovoyage.sim.scenario import Scenario, load_scenario
from autovoyage.sim.voyage import simulate_voyage

__all__ = ["TargetCheck", "evaluate_random_voyages", "evaluate_voyage", "random_voyage"]

TEMPLATE = "complete_fig9_7.toml"  # planner settings of the random voyages
MAX_ATTEMPTS = 25  # draws per seed before giving up
PLACE_TRIES = 200  # tries per obstacle within a draw
KEEP_OFF = 1.0  # [m] obstacles stay clearance + KEEP_OFF from start and goal
GAP = 0.5  # [m] smallest distance between two obstacles, and from an obstacle to the boundary
NEAR_LINE = 3.0  # [m] largest offset from the start-goal line of the obstacles drawn near it
LOCAL_SIZE = (1.0, 2.5)  # [m] sizes across of the local obstacles (thesis: 2 m x 2.5 m)
LOCAL_NEAR = 1.0  # [m] largest distance from a local obstacle to the global route
LOCAL_OFFSET = 2.0  # [m] largest offset of a local obstacle's centre from the route
LOCAL_KEEP_OFF = 3.0  # [m] local obstacles stay this far from start, goal and the route's turns
LOCAL_PASSAGE = 2.5  # [m] local obstacle to any other obstacle and to the boundary: at least
# cell across (1 m) + beam (0.44 m) + 2 x hull clearance (0.3 m) = 2.04 m, so that a track of
# BINN cell centres passes with the hull clearance target; rounded up to the route's 2.5 m
LOCAL_STREAM = 1  # third word of the local obstacles' seed (seed, attempt, LOCAL_STREAM, k)
LOCAL_DRAWS = 5  # draws k of the local obstacles on one map before the map is drawn again


def _check_args(seed: int, size: tuple[float, float], n_obstacles: int,
                obstacle_size: tuple[float, float], distance: tuple[float, float],
                speed: float, law: str, duration: float | None,
                n_local: int = 0, current: object = (0.0, 0.0)) -> None:  # fmt: skip
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"`seed` must be an integer >= 0, got {show(seed)}")
    try:
        size = vector(size, "size", 2, lo=0, lo_open=True)
    except InputError:
        raise InputError(f"`size` must be two positive lengths (m), got {show(size)}") from None
    for name, value in (("n_obstacles", n_obstacles), ("n_local", n_local)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
            raise InputError(f"`{name}` must be an integer >= 0, got {show(value)}")
    for name, value, what in (("obstacle_size", obstacle_size, "(smallest, largest)"),
                              ("distance", distance, "(shortest, longest)")):  # fmt: skip
        try:
            lo, hi = vector(value, name, 2, lo=0, lo_open=True)
        except InputError:
            lo, hi = 1.0, 0.0
        if not lo <= hi:
            raise InputError(f"`{name}` must be {what} > 0 m, got {show(value)}")
    try:
        real(speed, "speed", lo=0, lo_open=True)
    except InputError:
        raise InputError(f"`speed` must be positive (m/s), got {show(speed)}") from None
    try:
        vector(current, "current", 2)
    except InputError:
        raise InputError(f"`current` must be two finite numbers (m/s), got {show(current)}"
                         ) from None  # fmt: skip
    if not isinstance(law, str) or law not in ("backstepping", "pid"):
        raise InputError(f'`law` must be "backstepping" or "pid", got {show(law)}')
    if duration is not None:
        try:
            real(duration, "duration", lo=0, lo_open=True)
        except InputError:
            raise InputError(f"`duration` must be positive (s) or None, got {show(duration)}"
                             ) from None  # fmt: skip


def _endpoints(rng: np.random.Generator, size: tuple[float, float], margin: float,
               distance: tuple[float, float]) -> tuple[np.ndarray, np.ndarray] | None:  # fmt: skip
    lo, hi = np.array([margin, margin]), np.array(size) - margin
    for _ in range(PLACE_TRIES):
        start = rng.uniform(lo, hi)
        d, a = rng.uniform(*distance), rng.uniform(0.0, 2 * np.pi)
        goal = start + d * np.array([np.cos(a), np.sin(a)])
        if np.all(goal >= lo) and np.all(goal <= hi):
            return np.round(start, 3), np.round(goal, 3)
    return None


def _obstacle(rng: np.random.Generator, centre: np.ndarray, diameter: float) -> Polygon:
    # 5-8 corners on a circle of the drawn diameter, radii 70-100 % of it: convex, compact
    k = int(rng.integers(5, 9))
    angles = np.sort(rng.uniform(0.0, 2 * np.pi, k))
    radii = diameter / 2 * rng.uniform(0.7, 1.0, k)
    pts = centre + np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])
    hull = MultiPoint(np.round(pts, 3)).convex_hull
    return Polygon(np.round(np.asarray(hull.exterior.coords), 3)) if hull.geom_type == \
        "Polygon" else Polygon()  # fmt: skip


def _extent(poly: Polygon) -> float:
    """Largest distance between two corners [m]: the obstacle's size across."""
    xy = np.asarray(poly.exterior.coords)
    return float(np.max(np.linalg.norm(xy[:, None] - xy[None], axis=-1)))


def _obstacles(rng: np.random.Generator, size: tuple[float, float], n: int,
               obstacle_size: tuple[float, float], start: np.ndarray, goal: np.ndarray,
               keep_off: float) -> list[Polygon] | None:  # fmt: skip
    water = shapely.box(0.0, 0.0, *size)
    ends = shapely.MultiPoint([start, goal])
    line = LineString([start, goal])
    normal = np.array([-(goal - start)[1], (goal - start)[0]]) / line.length
    polys: list[Polygon] = []
    for i in range(n):
        for _ in range(PLACE_TRIES):
            diameter = rng.uniform(*obstacle_size)
            if i % 2 == 0:  # near the straight line, so the route has to bend
                centre = start + rng.uniform(0.2, 0.8) * (goal - start) \
                    + rng.uniform(-NEAR_LINE, NEAR_LINE) * normal  # fmt: skip
            else:
                centre = rng.uniform([0.0, 0.0], size)
            poly = _obstacle(rng, centre, diameter)
            if (poly.is_empty or not poly.is_valid or poly.area < 0.1 * diameter**2
                    or not obstacle_size[0] <= _extent(poly) <= obstacle_size[1]
                    or not water.buffer(-GAP).covers(poly) or poly.distance(ends) < keep_off
                    or any(poly.distance(q) < GAP for q in polys)):  # fmt: skip
                continue
            polys.append(poly)
            break
        else:
            return None
    return polys


def _local_obstacles(rng: np.random.Generator, route: np.ndarray, known: list[Polygon],
                     water: Polygon, n: int) -> list[Polygon] | None:  # fmt: skip
    line = LineString(route)
    corners = shapely.MultiPoint(route)  # start, goal and the turns between them
    polys: list[Polygon] = []
    for _ in range(n):
        for _ in range(PLACE_TRIES):
            diameter = rng.uniform(*LOCAL_SIZE)
            s = rng.uniform(0.0, line.length)  # a point of the route, then off it
            ahead = np.asarray(line.interpolate(min(s + 1e-3, line.length)).coords[0])
            here = np.asarray(line.interpolate(max(s - 1e-3, 0.0)).coords[0])
            tangent = (ahead - here) / np.linalg.norm(ahead - here)
            centre = np.asarray(line.interpolate(s).coords[0]) \
                + rng.uniform(-LOCAL_OFFSET, LOCAL_OFFSET) * np.array([-tangent[1], tangent[0]])
            poly = _obstacle(rng, centre, diameter)
            if (poly.is_empty or not poly.is_valid or poly.area < 0.1 * diameter**2
                    or not LOCAL_SIZE[0] <= _extent(poly) <= LOCAL_SIZE[1]
                    or poly.distance(line) > LOCAL_NEAR
                    or poly.distance(corners) < LOCAL_KEEP_OFF
                    or not water.buffer(-LOCAL_PASSAGE).covers(poly)
                    or any(poly.distance(q) < LOCAL_PASSAGE for q in known + polys)):
                continue  # fmt: skip
            polys.append(poly)
            break
        else:
            return None
    return polys


def _coords(polys: list[Polygon]) -> tuple:
    return tuple(tuple(map(tuple, np.asarray(p.exterior.coords)[:-1].tolist())) for p in polys)


def random_voyage(
    seed: int, *, size: tuple[float, float] = (30.0, 30.0), n_obstacles: int = 8,
    obstacle_size: tuple[float, float] = (1.0, 4.0), distance: tuple[float, float] = (15.0, 25.0),
    speed: float = 0.1, current: tuple[float, float] = (0.0, 0.0), law: str = "backstepping",
    duration: float | None = None, n_local: int = 0,
) -> Scenario:  # fmt: skip
    """Return a random voyage on a random obstacle map (see the module docstring).

    Parameters
    ----------
    seed : int
        Seed (>= 0); the same seed gives the same scenario.
    size : (2,), optional
        North and east extent of the water [m], from the origin.
    n_obstacles : int, optional
        Number of obstacles, all known to the global planner.
    obstacle_size : (2,), optional
        Range of the obstacles' sizes across (largest distance between two corners) [m].
    distance : (2,), optional
        Range of the straight-line distance from start to goal [m].
    speed : float, optional
        u_d [m/s].
    current : (2,), optional
        Constant NED current [m/s].
    law : {"backstepping", "pid"}, optional
        The control law.
    duration : float, optional
        Time limit [s]; default ``2 L / u_d + 100 s`` with L the global route's length.
    n_local : int, optional
        Number of obstacles only the local planner sees, near the global route (see the
        module docstring); 0 (default) gives the voyage without them.

    Returns
    -------
    Scenario
        Named ``random_<seed>`` (``random_<seed>_local<n_local>`` with local obstacles); the
        initial heading points along the route's first leg; ``extra`` holds ``seed``,
        ``attempt`` (the draw used) and ``route_length_m``.

    Raises
    ------
    InputError
        A bad argument, or no draw of ``MAX_ATTEMPTS`` placed the obstacles (the local ones
        included) and had a route.

    Examples
    --------
    >>> scn = random_voyage(3)
    >>> scn.name, len(scn.obstacles), scn.clearance
    ('random_3', 8, 2.5)
    >>> random_voyage(3) == scn  # deterministic
    True
    >>> near = random_voyage(3, n_local=2)  # the same known map, two local obstacles on it
    >>> near.name, len(near.local_obstacles), near.obstacles == scn.obstacles
    ('random_3_local2', 2, True)
    >>> random_voyage(0, n_obstacles=400)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: cannot place `n_obstacles` = 400 obstacles ...
    """
    _check_args(seed, size, n_obstacles, obstacle_size, distance, speed, law, duration, n_local,
                current)  # fmt: skip
    size = (float(size[0]), float(size[1]))
    template = load_scenario(data_dir("scenarios") / TEMPLATE)
    margin = template.clearance + GAP
    if distance[0] > math.hypot(size[0] - 2 * margin, size[1] - 2 * margin):
        raise InputError(
            f"`distance` = {distance!r} does not fit in `size` = {size!r} with {margin:g} m "
            "to the boundary; shorten it or enlarge the water"
        )
    boundary = ((0.0, 0.0), (size[0], 0.0), (size[0], size[1]), (0.0, size[1]))
    failures = {"placement": 0, "route": 0, "local": 0}
    for attempt in range(MAX_ATTEMPTS):
        rng = np.random.default_rng((int(seed), attempt))
        ends = _endpoints(rng, size, margin, distance)
        if ends is None:
            failures["placement"] += 1
            continue
        polys = _obstacles(rng, size, n_obstacles, obstacle_size, *ends,
                           template.clearance + KEEP_OFF)  # fmt: skip
        if polys is None:
            failures["placement"] += 1
            continue
        start, goal = ends
        obstacles = _coords(polys)
        try:
            world = Map.from_coordinates([list(o) for o in obstacles], list(boundary))
            route = GlobalPlanner(world, template.clearance).plan(start, goal)
        except (NoPathError, InputError):
            failures["route"] += 1
            continue
        local: list[Polygon] = []
        if n_local:
            for k in range(LOCAL_DRAWS):  # on the same map while it has room for them
                rng_local = np.random.default_rng((int(seed), attempt, LOCAL_STREAM, k))
                local = _local_obstacles(rng_local, route.waypoints, polys,
                                         shapely.box(0.0, 0.0, *size), n_local)  # fmt: skip
                if local is not None:
                    break
            if local is None:
                failures["local"] += 1
                continue
        leg = route.waypoints[1] - route.waypoints[0]
        return replace(
            template, start=tuple(start.tolist()), goal=tuple(goal.tolist()),
            heading=float(np.arctan2(leg[1], leg[0])), speed=float(speed), boundary=boundary,
            obstacles=obstacles, map_file=None, local_obstacles=_coords(local), moving_obstacles=(),
            current=(float(current[0]), float(current[1])), law=law,
            duration=float(duration) if duration is not None
            else float(math.ceil(2 * route.length / speed + 100.0)),
            name=f"random_{seed}" + (f"_local{n_local}" if n_local else ""),
            extra={"seed": int(seed), "attempt": attempt, "route_length_m": route.length},
        )  # fmt: skip
    if failures["placement"] == MAX_ATTEMPTS:
        raise InputError(
            f"cannot place `n_obstacles` = {n_obstacles} obstacles of {obstacle_size[0]:g}-"
            f"{obstacle_size[1]:g} m in {size[0]:g} m x {size[1]:g} m, {GAP:g} m apart and "
            f"{margin + KEEP_OFF - GAP:g} m from start and goal ({MAX_ATTEMPTS} draws); lower "
            "`n_obstacles` or `obstacle_size`, or enlarge `size`"
        )
    if failures["local"] == MAX_ATTEMPTS:
        raise InputError(
            f"cannot place `n_local` = {n_local} local obstacles of {LOCAL_SIZE[0]:g}-"
            f"{LOCAL_SIZE[1]:g} m within {LOCAL_NEAR:g} m of the route, {LOCAL_KEEP_OFF:g} m "
            f"from its waypoints and {LOCAL_PASSAGE:g} m from the other obstacles "
            f"({MAX_ATTEMPTS} draws); lower `n_local`"
        )
    local_note = f", {failures['local']} the local ones" if n_local else ""
    raise InputError(
        f"no route on {failures['route']} of {MAX_ATTEMPTS} draws for seed {seed} "
        f"({failures['placement']} could not place the obstacles{local_note}); lower "
        "`n_obstacles`"
    )


@dataclass(frozen=True)
class TargetCheck:
    """A voyage's guidance figures and the targets it misses.

    Parameters
    ----------
    name : str
        The scenario's name.
    metrics : dict
        As :func:`~autovoyage.sim.metrics.guidance_metrics`.
    missed : list of str
        As :func:`~autovoyage.sim.metrics.check_targets`; empty when every target is met.
    """

    name: str
    metrics: dict
    missed: list


def evaluate_voyage(scenario: Scenario, *, targets: GuidanceTargets | None = None,
                    settle: float = 30.0, backend: str = "c") -> TargetCheck:  # fmt: skip
    """Simulate a voyage and check it against the guidance targets.

    Parameters
    ----------
    scenario : Scenario
        The voyage, e.g. ``random_voyage(seed)`` or ``load_scenario(path)``.
    targets : GuidanceTargets, optional
        The bounds (default: issue 12's).
    settle : float, optional
        Settling time [s] before heading and position errors count.
    backend : {"c", "casadi"}, optional
        As :func:`~autovoyage.sim.voyage.simulate_voyage`.

    Returns
    -------
    TargetCheck
        Figures and missed targets; a test asserts ``not check.missed``.
    """
    m = guidance_metrics(simulate_voyage(scenario, backend=backend), settle=settle)
    return TargetCheck(scenario.name, m, check_targets(m, targets))


def evaluate_random_voyages(
    seeds: Iterable[int] = range(20), *, targets: GuidanceTargets | None = None
) -> list[TargetCheck]:
    """Check the default random voyages of ``seeds`` against the guidance targets.

    Parameters
    ----------
    seeds : iterable of int, optional
        Seeds of :func:`random_voyage` (default 0-19, the issue's set of 20 maps).
    targets : GuidanceTargets, optional
        The bounds (default: issue 12's).

    Returns
    -------
    list of TargetCheck
        One per seed, in order.
    """
    return [evaluate_voyage(random_voyage(int(s)), targets=targets) for s in seeds]
