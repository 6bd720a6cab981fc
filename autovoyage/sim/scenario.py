"""Scenario files (TOML): what a voyage is made of, validated key by key.

Every key has a default that follows the thesis; an unknown key, a value of the wrong type or
shape is an :class:`InputError` that names the key. See README "Scenario files".
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from autovoyage.colregs.situation import ColregSettings
from autovoyage.errors import InputError

__all__ = ["MovingObstacleSpec", "Scenario", "load_scenario"]


def _num(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise InputError(f"`{key}` must be a finite number, got {value!r}")
    return float(value)


def _vec(value: Any, key: str, n: int) -> tuple[float, ...]:
    if not isinstance(value, list | tuple) or len(value) != n:
        raise InputError(f"`{key}` must be a list of {n} numbers, got {value!r}")
    return tuple(_num(v, f"{key}[{i}]") for i, v in enumerate(value))


def _polygons(value: Any, key: str) -> tuple[tuple[tuple[float, float], ...], ...]:
    if not isinstance(value, list):
        raise InputError(f"`{key}` must be a list of polygons [[[x, y], ...], ...]")
    out = []
    for i, ring in enumerate(value):
        if not isinstance(ring, list) or len(ring) < 3:
            raise InputError(f"`{key}[{i}]` must be a polygon of at least 3 points [[x, y], ...]")
        out.append(tuple(_vec(p, f"{key}[{i}][{j}]", 2) for j, p in enumerate(ring)))
    return tuple(out)


def _table(data: dict[str, Any], name: str, allowed: set[str]) -> dict[str, Any]:
    table = data.get(name, {})
    if not isinstance(table, dict):
        raise InputError(f"[{name}] must be a table")
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise InputError(f"unknown key `{name}.{unknown[0]}`; [{name}] takes {sorted(allowed)}")
    return table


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
    seed: int = 0
    name: str = "scenario"
    extra: dict = field(default_factory=dict)

    @property
    def has_map(self) -> bool:
        """Whether a map (inline or file) is given."""
        return bool(self.obstacles) or self.boundary is not None or self.map_file is not None


_TABLES = {
    "map": {"boundary", "obstacles", "file", "local_obstacles"},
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
    "simulation": {"dt", "duration"},
    "colregs": {"safety_distance", "risk_margin", "tcpa_horizon", "stand_on_tcpa", "margin",
                "enabled"},
}
_MOVING_KEYS = {f.name for f in fields(MovingObstacleSpec)}


def scenario_from_dict(data: dict[str, Any], *, base: Path | None = None,
                       name: str = "scenario") -> Scenario:  # fmt: skip
    """Validate a parsed TOML document into a :class:`Scenario`."""
    unknown = sorted(set(data) - set(_TABLES) - {"moving_obstacles"})
    if unknown:
        raise InputError(f"unknown table or key `{unknown[0]}`; expected {sorted(_TABLES)}"
                         " and [[moving_obstacles]]")  # fmt: skip
    t = {k: _table(data, k, v) for k, v in _TABLES.items()}
    voyage, mp, pl = t["voyage"], t["map"], t["planner"]
    if "start" not in voyage or "goal" not in voyage:
        raise InputError("[voyage] needs `start` and `goal`")
    kw: dict[str, Any] = {
        "start": _vec(voyage["start"], "voyage.start", 2),
        "goal": _vec(voyage["goal"], "voyage.goal", 2), "name": name,
    }  # fmt: skip
    for key in ("heading", "speed"):
        if key in voyage:
            kw[key] = _num(voyage[key], f"voyage.{key}")
    if kw.get("speed", 0.1) <= 0:
        raise InputError("`voyage.speed` must be positive")
    if "boundary" in mp:
        kw["boundary"] = _polygons([mp["boundary"]], "map.boundary")[0]
    if "obstacles" in mp:
        kw["obstacles"] = _polygons(mp["obstacles"], "map.obstacles")
    if "local_obstacles" in mp:
        kw["local_obstacles"] = _polygons(mp["local_obstacles"], "map.local_obstacles")
    if "file" in mp:
        if not isinstance(mp["file"], str):
            raise InputError("`map.file` must be a path string")
        kw["map_file"] = (base or Path(".")) / mp["file"]
    if "global" in pl:
        if not isinstance(pl["global"], bool):
            raise InputError(f"`planner.global` must be true or false, got {pl['global']!r}")
        kw["use_global"] = pl["global"]
    for key, target in (("clearance", "clearance"), ("acceptance_radius", "acceptance_radius"),
                        ("lambda", "lam"), ("hull_clearance", "hull_clearance"),
                        ("decision_distance", "decision_distance"),
                        ("lambda_cap", "lam_cap_factor"), ("chain_length", "chain_length")):  # fmt: skip
        if key in pl:
            kw[target] = _num(pl[key], f"planner.{key}")
            if kw[target] < 0 and key == "hull_clearance":
                raise InputError("`planner.hull_clearance` must be >= 0")
            if kw[target] <= 0 and key not in ("clearance", "hull_clearance"):
                raise InputError(f"`planner.{key}` must be positive")
    if "window" in pl:
        w = _num(pl["window"], "planner.window")
        if w != int(w) or w < 2:
            raise InputError(f"`planner.window` must be a whole number of columns >= 2, got "
                             f"{pl['window']!r}")  # fmt: skip
        kw["window"] = int(w)
    for key in ("cell", "local_area"):
        if key in pl:
            kw[key] = _vec(pl[key], f"planner.{key}", 2)
            if min(kw[key]) <= 0:
                raise InputError(f"`planner.{key}` must be positive")
    if "lambda_rule" in pl:
        if pl["lambda_rule"] not in ("chord", "fixed"):
            raise InputError(f"`planner.lambda_rule` must be \"chord\" or \"fixed\", got "
                             f"{pl['lambda_rule']!r}")  # fmt: skip
        kw["lam_rule"] = pl["lambda_rule"]
    gd = t["guidance"]
    if "speed_profile" in gd:
        if gd["speed_profile"] not in ("curvature", "constant"):
            raise InputError(f"`guidance.speed_profile` must be \"curvature\" or \"constant\", "
                             f"got {gd['speed_profile']!r}")  # fmt: skip
        kw["speed_profile"] = gd["speed_profile"]
    if "margin" in gd:
        kw["speed_margin"] = _num(gd["margin"], "guidance.margin")
        if not 0 < kw["speed_margin"] <= 1:
            raise InputError(f"`guidance.margin` must be in (0, 1], got {gd['margin']!r}")
    if "current" in t["environment"]:
        kw["current"] = _vec(t["environment"]["current"], "environment.current", 2)
    if "law" in t["control"]:
        if t["control"]["law"] not in ("backstepping", "pid"):
            raise InputError(f"`control.law` must be \"backstepping\" or \"pid\", got "
                             f"{t['control']['law']!r}")  # fmt: skip
        kw["law"] = t["control"]["law"]
    if "damping" in t["vessel"]:
        if t["vessel"]["damping"] not in ("brorby", "clarke"):
            raise InputError(f"`vessel.damping` must be \"brorby\" or \"clarke\", got "
                             f"{t['vessel']['damping']!r}")  # fmt: skip
        kw["damping"] = t["vessel"]["damping"]
    sn = t["sensors"]
    for key in ("position_noise", "heading_noise"):
        if key in sn:
            kw[key] = _num(sn[key], f"sensors.{key}")
            if kw[key] < 0:
                raise InputError(f"`sensors.{key}` must be >= 0")
    if "seed" in sn:
        kw["seed"] = int(_num(sn["seed"], "sensors.seed"))
    if "dropouts" in sn:
        windows = [_vec(w, f"sensors.dropouts[{i}]", 2) for i, w in enumerate(sn["dropouts"])]
        if any(b <= a for a, b in windows):
            raise InputError(
                "each `sensors.dropouts` window must be [t_start, t_end], t_end > t_start"
            )
        kw["dropouts"] = tuple(windows)
    if "coverage" in sn:
        cov = _vec(sn["coverage"], "sensors.coverage", 4)
        if not (cov[0] < cov[1] and cov[2] < cov[3]):
            raise InputError("`sensors.coverage` must be [x_min, x_max, y_min, y_max] with "
                             "x_min < x_max and y_min < y_max")  # fmt: skip
        kw["coverage"] = cov
    if "solver" in t["thrusters"]:
        if t["thrusters"]["solver"] not in ("daqp", "osqp"):
            raise InputError(f"`thrusters.solver` must be \"daqp\" or \"osqp\", got "
                             f"{t['thrusters']['solver']!r}")  # fmt: skip
        kw["allocator"] = t["thrusters"]["solver"]
    if "failures" in t["thrusters"]:
        fails = []
        for i, f in enumerate(t["thrusters"]["failures"]):
            idx, when = _vec(f, f"thrusters.failures[{i}]", 2)
            if idx != int(idx) or not 1 <= idx <= 6:
                raise InputError(
                    f"`thrusters.failures[{i}]`: thruster index must be 1-6, got {idx:g}"
                )
            fails.append((int(idx), when))
        kw["failures"] = tuple(fails)
    sim = t["simulation"]
    for key in ("dt", "duration"):
        if key in sim:
            kw[key] = _num(sim[key], f"simulation.{key}")
            if kw[key] <= 0:
                raise InputError(f"`simulation.{key}` must be positive")
    cr = t["colregs"]
    if cr:
        ckw: dict[str, Any] = {}
        for key in ("safety_distance", "risk_margin", "tcpa_horizon", "stand_on_tcpa", "margin"):
            if key in cr:
                ckw[key] = _num(cr[key], f"colregs.{key}")
        if "enabled" in cr:
            if not isinstance(cr["enabled"], bool):
                raise InputError(f"`colregs.enabled` must be true or false, got "
                                 f"{cr['enabled']!r}")  # fmt: skip
            ckw["enabled"] = cr["enabled"]
        kw["colregs"] = ColregSettings(**ckw)
    moving = data.get("moving_obstacles", [])
    if not isinstance(moving, list):
        raise InputError("[[moving_obstacles]] must be an array of tables")
    specs = []
    for i, m in enumerate(moving):
        extra = sorted(set(m) - _MOVING_KEYS)
        if extra:
            raise InputError(f"unknown key `moving_obstacles[{i}].{extra[0]}`")
        if "start" not in m:
            raise InputError(f"`moving_obstacles[{i}]` needs `start`")
        spec = {"start": _vec(m["start"], f"moving_obstacles[{i}].start", 2)}
        for key in ("heading", "speed", "inflate"):
            if key in m:
                spec[key] = _num(m[key], f"moving_obstacles[{i}].{key}")
        if "size" in m:
            spec["size"] = _vec(m["size"], f"moving_obstacles[{i}].size", 2)
        specs.append(MovingObstacleSpec(**spec))
    kw["moving_obstacles"] = tuple(specs)
    return Scenario(**kw)


def load_scenario(path: Path | str) -> Scenario:
    """Read and validate a scenario TOML file.

    Parameters
    ----------
    path : path-like
        The TOML file; a ``[map] file`` in it is relative to the file's folder.

    Returns
    -------
    Scenario

    Raises
    ------
    InputError
        The file cannot be read, is not TOML, or a key is unknown or has a bad value.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise InputError(f"cannot read scenario {path}: {exc.strerror}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"scenario {path} is not valid TOML: {exc}") from exc
    return scenario_from_dict(data, base=path.parent, name=path.stem)
