"""Guidance figures of a voyage and the targets of issue 12 they are judged against.

Six figures, each measured on a :class:`~autovoyage.sim.voyage.VoyageResult`:

1. rms heading error ``wrap(psi - psi_d)`` after the first ``settle`` seconds [rad];
2. largest position error ``|p - p_d|`` after the first ``settle`` seconds [m];
3. largest commanded ``|tau|`` per axis as a multiple of the intact thrusters' capacity on
   that axis (``ThrustAllocator().capacity()``: X_max, Y_max, N_max), the worst axis;
4. fraction of steps on which the allocation could not meet the demand (``unmet > 1e-9``);
5. smallest distance of the hull outline to any static obstacle, known to the global planner
   or not [m];
6. time to the goal over the nominal time ``L / u_d``, with ``L`` the arc length of the
   generated C^3 path (``result.path.sample``), not the distance sailed.

The pose ``eta`` and the path point ``eta_d`` are compared at the start of each step (the log's
columns). Figures that do not exist (no static obstacle, goal not reached, no step after
``settle``) are None, so the dict is JSON as it stands.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import shapely

from autovoyage.geometry import union_all
from autovoyage.planning.binn import MovingObstacle
from autovoyage.sim.obstacles import static_obstacles
from autovoyage.sim.voyage import VoyageResult
from autovoyage.types import FloatArray
from autovoyage.vessel.outline import hull_outline

__all__ = [
    "GuidanceTargets",
    "check_targets",
    "guidance_metrics",
    "outline_distances",
    "path_length",
    "tau_capacity",
    "wrap_angle",
]

SATURATED = 1e-9  # unmet fraction above which a step counts as saturated
PATH_SAMPLES = 200  # points per path segment for the arc length (1e-6 relative at 50)


@dataclass(frozen=True)
class GuidanceTargets:
    """Bounds of issue 12 on the figures of :func:`guidance_metrics`.

    Parameters
    ----------
    max_rms_heading_error : float
        rms of ``wrap(psi - psi_d)`` after the settling time [rad].
    max_position_error : float
        Largest ``|p - p_d|`` after the settling time [m].
    max_tau_ratio : float
        Largest commanded ``|tau|`` on any axis over that axis' capacity [-].
    max_saturated_fraction : float
        Fraction of steps with an unmet demand [-].
    min_obstacle_distance : float
        Smallest distance of the hull outline to a static obstacle [m].
    max_time_ratio : float
        Time to the goal over ``L / u_d`` (``L`` the generated path's arc length) [-].
    """

    max_rms_heading_error: float = 0.05
    max_position_error: float = 0.15
    max_tau_ratio: float = 3.0
    max_saturated_fraction: float = 0.02
    min_obstacle_distance: float = 0.3
    max_time_ratio: float = 1.25


# figure key -> (bound field, True where the figure must not exceed the bound)
_CHECKS = (
    ("rms_heading_error_rad", "max_rms_heading_error", True),
    ("max_position_error_m", "max_position_error", True),
    ("max_tau_ratio", "max_tau_ratio", True),
    ("saturated_fraction", "max_saturated_fraction", True),
    ("min_obstacle_distance_m", "min_obstacle_distance", False),
    ("time_ratio", "max_time_ratio", True),
)


def wrap_angle(a: FloatArray) -> FloatArray:
    """Wrap angles to [-pi, pi].

    Parameters
    ----------
    a : array_like
        Angles [rad].

    Returns
    -------
    numpy.ndarray
        The same directions as angles in [-pi, pi] [rad].

    Examples
    --------
    >>> wrap_angle([3 * np.pi / 2, 2 * np.pi + 0.1, 0.0]).round(6).tolist()
    [-1.570796, 0.1, 0.0]
    """
    return np.angle(np.exp(1j * np.asarray(a, dtype=float)))


def tau_capacity() -> tuple[float, float, float]:
    """Return the intact thrusters' capacity on each axis (computed once).

    Returns
    -------
    X_max, Y_max, N_max : float
        Largest pure surge force [N], sway force [N] and yaw moment [N m] of
        ``ThrustAllocator().capacity()``: about 8.8 N, 8.7 N and 9.1 N m for CSAD.
    """
    from autovoyage.allocation.capacity import thrust_capacity  # its LPs: when needed

    c = thrust_capacity()
    return float(c.X_max), float(c.Y_max), float(c.N_max)


def outline_distances(r: VoyageResult, *, every: int = 1) -> tuple[float, float]:
    """Return the smallest distances of the hull outline to static and to moving obstacles.

    Parameters
    ----------
    r : VoyageResult
        The voyage; static obstacles are the map's, the land outside its boundary and
        ``r.local_obstacles`` (:func:`static_obstacles`), moving ones their footprints (not
        inflated) at each step.
    every : int, optional
        Check every ``every``-th state (default all of them).

    Returns
    -------
    d_static, d_moving : float
        Distances [m]; ``inf`` where there is no such obstacle.
    """
    k = np.arange(0, r.X.shape[1], every)
    outline = hull_outline(r.eta[:, k])  # (2, 6, N)
    centre = r.eta[:2, k]
    radius = float(np.max(np.linalg.norm(outline - centre[:, None, :], axis=0)))
    static = static_obstacles(r.world, r.local_obstacles)
    d_static = np.inf
    if static:
        land = union_all(static)
        shapely.prepare(land)
        lower, least = _centre_distance_bounds(centre, land)
        d_static = _least_outline_distance(outline, lower, radius, lambda h, i: land, least)
    d_moving = np.inf
    for j, spec in enumerate(r.scenario.moving_obstacles):
        ring = np.asarray(MovingObstacle((0.0, 0.0), spec.heading, spec.speed, spec.size, 1.0)
                          .footprint().exterior.coords)  # fmt: skip
        other = r.moving[j, k]  # (N, 2)
        reach = radius + float(np.max(np.linalg.norm(ring, axis=1)))
        d_centre = np.linalg.norm(centre.T - other, axis=1)
        d = _least_outline_distance(outline, d_centre, reach,
                                    lambda h, i: shapely.polygons(ring[None] + other[i][:, None]))
        d_moving = min(d_moving, d)
    return d_static, d_moving


def _centre_distance_bounds(centre: FloatArray, land: object, stride: int = 16
                            ) -> tuple[FloatArray, float]:  # fmt: skip
    """Lower bounds of every centre's distance to ``land`` and the least of those measured.

    The distance to a set moves by at most as much as the point does (it is 1-Lipschitz), so
    measuring every ``stride``-th centre and subtracting how far each centre lies from its two
    measured neighbours bounds all of them from below; the least measured distance bounds the
    least of all from above. :func:`_least_outline_distance` needs no more (a 16th of
    the point-to-polygon distances).
    """
    n = centre.shape[1]
    k = np.unique(np.r_[np.arange(0, n, stride), n - 1])
    measured = shapely.distance(shapely.points(centre[:, k].T), land)
    before = np.searchsorted(k, np.arange(n), side="right") - 1  # the measured one at or before
    after = np.minimum(before + 1, k.size - 1)
    lower = np.maximum.reduce([
        measured[s] - np.linalg.norm(centre - centre[:, k[s]], axis=0) for s in (before, after)
    ])  # fmt: skip
    return lower, float(np.min(measured))


def _least_outline_distance(outline: FloatArray, d_centre: FloatArray, reach: float,
                            other: Callable, least: float | None = None) -> float:  # fmt: skip
    """The least outline distance over the steps, measured exactly only where it can be least.

    Both outlines contain their centres, so a step's outline distance is at most the centres'
    distance ``d_centre`` and at least ``d_centre - reach`` (``reach``: the outlines' radii
    about their centres). The least over all steps is therefore at most ``min(d_centre)``, and
    only the steps with ``d_centre - reach`` below that can hold it. ``d_centre`` may be lower
    bounds of the centres' distances and ``least`` an upper bound of their least (default
    ``min(d_centre)``): the steps kept are then more, and the answer the same.
    """
    least = np.min(d_centre) if least is None else least
    i = np.flatnonzero(d_centre - reach <= least)
    hulls = shapely.polygons(outline[:, :, i].transpose(2, 1, 0))
    return float(np.min(shapely.distance(hulls, other(hulls, i))))


def path_length(r: VoyageResult) -> float:
    """Return the arc length of the voyage's generated path.

    Parameters
    ----------
    r : VoyageResult
        The voyage.

    Returns
    -------
    float
        Length of the C^3 path over all its segments [m], from ``PATH_SAMPLES`` points a
        segment; 0 for a path without segments.
    """
    if not r.path.segments:
        return 0.0
    p = r.path.sample(PATH_SAMPLES)["p"]
    return float(np.sum(np.linalg.norm(np.diff(p, axis=1), axis=0)))


def guidance_metrics(result: VoyageResult, *, settle: float = 30.0,
                     d_static: float | None = None) -> dict[str, object]:  # fmt: skip
    """Measure the six guidance figures of a voyage (see the module docstring).

    Parameters
    ----------
    result : VoyageResult
        The voyage.
    settle : float, optional
        Settling time [s]: heading and position errors count from this time on.
    d_static : float, optional
        The hull's least distance to static obstacles [m] where already measured
        (``outline_distances(result)[0]``); measured here otherwise.

    Returns
    -------
    dict
        ``rms_heading_error_rad``, ``max_position_error_m`` (after ``settle``),
        ``max_tau_ratio`` (worst axis) and ``tau_ratio`` (X, Y, N), ``saturated_fraction``,
        ``min_obstacle_distance_m``, ``time_ratio``; also ``reached``, ``time_to_goal_s``,
        ``path_length_m`` (the generated path's arc length), ``nominal_time_s``
        (``path_length_m / u_d``) and ``settle_s``. None where a figure does not exist.

    Examples
    --------
    >>> from autovoyage.sim.scenario import scenario_from_dict
    >>> from autovoyage.sim.voyage import simulate_voyage
    >>> scn = scenario_from_dict({"voyage": {"start": [0.0, 0.0], "goal": [3.0, 0.0]},
    ...                           "planner": {"global": False, "cell": [1.0, 1.0]}})
    >>> m = guidance_metrics(simulate_voyage(scn), settle=10.0)
    >>> m["reached"], m["min_obstacle_distance_m"]  # open water: no static obstacle
    (True, None)
    """
    r = result
    n = r.log.shape[1]
    after = r.t[:n] >= settle
    heading_err = wrap_angle(r.eta[2, :n] - r.eta_d[2])[after]
    pos_err = np.linalg.norm(r.eta[:2, :n] - r.eta_d[:2], axis=0)[after]
    ratio = np.max(np.abs(r.tau_commanded), axis=1, initial=0.0) / np.array(tau_capacity())
    if d_static is None:
        d_static, _ = outline_distances(r)
    length = path_length(r)
    nominal = length / r.scenario.speed
    t_goal = float(r.t[-1]) if r.reached else None
    settled = bool(after.any())  # else the means and maxima below are of nothing: None
    return {
        "reached": bool(r.reached),
        "settle_s": float(settle),
        "rms_heading_error_rad": float(np.sqrt(np.mean(heading_err**2))) if settled else None,
        "max_position_error_m": float(np.max(pos_err)) if settled else None,
        "max_tau_ratio": float(np.max(ratio)),
        "tau_ratio": [float(x) for x in ratio],
        "saturated_fraction": float(np.mean(r.unmet > SATURATED)) if n else 0.0,
        "min_obstacle_distance_m": float(d_static) if np.isfinite(d_static) else None,
        "time_to_goal_s": t_goal,
        "path_length_m": length,
        "nominal_time_s": nominal,
        "time_ratio": t_goal / nominal if t_goal is not None and nominal > 0 else None,
    }


def check_targets(metrics: dict[str, object],
                  targets: GuidanceTargets | None = None) -> list[str]:  # fmt: skip
    """Return the targets a voyage misses, each as ``figure value > bound``.

    Parameters
    ----------
    metrics : dict
        As returned by :func:`guidance_metrics`.
    targets : GuidanceTargets, optional
        The bounds (default: issue 12's).

    Returns
    -------
    list of str
        One line per missed target, in the order of the module docstring; empty when all
        are met. A missing time figure (goal not reached) or error figure (nothing after the
        settling time) is a miss; a missing obstacle distance (no static obstacle) is not.

    Examples
    --------
    >>> check_targets({"rms_heading_error_rad": 0.2, "max_position_error_m": 0.1,
    ...                "max_tau_ratio": 1.0, "saturated_fraction": 0.0,
    ...                "min_obstacle_distance_m": None, "time_ratio": None})
    ['rms_heading_error_rad 0.2 > 0.05', 'time_ratio (goal not reached) > 1.25']
    """
    targets = targets or GuidanceTargets()
    missed = []
    for key, bound_name, upper in _CHECKS:
        value, bound = metrics.get(key), getattr(targets, bound_name)
        if value is None:
            if key != "min_obstacle_distance_m":
                why = "goal not reached" if key == "time_ratio" else "no step after settling"
                missed.append(f"{key} ({why}) > {bound:g}")
        elif upper and value > bound:
            missed.append(f"{key} {value:.3g} > {bound:g}")
        elif not upper and value < bound:
            missed.append(f"{key} {value:.3g} < {bound:g}")
    return missed
