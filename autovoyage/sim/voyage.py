"""The closed-loop voyage: planners in Python at events, everything per step in generated C.

global route -> per leg, BINN decisions at each circle of acceptance -> the stepwise C^3 path
grows one segment per decision -> a stretch of closed-loop steps (guidance, control law on the
observer's estimates, allocation, CSAD with current, measurements, observer) runs in the
generated C until the next circle of acceptance (``backend="c"``), or step by step through
CasADi's functions from Python (``backend="casadi"``, the reference). Moving obstacles move
between stretches and the local planner sees them at each decision.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from functools import cache

import casadi as ca
import numpy as np
import shapely
from shapely.geometry import Polygon

from autovoyage.codegen.targets import STRETCH_STEPS
from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.errors import InputError, NoPathError
from autovoyage.pathgen import StepwisePath
from autovoyage.planning import GlobalPlanner, Map, load_geojson
from autovoyage.planning.binn import LocalPlanner, MovingObstacle
from autovoyage.sim.scenario import Scenario
from autovoyage.symbolic import voyage as sym
from autovoyage.types import FloatArray
from autovoyage.vessel import CSADParameters

__all__ = ["STRETCH_STEPS", "VoyageResult", "simulate_voyage"]

_K = sym.K_SEGMENTS


@dataclass
class VoyageResult:
    """A voyage's trajectory and events (time series component-major).

    ``X`` (39, N + 1) the closed-loop state (see :mod:`autovoyage.symbolic.voyage`), ``log``
    (22, N) per-step outputs (``sym.LOG_NAMES``), ``t`` (N + 1,), ``waypoints`` the local
    waypoints (n, 2), ``route`` the global route, ``moving`` (k, N + 1, 2) positions of the
    moving obstacles, ``events`` (time, kind, text), ``reached``, ``reason``.
    """

    scenario: Scenario
    backend: str
    t: FloatArray
    X: FloatArray
    log: FloatArray
    waypoints: FloatArray
    route: FloatArray
    path: StepwisePath
    moving: FloatArray
    world: Map | None
    local_obstacles: list
    reached: bool
    reason: str
    wall_time_s: float
    events: list = field(default_factory=list)


def gain_vector(bs: BacksteppingGains, pid: PIDGains, obs: ObserverGains) -> FloatArray:
    """Return the 30 gains in the order of :mod:`autovoyage.symbolic.voyage`."""
    return np.array([*bs.K1, *bs.K2, bs.kappa1, bs.mu, *pid.Kp, *pid.Ki, *pid.Kd,
                     *obs.K2, *obs.K3, *obs.K4, *obs.T, obs.t_resume])  # fmt: skip


@cache
def _step_function(law: str) -> ca.Function:
    return sym.voyage_step(law)


def _world(scn: Scenario) -> tuple[Map | None, list[Polygon]]:
    local = [Polygon(p) for p in scn.local_obstacles]
    for i, poly in enumerate(local):
        if not poly.is_valid:
            raise InputError(f"`map.local_obstacles[{i}]` is not a valid polygon: "
                             f"{shapely.is_valid_reason(poly)}")  # fmt: skip
    if scn.map_file is not None:
        return load_geojson(scn.map_file), local
    if scn.obstacles or scn.boundary is not None:
        return Map.from_coordinates(list(scn.obstacles), list(scn.boundary) if scn.boundary
                                    else None), local  # fmt: skip
    return None, local


class _Progress:
    """A one-line progress bar on stderr, only when it is a terminal."""

    def __init__(self, total: float, enabled: bool | None = None) -> None:
        self.total = total
        self.on = sys.stderr.isatty() if enabled is None else enabled
        self.last = -1

    def update(self, t: float) -> None:
        pct = int(100 * min(t / self.total, 1.0))
        if self.on and pct != self.last:
            bar = "#" * (pct // 4)
            sys.stderr.write(f"\rvoyage [{bar:<25}] {pct:3d}% t = {t:7.1f} s")
            sys.stderr.flush()
            self.last = pct

    def close(self) -> None:
        if self.on:
            sys.stderr.write("\n")


class _Runner:
    """Runs stretches of the closed loop with one backend."""

    def __init__(self, scn: Scenario, backend: str, gains: FloatArray) -> None:
        if backend not in ("c", "casadi"):
            raise InputError(f"`backend` must be 'c' or 'casadi', got {backend!r}")
        self.scn, self.backend, self.gains = scn, backend, gains
        if backend == "c":
            from autovoyage.codegen import load_generated

            self.f = load_generated(f"voyage_stretch_{scn.law}")
        else:
            self.f = _step_function(scn.law)

    def run(self, X0, noise, valid, in_service, consts):  # noqa: ANN001, ANN201
        """Return (X (39, n), log (22, n)) for n = noise.shape[1] steps."""
        n = noise.shape[1]
        if self.backend == "c":
            f = self.f
            pad = STRETCH_STEPS - n
            args = [X0, np.pad(noise, ((0, 0), (0, pad))), np.pad(valid, ((0, 0), (0, pad))),
                    np.pad(in_service, ((0, 0), (0, pad)), constant_values=1.0),
                    *consts]  # fmt: skip
            for dst, src in zip(f.inputs, args, strict=True):
                dst[...] = np.asarray(src, dtype=float).reshape(dst.shape, order="F")
            f.trigger()
            return f.outputs[0][:, :n].copy(), f.outputs[1][:, :n].copy()
        X = np.empty((sym.STATE_SIZE, n))
        log = np.empty((len(sym.LOG_NAMES), n))
        x = ca.DM(X0)
        dms = [ca.DM(np.asarray(c, dtype=float)) for c in consts]
        for k in range(n):
            x, lg = self.f(x, noise[:, k], valid[0, k], in_service[:, k], *dms)
            X[:, k], log[:, k] = x.full().ravel(), lg.full().ravel()
        return X, log


def simulate_voyage(
    scenario: Scenario, *, backend: str = "c", backstepping: BacksteppingGains | None = None,
    pid: PIDGains | None = None, observer: ObserverGains | None = None,
    progress: bool | None = None,
) -> VoyageResult:  # fmt: skip
    """Run the voyage of ``scenario`` (see the module docstring).

    Raises
    ------
    InputError
        Bad scenario values (start or goal inside an obstacle, ...), from the planners.
    NoPathError
        The global planner finds no route.
    """
    scn = scenario
    t_wall = time.perf_counter()
    gains = gain_vector(backstepping or BacksteppingGains(), pid or PIDGains(),
                        observer or ObserverGains())  # fmt: skip
    world, local_obs = _world(scn)
    start, goal = np.array(scn.start), np.array(scn.goal)
    for i, poly in enumerate(local_obs):
        if poly.covers(shapely.Point(start)) or poly.covers(shapely.Point(goal)):
            raise InputError(f"the start or goal lies inside `map.local_obstacles[{i}]`")
    if world is not None and scn.use_global:
        route = GlobalPlanner(world, scn.clearance).plan(start, goal).waypoints
    else:
        if world is not None:  # still validate start and goal against the map
            GlobalPlanner(world, scn.clearance).check_endpoints(start, goal)
        route = np.array([start, goal])
    # The local planner sees every static obstacle grown by half the hull's beam, so that a
    # path through the centres of free cells keeps the hull itself off the obstacles.
    half_beam = CSADParameters().hull.beam / 2
    static = [o.buffer(half_beam) for o in list(world.obstacles if world else []) + local_obs]
    runner = _Runner(scn, backend, gains)
    rng = np.random.default_rng(scn.seed)
    dt, n_total = scn.dt, int(round(scn.duration / scn.dt))
    X = np.zeros((sym.STATE_SIZE, n_total + 1))
    LOG = np.zeros((len(sym.LOG_NAMES), n_total))
    x0 = np.array([*start, scn.heading, 0, 0, 0], dtype=float)
    X[:, 0] = np.concatenate([x0, x0[:3], np.zeros(6), [1.0], np.zeros(1), np.zeros(3),
                              np.zeros(12), np.zeros(6), [0.0]])  # fmt: skip
    others = [MovingObstacle(m.start, m.heading, m.speed, m.size, m.inflate)
              for m in scn.moving_obstacles]  # fmt: skip
    moving = np.zeros((len(others), n_total + 1, 2))
    events: list = []
    leg = 0

    def new_local(k: int) -> LocalPlanner:
        # A global leg shorter than the cells gets cells as long as the leg (the BINN needs
        # at least one cell along it); the across size stays.
        leg_length = float(np.linalg.norm(route[k + 1] - route[k]))
        cell = (min(scn.cell[0], leg_length), scn.cell[1])
        return LocalPlanner(route[k], route[k + 1], cell=cell, width=scn.local_area[0],
                            extension=scn.local_area[1], obstacles=tuple(static))  # fmt: skip

    local = new_local(0)
    path = StepwisePath(start, lam=scn.lam, heading=scn.heading, backend=backend)
    waypoints = [start.copy()]
    target = None
    k, reached, reason = 0, False, "time limit"
    bar = _Progress(scn.duration, progress)

    def positions(step: int) -> list[MovingObstacle]:
        return [o.moved(step * dt) for o in others]

    while k < n_total:
        if target is None:  # decide the next local waypoint (eq. 6.5-6.6)
            eta_hat = X[6:9, k]
            local.set_moving_obstacles(positions(k), eta_hat[:2], eta_hat[2])
            try:
                dec = local.decide(eta_hat[:2], eta_hat[2])
            except NoPathError as exc:
                reason = f"cannot proceed: {exc}"
                break
            if dec.status == "wait":
                events.append((k * dt, "wait", "every neighbour cell blocked; holding"))
                hold = np.array([1e9, 1e9])  # no event: run one stretch, then look again
                target_pt = hold
            else:
                if np.linalg.norm(dec.waypoint - path.waypoints[-1]) > 1e-9:
                    try:
                        path.extend(dec.waypoint)
                    except InputError as exc:  # e.g. a reversal the path cannot make
                        reason = f"cannot proceed: {exc}"
                        break
                    waypoints.append(dec.waypoint.copy())
                target_pt = dec.waypoint
                events.append((k * dt, dec.status, f"waypoint ({target_pt[0]:.2f}, "
                                                   f"{target_pt[1]:.2f})"))  # fmt: skip
            target = (target_pt, dec.status)
        segs = path.segments
        i0 = max(len(segs) - _K, 0)
        C = np.zeros((17, _K))
        for j in range(_K):
            C[:, j] = segs[min(i0 + j, len(segs) - 1)].c
        n = min(STRETCH_STEPS, n_total - k)
        t_steps = (k + np.arange(n)) * dt
        noise = np.zeros((3, n))
        if scn.position_noise > 0 or scn.heading_noise > 0:
            sigma = np.array([[scn.position_noise], [scn.position_noise], [scn.heading_noise]])
            noise = rng.normal(size=(3, n)) * sigma
        valid = np.ones((1, n))
        for a, b in scn.dropouts:
            valid[0, (t_steps >= a) & (t_steps < b)] = 0.0
        in_service = np.ones((6, n))
        for idx, when in scn.failures:
            in_service[idx - 1, t_steps >= when] = 0.0
        consts = [C, float(i0), path.s_max, target[0], scn.acceptance_radius, scn.speed,
                  np.asarray(scn.current, float), dt, gains]  # fmt: skip
        Xs, logs = runner.run(X[:, k], noise, valid, in_service, consts)
        hit = np.flatnonzero(logs[-1] > 0.5)
        m = int(hit[0]) + 1 if hit.size else n  # steps up to and including the event
        X[:, k + 1 : k + 1 + m] = Xs[:, :m]
        LOG[:, k : k + m] = logs[:, :m]
        for j, o in enumerate(others):
            moving[j, k : k + m + 1] = [o.moved((k + q) * dt).position for q in range(m + 1)]
        k += m
        X[38, k] = 0.0  # the event is consumed
        bar.update(k * dt)
        if hit.size:
            status = target[1]
            if status == "reached":
                if leg + 2 >= len(route):
                    reached, reason = True, "goal reached"
                    events.append((k * dt, "goal", "inside the circle of acceptance of pt"))
                    break
                leg += 1
                local = new_local(leg)
                events.append((k * dt, "leg", f"global leg {leg + 1} of {len(route) - 1}"))
            target = None
        elif target[1] == "wait":
            target = None
    bar.close()
    n_done = k
    return VoyageResult(
        scn, backend, np.arange(n_done + 1) * dt, X[:, : n_done + 1], LOG[:, :n_done],
        np.array(waypoints), np.asarray(route), path, moving[:, : n_done + 1], world, local_obs,
        reached, reason, time.perf_counter() - t_wall, events,
    )  # fmt: skip
