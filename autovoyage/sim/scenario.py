"""Scenario files (TOML): what a voyage is made of, validated key by key.

Every key has a default that follows the thesis; an unknown key, a value of the wrong type or
shape is an :class:`InputError` that names the key. See README "Scenario files".
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from autovoyage.colregs.situation import ColregSettings
from autovoyage.errors import InputError
from autovoyage.inputs import (
    MAX_COORDINATE,
    choice,
    flag,
    integer,
    load_toml,
    real,
    show,
    suggest,
    vector,
)

__all__ = [
    "BINN_BYTES_PER_CELL",
    "DT_MAX",
    "DT_MIN",
    "POSITION_NOISE_MAX",
    "U_MAX",
    "MovingObstacleSpec",
    "Scenario",
    "load_scenario",
    "scenario_from_dict",
]

# Bounds of the step (issue 16, item 1). The closed-loop step turns the state to NaN above
# dt = 2.29-2.63 s (bisected on complete_fig9_7, current_beam, obstacle_course_fig9_5 and
# head_on_fig9_6, backstepping and PID: the first dt whose voyage leaves 1 km or goes NaN
# within 800 s). Well below that the result degrades first: on complete_fig9_7 the largest
# cross-track error is 0.135 m at dt = 0.02-0.1 s, 0.143 m at 0.5 s, 0.204 m at 1.0 s and
# 3.34 m at 1.5 s (0.122, 0.145, 0.198, 0.378 m on obstacle_course_fig9_5). 1 s keeps
# better than half of the divergence margin and a track within 0.1 m of the fine step's.
DT_MAX = 1.0  # [s] largest step
# Below 1 ms a voyage costs a thousand steps per simulated second (50 times the thesis'
# 0.02 s, 20 times the fastest sensor loop of the lab) for no finer answer: the figures
# above do not change between 0.02 s and 0.1 s.
DT_MIN = 1e-3  # [s] smallest step
# CSAD's top speed through the water: the full surge thrust X_max = 9.0 N of the allocation
# balances the surge damping 2.33 u + 8.56 u^3 at u = 0.93 m/s. No desired speed above it
# can be sailed, and no current above it can be stemmed even head-on (a 10 m/s current
# turns the state to NaN).
HEADING_MAX = 1e3  # [rad] largest |voyage.heading| (an unwrapped angle; 1e308 froze psi)
DURATION_MAX = 1e12  # [s] longest time limit (the step count must fit an integer)
U_MAX = 0.9  # [m/s] largest `voyage.speed` and current speed
# Above 1 m the pose measurement's noise is as wide as the thesis' BINN cell across the leg
# and three times the circle of acceptance: it no longer tells which cell the vessel is in.
# On complete_fig9_7 the observer's speed estimate reaches 0.32 m/s at 1 m (three times
# u_d), 2.6 m/s at 10 m, and leaves the physical range within one step at 1e5 m.
POSITION_NOISE_MAX = 1.0  # [m] largest `sensors.position_noise` (standard deviation)
# Memory of one BINN cell, from the arrays of ShuntingNetwork (log activity, obstacle
# activity, padded field, 8 neighbour buffers, top, target, kind and open bits: 18 doubles
# and 6 bytes), its C kernel's work arrays (3 doubles) and the planner's masks (2 bytes):
# 21 x 8 + 8 = 176 bytes, rounded up.
BINN_BYTES_PER_CELL = 200  # [B]


@dataclass(frozen=True)
class MovingObstacleSpec:
    """A ``[[moving_obstacles]]`` entry: a vessel that keeps its course and speed.

    Parameters
    ----------
    start : (2,)
        Position at t = 0 [m], NED.
    heading : float
        Course [rad], from north, clockwise positive.
    speed : float
        Speed over ground [m/s].
    size : (2,)
        Length and beam of its hull [m].
    inflate : float
        Factor by which the BINN grows its footprint.
    """

    start: tuple[float, float]
    heading: float = 0.0
    speed: float = 0.1
    size: tuple[float, float] = (2.5, 0.4)
    inflate: float = 2.0

    def __post_init__(self) -> None:
        _set(self, _check_moving(self, "moving obstacle"))


def _check_moving(spec: object, where: str) -> dict[str, Any]:
    """The fields of a MovingObstacleSpec, checked (``where`` names it in messages)."""
    return {
        "start": _point(spec.start, f"{where}.start"),
        "heading": real(spec.heading, f"{where}.heading", lo=-HEADING_MAX, hi=HEADING_MAX,
                    unit="rad"),
        "speed": real(spec.speed, f"{where}.speed", lo=0, hi=U_MAX, unit="m/s"),
        "size": _lengths(spec.size, f"{where}.size"),
        "inflate": real(spec.inflate, f"{where}.inflate", lo=1, hi=100),
    }  # fmt: skip


def _set(obj: object, values: dict[str, Any]) -> None:
    for key, value in values.items():
        object.__setattr__(obj, key, value)


@dataclass(frozen=True)
class Scenario:
    """A voyage scenario (the TOML keys of the README's "Scenario files", SI, NED).

    Parameters
    ----------
    start, goal : (2,)
        p0 and pt [m].
    heading : float
        Initial heading [rad].
    speed : float
        u_d, the desired speed along the path [m/s].
    boundary : sequence of (x, y), optional
        Outline of the water [m]; default the map's bounding box.
    obstacles : tuple of polygons
        Static obstacles known to the global planner [m].
    map_file : Path, optional
        A GeoJSON map instead of inline polygons.
    scale : float
        Froude scale L_ship / L_model (``[map] scale``; 1: none). With a ``map_file`` the
        chart is full scale: it is divided by the scale at construction and held as
        ``boundary`` and ``obstacles`` (``map_file`` then None), and on a geographic chart
        ``start`` and ``goal`` are given as [lon, lat]. Every other length is at model
        scale; without a file the scale only states the full-scale figures
        (:mod:`autovoyage.sim.froude`).
    local_obstacles : tuple of polygons
        Obstacles only the local planner (BINN) sees [m].
    use_global : bool
        Plan a global route (else one local frame from start to goal).
    clearance : float
        Global route to obstacles [m].
    cell : (2,)
        BINN cell, along and across the leg [m].
    acceptance_radius : float
        Circle of acceptance R of eq. 6.5 [m]: of the goal, and the smallest distance at
        which the next local waypoint is decided.
    decision_distance : float
        Distance before the waypoint being approached at which the next one is decided [m]
        (at least ``acceptance_radius``): room to slow down before the turn it makes.
    local_area : (2,)
        Local frame width X_w and reach past each waypoint [m].
    lam : float
        Factor of the lambda rule (lambda_i = lam |chord_i|), or lambda of eq. 7.5 [m] with
        ``lam_rule = "fixed"`` (see :class:`~autovoyage.pathgen.StepwisePath`).
    lam_rule : {"chord", "fixed"}
        How lambda is chosen per segment.
    lam_cap_factor : float
        Cap of the chord rule as a multiple of the smaller BINN cell side (lambda_i <=
        factor x min(cell)): no segment starts faster than about twice the shortest chord
        that may follow it (faster starts overshoot and cusp).
    hull_clearance : float
        Smallest distance from the hull outline, swept along a candidate local segment, to a
        static obstacle [m]; 0 turns the check off (:mod:`autovoyage.sim.choice`).
    chain_length : float
        Longest straight run one BINN decision hands over [m]: up to
        ``max(1, floor(chain_length / cell[0]))`` cells along the leg
        (:class:`~autovoyage.planning.binn.LocalPlanner` ``chain``); 2 m keeps the thesis'
        one cell per decision for cells of 1.4 m and longer.
    window : int
        Columns (stations along the leg) the BINN holds at once on a long leg.
    speed_profile : {"curvature", "constant"}
        Curvature-aware speed within what the hull can do (default), or the thesis' constant
        u_d (eq. 7.13-7.15).
    speed_margin : float
        Fraction of the thrust capacity the speed profile may ask for, in (0, 1]
        (:meth:`~autovoyage.pathgen.speed_profile.SpeedLimits.for_vessel`).
    moving_obstacles : tuple of MovingObstacleSpec
        Other vessels.
    colregs : ColregSettings
        Encounter assessment and the rule-keeping landscape (``[colregs]``: the safety
        distance between hull outlines, 1.0 m by default, the TCPA horizon, when the
        stand-on vessel acts, the zones' margin; ``enabled = false`` gives the thesis'
        zones; :mod:`autovoyage.colregs`).
    current : (2,)
        Constant NED current [m/s].
    law : {"backstepping", "pid"}
        The control law.
    damping : {"brorby", "clarke"}
        The vessel's damping set, for the plant and for the design model of the law, PID and
        observer alike: Brørby's published set, or Clarke et al. (1983)'s linear sway-yaw terms
        at 0.1 m/s (:class:`~autovoyage.symbolic.closed_loop.LoopOptions`).
    position_noise, heading_noise : float
        Standard deviations of the pose measurement [m], [rad].
    dropouts : tuple of (t_start, t_end)
        Windows without pose measurements [s].
    coverage : (4,)
        [x_min, x_max, y_min, y_max]: where the position reference sees the vessel [m];
        outside it there is no pose measurement (default: everywhere).
    failures : tuple of (thruster, t)
        Thruster (1-6) out of service from time t [s].
    allocator : {"daqp", "osqp"}
        The allocation's QP solver inside the generated stretch (``[thrusters] solver``):
        DAQP on windows of facets (the default, the fastest) or OSQP
        (:class:`~autovoyage.symbolic.closed_loop.LoopOptions`).
    dt, duration : float
        Step and upper bound of the voyage [s].
    stall_time : float
        Simulated time without progress along the route after which the voyage stops [s]
        (waits for moving vessels do not count; :class:`~autovoyage.sim.guards.GuardLimits`).
    seed : int
        Seed of the measurement noise.
    name : str
        Name used in outputs (the file's stem).
    extra : dict
        Not read by the simulator; free for callers.
    """

    start: tuple[float, float]
    goal: tuple[float, float]
    heading: float = 0.0
    speed: float = 0.1
    boundary: tuple | None = None
    obstacles: tuple = ()
    map_file: Path | None = None
    scale: float = 1.0
    local_obstacles: tuple = ()
    use_global: bool = True
    clearance: float = 1.0
    cell: tuple[float, float] = (4.0, 1.0)
    acceptance_radius: float = 0.3
    decision_distance: float = 1.0
    local_area: tuple[float, float] = (20.0, 5.0)
    lam: float = 1.0
    lam_rule: str = "chord"
    lam_cap_factor: float = 2.0
    hull_clearance: float = 0.3
    chain_length: float = 2.0
    window: int = 256
    speed_profile: str = "curvature"
    speed_margin: float = 0.8
    moving_obstacles: tuple[MovingObstacleSpec, ...] = ()
    colregs: ColregSettings = field(default_factory=ColregSettings)
    current: tuple[float, float] = (0.0, 0.0)
    law: str = "backstepping"
    damping: str = "brorby"
    position_noise: float = 0.0
    heading_noise: float = 0.0
    dropouts: tuple[tuple[float, float], ...] = ()
    coverage: tuple[float, float, float, float] = (-1e12, 1e12, -1e12, 1e12)
    failures: tuple[tuple[int, float], ...] = ()
    allocator: str = "daqp"
    dt: float = 0.02
    duration: float = 3000.0
    stall_time: float = 600.0
    seed: int = 0
    name: str = "scenario"
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        _set(self, _check_fields({f.name: getattr(self, f.name) for f in fields(self)},
                                 _FIELD_NAME))  # fmt: skip

    @property
    def has_map(self) -> bool:
        """Whether a map (inline or file) is given."""
        return bool(self.obstacles) or self.boundary is not None or self.map_file is not None


_TABLES = {
    "map": {"boundary", "obstacles", "file", "local_obstacles", "scale"},
    "voyage": {"start", "goal", "heading", "speed"},
    "planner": {"global", "clearance", "cell", "acceptance_radius", "local_area", "lambda",
                "lambda_rule", "lambda_cap", "hull_clearance", "decision_distance",
                "chain_length", "window"},
    "guidance": {"speed_profile", "margin"},
    "environment": {"current"},
    "control": {"law"},
    "vessel": {"damping"},
    "sensors": {"position_noise", "heading_noise", "dropouts", "seed", "coverage"},
    "thrusters": {"failures", "solver"},
    "simulation": {"dt", "duration", "stall_time"},
    "colregs": {"safety_distance", "risk_margin", "tcpa_horizon", "stand_on_tcpa", "margin",
                "enabled"},
}
_MOVING_KEYS = {f.name for f in fields(MovingObstacleSpec)}

# Scenario field <- TOML key (the key path that messages of a file name).
_TOML_KEY = {
    "start": "voyage.start", "goal": "voyage.goal", "heading": "voyage.heading",
    "speed": "voyage.speed", "boundary": "map.boundary", "obstacles": "map.obstacles",
    "map_file": "map.file", "local_obstacles": "map.local_obstacles", "scale": "map.scale",
    "use_global": "planner.global", "clearance": "planner.clearance", "cell": "planner.cell",
    "acceptance_radius": "planner.acceptance_radius", "local_area": "planner.local_area",
    "lam": "planner.lambda", "lam_rule": "planner.lambda_rule",
    "lam_cap_factor": "planner.lambda_cap", "hull_clearance": "planner.hull_clearance",
    "decision_distance": "planner.decision_distance", "chain_length": "planner.chain_length",
    "window": "planner.window", "speed_profile": "guidance.speed_profile",
    "speed_margin": "guidance.margin", "current": "environment.current",
    "law": "control.law", "damping": "vessel.damping",
    "position_noise": "sensors.position_noise", "heading_noise": "sensors.heading_noise",
    "dropouts": "sensors.dropouts", "coverage": "sensors.coverage", "seed": "sensors.seed",
    "failures": "thrusters.failures", "allocator": "thrusters.solver", "dt": "simulation.dt",
    "duration": "simulation.duration", "stall_time": "simulation.stall_time",
}  # fmt: skip


def _FIELD_NAME(name: str) -> str:  # noqa: N802 - a constant naming function
    return name


def _toml_name(name: str) -> str:
    return _TOML_KEY.get(name, name)


def _positive(value: object, key: str) -> float:
    """A length > 0 [m] within the local frame."""
    return real(value, key, lo=0, lo_open=True, hi=MAX_COORDINATE, unit="m")


def _nonnegative(value: object, key: str) -> float:
    """A length >= 0 [m] within the local frame."""
    return real(value, key, lo=0, hi=MAX_COORDINATE, unit="m")


def _lengths(value: object, key: str) -> tuple[float, float]:
    return vector(value, key, 2, lo=0, lo_open=True, hi=MAX_COORDINATE, unit="m")  # type: ignore[return-value]


def _ring(value: object, key: str) -> tuple[tuple[float, float], ...]:
    if hasattr(value, "tolist"):
        value = value.tolist()
    if not isinstance(value, list | tuple) or len(value) < 3:
        raise InputError(f"`{key}` must be a polygon of at least 3 points [[x, y], ...], got "
                         f"{show(value)}")  # fmt: skip
    return tuple(_point(p, f"{key}[{j}]") for j, p in enumerate(value))


def _point(value: object, key: str) -> tuple[float, float]:
    """A point (x, y) [m] within the local frame (|x|, |y| <= MAX_COORDINATE)."""
    return vector(value, key, 2, lo=-MAX_COORDINATE, hi=MAX_COORDINATE, unit="m")  # type: ignore[return-value]


def _polygons(value: object, key: str) -> tuple:
    if hasattr(value, "tolist"):
        value = value.tolist()
    if not isinstance(value, list | tuple):
        raise InputError(f"`{key}` must be a list of polygons [[[x, y], ...], ...], got "
                         f"{show(value)}")  # fmt: skip
    return tuple(_valid(_ring(ring, f"{key}[{i}]"), f"{key}[{i}]") for i, ring in enumerate(value))


def _valid(ring: tuple, key: str) -> tuple:
    """``ring`` if it outlines a valid polygon of positive area (e.g. not self-intersecting)."""
    from shapely import is_valid_reason
    from shapely.geometry import Polygon

    poly = Polygon(ring)
    if not poly.is_valid:
        raise InputError(f"`{key}` is not a valid polygon: {is_valid_reason(poly)}")
    if not poly.area > 0:
        raise InputError(f"`{key}` is not a valid polygon: zero area")
    return ring


def _windows(value: object, key: str) -> tuple[tuple[float, float], ...]:
    if not isinstance(value, list | tuple):
        raise InputError(f"`{key}` must be a list of [t_start, t_end] windows, got {show(value)}")
    out = []
    for i, w in enumerate(value):
        a, b = vector(w, f"{key}[{i}]", 2, lo=0, unit="s")
        if b <= a:
            raise InputError(f"`{key}[{i}]` = {show(w)} must be [t_start, t_end] with "
                             "t_end > t_start")  # fmt: skip
        out.append((a, b))
    return tuple(out)


def _coverage(value: object, key: str) -> tuple[float, float, float, float]:
    cov = vector(value, key, 4)
    if not (cov[0] < cov[1] and cov[2] < cov[3]):
        raise InputError(f"`{key}` must be [x_min, x_max, y_min, y_max] with x_min < x_max and "
                         f"y_min < y_max, got {show(value)}")  # fmt: skip
    return cov  # type: ignore[return-value]


def _failures(value: object, key: str) -> tuple[tuple[int, float], ...]:
    if not isinstance(value, list | tuple):
        raise InputError(f"`{key}` must be a list of [thruster, t] pairs, got {show(value)}")
    out = []
    for i, f in enumerate(value):
        if not isinstance(f, list | tuple) or len(f) != 2:
            raise InputError(f"`{key}[{i}]` must be [thruster, t], got {show(f)}")
        idx = f[0]
        if (not isinstance(idx, int) or isinstance(idx, bool) or not 1 <= idx <= 6) and not (
                isinstance(idx, float) and idx in (1, 2, 3, 4, 5, 6)):  # fmt: skip
            raise InputError(f"`{key}[{i}]`: thruster index must be 1-6, got {show(idx)}")
        out.append((int(idx), real(f[1], f"{key}[{i}][1]", lo=0, unit="s")))
    if len({idx for idx, _ in out}) == 6:
        last = max(min(t for idx, t in out if idx == k) for k in range(1, 7))
        raise InputError(f"`{key}` takes out all six thrusters (the last at t = {last:g} s): "
                         "the vessel has no thrust left to be controlled with; keep one")
    return tuple(out)


def _current(value: object, key: str) -> tuple[float, float]:
    cur = vector(value, key, 2)
    if math.hypot(*cur) > U_MAX:
        raise InputError(f"`{key}` = {show(value)} is a current of {math.hypot(*cur):.3g} m/s, "
                         f"faster than CSAD's top speed through the water ({U_MAX:g} m/s)")
    return cur  # type: ignore[return-value]


def _map_file(value: object, key: str) -> Path | None:
    if value is None:
        return None
    if not isinstance(value, str | Path) or not str(value):
        raise InputError(f"`{key}` must be a path string, got {show(value)}")
    return Path(value)


def _moving(value: object, key: str) -> tuple[MovingObstacleSpec, ...]:
    if not isinstance(value, list | tuple) or not all(
            isinstance(m, MovingObstacleSpec) for m in value):  # fmt: skip
        raise InputError(f"`{key}` must be a tuple of MovingObstacleSpec, got {show(value)}")
    return tuple(value)


def _instance(cls: type) -> Callable[[object, str], object]:
    def check(value: object, key: str) -> object:
        if not isinstance(value, cls):
            raise InputError(f"`{key}` must be a {cls.__name__}, got {show(value)}")
        return value

    return check


def _name(value: object, key: str) -> str:
    if not isinstance(value, str) or not value:
        raise InputError(f"`{key}` must be a non-empty string, got {show(value)}")
    return value


_CHECKS: dict[str, Callable[[object, str], object]] = {
    "start": _point, "goal": _point,
    "heading": lambda v, k: real(v, k, lo=-HEADING_MAX, hi=HEADING_MAX, unit="rad"), "speed": lambda v, k: real(v, k, lo=0, lo_open=True, hi=U_MAX, unit="m/s"),
    "boundary": lambda v, k: None if v is None else _valid(_ring(v, k), k),
    "obstacles": _polygons, "map_file": _map_file, "local_obstacles": _polygons,
    "scale": lambda v, k: _froude().check_scale(v, k),
    "use_global": flag, "clearance": _nonnegative, "cell": _lengths,
    "acceptance_radius": _positive, "decision_distance": _positive,
    "local_area": _lengths, "lam": _positive, "lam_rule": lambda v, k: choice(v, k, ("chord", "fixed")),
    "lam_cap_factor": lambda v, k: real(v, k, lo=0, lo_open=True, hi=MAX_COORDINATE), "hull_clearance": _nonnegative, "chain_length": _positive,
    "window": lambda v, k: integer(v, k, lo=2),
    "speed_profile": lambda v, k: choice(v, k, ("curvature", "constant")),
    "speed_margin": lambda v, k: real(v, k, lo=0, lo_open=True, hi=1),
    "moving_obstacles": _moving, "colregs": _instance(ColregSettings), "current": _current,
    "law": lambda v, k: choice(v, k, ("backstepping", "pid")),
    "damping": lambda v, k: choice(v, k, ("brorby", "clarke")),
    "position_noise": lambda v, k: real(v, k, lo=0, hi=POSITION_NOISE_MAX, unit="m"),
    "heading_noise": lambda v, k: real(v, k, lo=0, hi=math.pi, unit="rad"), "dropouts": _windows,
    "coverage": _coverage, "failures": _failures,
    "allocator": lambda v, k: choice(v, k, ("daqp", "osqp")),
    "dt": lambda v, k: real(v, k, lo=DT_MIN, hi=DT_MAX, unit="s"),
    "duration": lambda v, k: real(v, k, lo=0, lo_open=True, hi=DURATION_MAX, unit="s"),
    "stall_time": lambda v, k: real(v, k, lo=0, lo_open=True, unit="s"),
    "seed": lambda v, k: integer(v, k, lo=0), "name": _name, "extra": _instance(dict),
}  # fmt: skip


def _check_fields(values: dict[str, Any], name: Callable[[str], str]) -> dict[str, Any]:
    """Check each field of a Scenario and the sizes they imply; return them normalised.

    ``name(field)`` is the key a message names: the field itself for the Python API, the TOML
    key path for a file.
    """
    out = {key: _CHECKS[key](value, name(key)) for key, value in values.items()}
    out = _froude_scaled(out, name)
    _check_sizes(out, name)
    return out


def _check_sizes(v: dict[str, Any], name: Callable[[str], str]) -> None:
    """The relations between fields: the step against the time limit, speed and circle of
    acceptance, and the memory of the BINN grid (before any work)."""
    if "start" in v and "goal" in v and math.dist(v["start"], v["goal"]) <= 1e-9:
        raise InputError(f"`{name('goal')}` = {show(list(v['goal']))} is the start "
                         f"`{name('start')}`: a voyage needs somewhere to go")  # fmt: skip
    if "dt" in v and "duration" in v and not v["duration"] > v["dt"]:
        raise InputError(f"`{name('duration')}` = {v['duration']:g} s must be longer than the "
                         f"step `{name('dt')}` = {v['dt']:g} s")  # fmt: skip
    if all(k in v for k in ("speed", "dt", "acceptance_radius")):
        step = v["speed"] * v["dt"]
        if step >= 2 * v["acceptance_radius"]:
            raise InputError(
                f"at `{name('speed')}` = {v['speed']:g} m/s a step `{name('dt')}` = "
                f"{v['dt']:g} s moves {step:g} m, not less than the circle of acceptance "
                f"(2 x `{name('acceptance_radius')}` = {2 * v['acceptance_radius']:g} m): the "
                "vessel can step over it; use a shorter step"
            )
    colregs = v.get("colregs")
    if isinstance(colregs, ColregSettings) and colregs.enabled and "local_area" in v:
        reach = colregs.safety_distance + colregs.margin  # each side of a vessel's track
        if reach >= v["local_area"][0] / 2:
            raise InputError(
                f"`colregs.safety_distance` + `colregs.margin` = {reach:g} m reaches across "
                f"half the local area (`{name('local_area')}[0]` = {v['local_area'][0]:g} m): "
                "a vessel's zones would close the whole area and the own ship never pass it; "
                "use a wider local area or a smaller safety distance"
            )
    if not all(k in v for k in ("cell", "local_area", "window")):
        return
    (along, across), (width, reach) = v["cell"], v["local_area"]
    if across > width:
        raise InputError(f"`{name('cell')}` across the leg ({across:g} m) is wider than the "
                         f"local area `{name('local_area')}[0]` ({width:g} m)")  # fmt: skip
    from autovoyage.planning.binn.planner import MAX_CELLS  # late: scipy

    n_across = math.ceil(width / across - 1e-9)
    points = [v.get("start", (0.0, 0.0)), v.get("goal", (0.0, 0.0))]
    for key in ("boundary", "obstacles", "local_obstacles"):
        item = v.get(key)
        rings = [] if item is None else [item] if key == "boundary" else list(item)
        points += [p for ring in rings for p in ring]
    if v.get("map_file") is None:
        xs, ys = [p[0] for p in points], [p[1] for p in points]
        extent = math.hypot(max(xs) - min(xs), max(ys) - min(ys))  # the longest leg
        n_along = min(v["window"], math.ceil((extent + 2 * reach) / along - 1e-9))
    else:
        n_along = v["window"]  # the map's legs are not known before it is read
    cells = n_across * n_along
    if cells > MAX_CELLS:
        raise InputError(
            f"local grid of {n_across} x {n_along} cells ({along:g} m x {across:g} m cells of "
            f"`{name('cell')}`, `{name('local_area')}` = [{width:g}, {reach:g}] m) exceeds the "
            f"largest BINN grid of {MAX_CELLS:,} cells: it needs about "
            f"{cells * BINN_BYTES_PER_CELL / 1e9:.3g} GB at {BINN_BYTES_PER_CELL} B per cell "
            f"(the largest: {MAX_CELLS * BINN_BYTES_PER_CELL / 1e6:.0f} MB); use larger cells or "
            "a narrower local area"
        )


# --- Froude scaling (``[map] scale``, issue 15 item 2) ------------------------------------
# A full-scale chart sailed by the 1:scale model: the chart read from `map.file` is divided
# by the scale and handed on as the inline boundary and obstacles (model-scale metres, so the
# voyage needs nothing else), and on a geographic chart `voyage.start` and `voyage.goal` are
# [lon, lat]. Every other length of the scenario is at model scale (autovoyage.sim.froude).
_FROUDE_FIELDS = ("boundary", "obstacles", "map_file", "start", "goal")  # fields it sets


def _froude():  # noqa: ANN202 - late import: the chart reader pulls in shapely and pyproj
    from autovoyage.sim import froude

    return froude


def _froude_scaled(v: dict[str, Any], name: Callable[[str], str]) -> dict[str, Any]:
    """``v`` with a full-scale ``map_file`` divided by ``scale``; unchanged without a scale."""
    # without a file (inline polygons, or a Scenario made from a scaled one) the map is at
    # model scale already and the scale only states the full-scale figures
    if v.get("scale", 1.0) == 1.0 or v.get("map_file") is None:
        return v
    from shapely.geometry import Polygon

    from autovoyage.planning import load_geojson

    froude = _froude()
    full = load_geojson(v["map_file"])
    world = froude.model_scale_map(full, v["scale"])
    out = dict(v)
    for key in ("start", "goal"):
        if key in v:
            out[key] = _point(froude.model_scale_point(v[key], name(key), full, v["scale"]),
                              name(key))  # fmt: skip
    rings = [tuple(map(tuple, o.exterior.coords[:-1])) for o in world.obstacles]
    # the boundary's holes are land: obstacles of the inline map, which has no holes
    rings += [tuple(map(tuple, Polygon(h).exterior.coords[:-1]))
              for h in world.boundary.interiors]  # fmt: skip
    out["boundary"] = tuple(map(tuple, world.boundary.exterior.coords[:-1]))
    out["obstacles"] = tuple(rings)
    out["map_file"] = None
    return out


_SIZE_KEYS = ("speed", "dt", "duration", "acceptance_radius", "cell", "local_area", "window")


def _colregs(table: dict[str, Any]) -> ColregSettings:
    ckw: dict[str, Any] = {}
    for key in ("safety_distance", "risk_margin", "margin"):
        if key in table:
            ckw[key] = real(table[key], f"colregs.{key}", lo=0, unit="m")
    for key in ("tcpa_horizon", "stand_on_tcpa"):
        if key in table:
            ckw[key] = real(table[key], f"colregs.{key}", lo=0, lo_open=True, unit="s")
    if "enabled" in table:
        ckw["enabled"] = flag(table["enabled"], "colregs.enabled")
    return ColregSettings(**ckw)


def _moving_specs(moving: object) -> tuple[MovingObstacleSpec, ...]:
    if not isinstance(moving, list) or not all(isinstance(m, dict) for m in moving):
        raise InputError(f"`moving_obstacles` must be an array of tables [[moving_obstacles]] "
                         f"with `start`, got {show(moving)}")  # fmt: skip
    specs = []
    for i, m in enumerate(moving):
        where = f"moving_obstacles[{i}]"
        unknown = sorted(set(m) - _MOVING_KEYS, key=str)
        if unknown:
            raise InputError(f"unknown key `{where}.{unknown[0]}`{suggest(unknown[0], _MOVING_KEYS)}"
                             f"; [[moving_obstacles]] takes {sorted(_MOVING_KEYS)}")  # fmt: skip
        if "start" not in m:
            raise InputError(f"`{where}` needs `start`")
        spec = MovingObstacleSpec.__new__(MovingObstacleSpec)
        defaults = {f.name: f.default for f in fields(MovingObstacleSpec)}
        _set(spec, {**defaults, **m})
        specs.append(MovingObstacleSpec(**_check_moving(spec, where)))
    return tuple(specs)


def scenario_from_dict(data: dict[str, Any], *, base: Path | None = None,
                       name: str = "scenario") -> Scenario:  # fmt: skip
    """Validate a parsed TOML document into a :class:`Scenario`.

    Every key is checked before anything is built: its table and name (an unknown one with
    the closest known one suggested), its type (a bool or a string is not a number; a count
    or a seed is a whole number), finiteness, range and shape, then the sizes the keys imply
    together (``simulation.duration`` longer than ``simulation.dt``, a step shorter than the
    circle of acceptance, the BINN grid within its memory).

    Parameters
    ----------
    data : dict
        The TOML document.
    base : Path, optional
        Folder a ``[map] file`` is relative to.
    name : str, optional
        The scenario's name.

    Returns
    -------
    Scenario

    Raises
    ------
    InputError
        The first bad key, named by its path (``environment.current[1]``) with its value.
    """
    if not isinstance(data, dict):
        raise InputError(f"a scenario must be a table of tables, got {show(data)}")
    unknown = sorted(set(data) - set(_TABLES) - {"moving_obstacles"}, key=str)
    if unknown:
        hint = suggest(unknown[0], [*_TABLES, "moving_obstacles"])
        hint = hint.replace("mean ", "mean [").replace("?", "]?") if hint else ""
        raise InputError(f"unknown table or key `{unknown[0]}`{hint}; expected "
                         f"{sorted(_TABLES)} and [[moving_obstacles]]")  # fmt: skip
    t = {}
    for table, allowed in _TABLES.items():
        value = data.get(table, {})
        if not isinstance(value, dict):
            raise InputError(f"[{table}] must be a table, got `{table}` = {show(value)}")
        unknown = sorted(set(value) - allowed, key=str)
        if unknown:
            raise InputError(f"unknown key `{table}.{unknown[0]}`"
                             f"{suggest(unknown[0], allowed)}; [{table}] takes "
                             f"{sorted(allowed)}")  # fmt: skip
        t[table] = value
    if "start" not in t["voyage"] or "goal" not in t["voyage"]:
        raise InputError("[voyage] needs `start` and `goal`")
    mp = t["map"]
    inline = sorted(k for k in ("boundary", "obstacles") if k in mp)
    if "file" in mp and inline:
        raise InputError(
            f"`map.file` and `map.{inline[0]}` conflict: the map is read from the file, and "
            f"inline {' and '.join(inline)} would be ignored; draw them in the file, or give "
            "obstacles only the local planner sees as `map.local_obstacles`"
        )
    field_of = {key: f for f, key in _TOML_KEY.items()}
    values: dict[str, Any] = {"name": name}
    for table, content in t.items():
        if table == "colregs":
            continue
        for key, value in content.items():
            values[field_of[f"{table}.{key}"]] = value
    if "map_file" in values:
        values["map_file"] = _map_file(values["map_file"], "map.file")
        values["map_file"] = (base or Path(".")) / values["map_file"]
    # the defaults take part in the checks of sizes (a file's `dt` against the default
    # duration), then only the keys given are passed on
    defaults = {f.name: f.default for f in fields(Scenario) if f.name in _SIZE_KEYS}
    checked = _check_fields({**defaults, **values}, _toml_name)
    checked = {k: checked[k] for k in checked if k in values or k in _FROUDE_FIELDS}
    if t["colregs"]:
        checked["colregs"] = _colregs(t["colregs"])
    checked["moving_obstacles"] = _moving_specs(data.get("moving_obstacles", []))
    return Scenario(**checked)


def load_scenario(path: Path | str) -> Scenario:
    """Read and validate a scenario TOML file.

    Parameters
    ----------
    path : path-like
        The TOML file (UTF-8); a ``[map] file`` in it is relative to the file's folder.

    Returns
    -------
    Scenario

    Raises
    ------
    InputError
        The file cannot be read, is not UTF-8 (the byte offset) or not TOML (the line), or a
        key is unknown or has a bad value (:func:`scenario_from_dict`).
    """
    if not isinstance(path, str | Path):
        raise InputError(f"`path` must be a path, got {show(path)}")
    path = Path(path)
    data = load_toml(path, "scenario")
    return scenario_from_dict(data, base=path.parent, name=path.stem)
