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
from dataclasses import dataclass, field, replace

import numpy as np
import shapely
from shapely.geometry import Polygon

from autovoyage.codegen.targets import STRETCH_STEPS
from autovoyage.colregs import EncounterMemory, assess, encounter_zones
from autovoyage.colregs.situation import STILL
from autovoyage.colregs.zones import HOLD_SWEEPS, in_the_way, own_extent
from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.control.gains import pack_gains
from autovoyage.errors import InputError, NoPathError
from autovoyage.geometry import union_all
from autovoyage.interrupts import Interrupted, signal_name, signal_of
from autovoyage.pathgen import StepwisePath
from autovoyage.pathgen.speed_profile import SpeedLimits
from autovoyage.planning import GlobalPlanner, Map, load_geojson
from autovoyage.planning.binn import LocalPlanner, MovingObstacle
from autovoyage.planning.binn.planner import CORE
from autovoyage.sim.choice import TIERS as CHOICE_TIERS
from autovoyage.sim.choice import (
    ChoiceRules,
    chain_cells,
    check_decision_radius,
    choose_waypoint,
    leg_end,
)
from autovoyage.sim.guards import GuardLimits, StallWatch, first_divergence
from autovoyage.sim.loop import LoopRunner, measurement_valid
from autovoyage.sim.obstacles import static_obstacles
from autovoyage.sim.record import Record
from autovoyage.sim.scenario import Scenario
from autovoyage.symbolic.closed_loop import K_SEGMENTS, LoopOptions
from autovoyage.symbolic.layout import LOG, STATE, Layout
from autovoyage.types import FloatArray
from autovoyage.vessel import CSADParameters
from autovoyage.vessel.outline import hull_outline

__all__ = ["STRETCH_STEPS", "VoyageResult", "simulate_voyage"]


class _View:
    """A named field of a packed time series, as a read-only attribute of the result."""

    def __init__(self, layout: Layout, array: str, doc: str) -> None:
        self.layout, self.array, self.__doc__ = layout, array, doc

    def __set_name__(self, owner: type, name: str) -> None:
        self.field = name

    def __get__(self, obj: object, owner: type | None = None) -> FloatArray:
        if obj is None:
            return self  # type: ignore[return-value]
        return self.layout.get(getattr(obj, self.array), self.field)


def _state(doc: str) -> _View:
    return _View(STATE, "X", doc)


def _log(doc: str) -> _View:
    return _View(LOG, "log", doc)


@dataclass
class VoyageResult:
    """A voyage's trajectory and events (time series component-major).

    The packed arrays ``X`` (STATE.size, N + 1) and ``log`` (LOG.size, N) follow the layouts
    ``STATE`` and ``LOG`` of :mod:`autovoyage.symbolic.layout`; read them through the named views
    (``result.eta``, ``result.eta_hat``, ``result.tau_commanded``, ...), not by row.

    Parameters
    ----------
    scenario : Scenario
    backend : {"c", "casadi"}
    t : (N + 1,)
        Time of each state [s].
    X : (STATE.size, N + 1)
        Closed-loop state after each step (column 0: the start).
    log : (LOG.size, N)
        Per-step outputs, at the start of each step.
    waypoints : (n, 2)
        The local waypoints [m].
    route : (m, 2)
        The global route [m].
    path : StepwisePath
    moving : (k, N + 1, 2)
        Positions of the moving obstacles [m].
    world : Map or None
    local_obstacles : list of shapely Polygons
    reached : bool
    reason : str
    wall_time_s : float
    events : list of (time, kind, text)
    encounters : list of (time, Encounter)
        Each COLREG assessment of a moving obstacle at a decision (:mod:`autovoyage.colregs`).
    diverged : bool
        The state left every physical range (``reason`` says where and when); the record
        ends at the last state inside them.
    interrupted : bool
        SIGINT or SIGTERM ended the voyage; the record holds what was simulated.
    landscapes : list of (time, corners, log_activity)
        The BINN landscape at each decision, when asked for
        (:func:`~autovoyage.sim.animate.landscape_record`; ``record_landscapes``).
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
    encounters: list = field(default_factory=list)
    diverged: bool = False
    interrupted: bool = False
    landscapes: list = field(default_factory=list)

    eta = _state("Pose [x_n, y_e, psi] (3, N + 1) [m, m, rad].")
    nu = _state("Body velocity [u, v, r] (3, N + 1) [m/s, m/s, rad/s].")
    eta_hat = _state("Observer's pose estimate (3, N + 1).")
    nu_hat = _state("Observer's velocity estimate (3, N + 1).")
    b_hat = _state("Observer's bias estimate (3, N + 1) [N, N, N m] NED.")
    s = _state("Path parameter (N + 1,).")
    xi = _state("PID integral state (3, N + 1).")
    tau_commanded = _log("The law's demand (3, N) [N, N, N m] body.")
    tau_produced = _log("What the actuators produce (3, N) [N, N, N m] body.")
    thrust = _log("Thrust of each azimuth (6, N) [N].")
    alpha = _log("Angle of each azimuth (6, N) [rad].")
    eta_d = _log("Path point [x_d, y_d, psi_d] at s (3, N).")
    s_dot = _log("s' (N,) [1/s].")
    unmet = _log("Unmet fraction of the demand (N,): 0 when it is attainable.")
    tier = _log("Allocation tier (N,): 0 closed form, 1 QP, 2 safe projection.")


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
        self.last_priming = -1

    def priming(self, done: int, total: int) -> None:
        """Show the BINN's priming of a fresh leg (Euler steps taken of at most ``total``)."""
        pct = int(100 * min(done / max(total, 1), 1.0))
        if self.on and pct != self.last_priming:
            bar = "#" * (pct // 4)
            sys.stderr.write(f"\rBINN priming [{bar:<25}] {pct:3d}% ({done} of at most "
                             f"{total} steps)")  # fmt: skip
            if pct >= 100:
                sys.stderr.write("\n")
            sys.stderr.flush()
            self.last_priming = pct
        if pct >= 100:
            self.last_priming = -1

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


def simulate_voyage(
    scenario: Scenario, *, backend: str = "c", backstepping: BacksteppingGains | None = None,
    pid: PIDGains | None = None, observer: ObserverGains | None = None,
    progress: bool | None = None, guard: GuardLimits | None = None,
    record_landscapes: bool = False,
) -> VoyageResult:  # fmt: skip
    """Run the voyage of ``scenario`` from p0 to pt (see the module docstring).

    The planners run in Python at events (a decision at each circle of acceptance, a new
    global leg); between events the closed-loop step runs in stretches of generated C.

    Parameters
    ----------
    scenario : Scenario
        The voyage: map, start and goal, planner settings, moving obstacles, current,
        sensors, thruster failures, step and time limit (:func:`load_scenario`).
    backend : {"c", "casadi"}
        Generated-C stretches (fast), or the same step through CasADi step by step (the
        reference; they agree to 1e-9).
    backstepping, pid, observer : gain dataclasses, optional
        Gains; defaults where left out. The scenario's ``law`` picks backstepping or PID.
    progress : bool, optional
        Show a progress bar on stderr; default: when stderr is a terminal.
    guard : GuardLimits, optional
        Where the voyage stops as diverged (a state no ship can have: ``diverged``) or as
        stalled (no progress along the route for ``stall_time``); defaults of
        :class:`~autovoyage.sim.guards.GuardLimits` where left out.
    record_landscapes : bool, optional
        Keep the BINN landscape of every decision in ``landscapes`` (for
        :func:`~autovoyage.sim.animate.write_animation`; a copy of the grid per decision).

    Returns
    -------
    VoyageResult
        The trajectory, its events and why it ended (``reached``, ``reason``): the goal
        reached, the time limit, no way on, no progress, or divergence.

    Raises
    ------
    InputError
        Bad scenario values (start or goal inside an obstacle, ...), from the planners.
    NoPathError
        The global planner finds no route.
    autovoyage.interrupts.Interrupted
        SIGINT (or SIGTERM, see :func:`~autovoyage.interrupts.terminate_as_interrupt`)
        during the voyage; its ``partial`` is the voyage so far (``interrupted`` set).
    """
    scn = scenario
    t_wall = time.perf_counter()
    if not isinstance(scn, Scenario):
        raise InputError(f"`scenario` must be a Scenario (load_scenario, scenario_from_dict), "
                         f"got {type(scn).__name__}")  # fmt: skip
    if backend not in ("c", "casadi"):
        raise InputError(f"`backend` must be 'c' or 'casadi', got {backend!r}")
    if guard is not None and not isinstance(guard, GuardLimits):
        raise InputError(f"`guard` must be GuardLimits, got {type(guard).__name__}")
    gains = pack_gains(backstepping, pid, observer)
    world, local_obs = _world(scn)
    start, goal = np.array(scn.start), np.array(scn.goal)
    for i, poly in enumerate(local_obs):
        if poly.covers(shapely.Point(start)) or poly.covers(shapely.Point(goal)):
            raise InputError(f"the start or goal lies inside `map.local_obstacles[{i}]`")
    own = shapely.Polygon(hull_outline(np.array([*start, scn.heading])).T)
    for i, m in enumerate(scn.moving_obstacles):
        if MovingObstacle(m.start, m.heading, m.speed, m.size, 1.0).footprint().intersects(own):
            raise InputError(f"`moving_obstacles[{i}]` starts on the own ship: its hull "
                             f"overlaps the own hull at the start ({start[0]:g}, "
                             f"{start[1]:g})")  # fmt: skip
    if world is not None and scn.use_global:
        route = GlobalPlanner(world, scn.clearance).plan(start, goal).waypoints
    else:
        if world is not None:  # still validate start and goal against the map
            GlobalPlanner(world, scn.clearance).check_endpoints(start, goal)
        route = np.array([start, goal])
    # The local planner sees every static obstacle grown by half the hull's beam, so that a
    # path through the centres of free cells keeps the hull itself off the obstacles.
    half_beam = CSADParameters().hull.beam / 2
    raw = static_obstacles(world, local_obs)  # the land beyond the boundary is one too
    static = [o.buffer(half_beam) for o in raw]
    static_raw = union_all(raw) if raw else None  # what the swept hull must clear
    rules = ChoiceRules(hull_clearance=scn.hull_clearance)
    decision_radius = max(scn.acceptance_radius, scn.decision_distance)
    chain = chain_cells(scn.chain_length, scn.cell[0])
    check_decision_radius(decision_radius, scn.cell, chain)
    # the plant's and the designs' vessel, and the allocation's QP solver
    options = LoopOptions(scn.law, damping=scn.damping, allocator=scn.allocator)
    runner = LoopRunner(options, backend)
    noise_at = _MeasurementNoise(scn)
    dt, n_total = scn.dt, int(round(scn.duration / scn.dt))
    eta0 = np.array([*start, scn.heading], dtype=float)
    # grows with the steps simulated, not with duration / dt
    rec = Record(STATE.pack(eta=eta0, eta_hat=eta0, conf=1.0), LOG.size, n_total)
    # one pair of stretch buffers for the voyage (the record copies what it keeps): fresh
    # arrays per stretch cost their pages' first touch, about 0.1 us a step
    out_X = np.empty((STATE.size, STRETCH_MAX), order="F")
    out_log = np.empty((LOG.size, STRETCH_MAX), order="F")
    guard = guard or GuardLimits(stall_time=scn.stall_time)
    stall = StallWatch(guard)
    others = [MovingObstacle(m.start, m.heading, m.speed, m.size, m.inflate)
              for m in scn.moving_obstacles]  # fmt: skip
    events: list = []
    landscapes: list = []
    if record_landscapes:
        from autovoyage.sim.animate import landscape_record
    leg = 0
    bar = _Progress(scn.duration, progress)

    def new_local(k: int, start: FloatArray | None = None) -> LocalPlanner:
        # A global leg shorter than the cells gets cells as long as the leg (the BINN needs
        # at least one cell along it); the across size stays. A leg starts at route[k], or
        # where the previous one ended when that was short of it (sim.choice.leg_end).
        p_k = route[k] if start is None else start
        leg_length = float(np.linalg.norm(route[k + 1] - p_k))
        cell = (min(scn.cell[0], leg_length), scn.cell[1])
        return LocalPlanner(p_k, route[k + 1], cell=cell, width=scn.local_area[0],
                            extension=scn.local_area[1], obstacles=tuple(static),
                            window=scn.window, chain=chain_cells(scn.chain_length, cell[0]),
                            progress=bar.priming)  # fmt: skip

    local = new_local(0)
    limits = (SpeedLimits.for_vessel(scn.speed, margin=scn.speed_margin, params=options.params)
              if scn.speed_profile == "curvature" else None)  # fmt: skip
    # the chord rule, capped so that no segment starts faster than twice the shortest chord
    # the BINN can choose next (its smaller cell side): faster starts overshoot and cusp
    path = StepwisePath(start, lam=scn.lam, lam_rule=scn.lam_rule, lam_cap=scn.lam_cap_factor * min(scn.cell),
                        limits=limits, heading=scn.heading, backend=backend)  # fmt: skip
    waypoints = [start.copy()]
    target = None
    k, reached, reason = 0, False, "time limit"
    diverged, signum = False, None

    def positions(step: int) -> list[MovingObstacle]:
        return [o.moved(step * dt) for o in others]

    # COLREGs (autovoyage.colregs): each decision assesses every vessel from CPA and TCPA and
    # marks the zones that keep the rules; the hull zones sweep the time one decision commits
    memory, assessed, last_state = EncounterMemory(), [], {}
    held_from: float | None = None  # when the present hold began [s]; None while sailing
    sweep = (scn.cell[0] + decision_radius) / scn.speed  # [s]
    gap = scn.cell[0] + decision_radius + 1.0  # [m]
    # a zone closes a cell where it reaches into the middle CORE of its length, more where
    # the narrowest zone (a vessel's track, across it: the own reach, the safety distance
    # and the margin either side) could otherwise lie within the outer parts of two cells
    narrowest = 2.0 * (own_extent(0.0)[1] + scn.colregs.safety_distance + scn.colregs.margin)
    core = min(max(CORE, 1.0 - narrowest / scn.cell[0]), 1.0)

    def mark_moving(step: int, eta_hat: FloatArray, nu_hat: FloatArray, here: FloatArray,
                    psi_here: float) -> None:  # fmt: skip
        """Mark the vessels and their zones for a decision made from ``here`` at the path's
        heading ``psi_here`` there (the path's end, where the own ship holds if it waits);
        the encounters are assessed from the own ship's estimate ``eta_hat``, ``nu_hat`` as
        it sails now."""
        nonlocal memory
        now = positions(step)
        if not now or not scn.colregs.enabled:
            local.set_moving_obstacles(now, here, psi_here)
            return
        c, s_ = np.cos(eta_hat[2]), np.sin(eta_hat[2])
        v_own = np.array([c * nu_hat[0] - s_ * nu_hat[1], s_ * nu_hat[0] + c * nu_hat[1]])
        if np.linalg.norm(v_own) < 0.5 * scn.speed:  # at rest or holding: judge by the plan
            v_own = scn.speed * np.array([c, s_])
        encs, memory = assess(eta_hat[:2], eta_hat[2], v_own, now, memory, scn.colregs)
        for e in encs:
            assessed.append((step * dt, e))
            state = (e.situation, e.act) if e.risk else None
            if state != last_state.get(e.index):
                text = (f"vessel {e.index + 1}: {e.situation} (rule {e.rule}, {e.role})"
                        f"{', acting' if e.act else ''}; outline CPA {e.d_outline:.2f} m, "
                        f"TCPA {e.t_cpa:.0f} s" if e.risk else f"vessel {e.index + 1}: clear")
                events.append((step * dt, "colreg", text))
                last_state[e.index] = state
        area = union_all(list(local.grid.cell_boxes())).convex_hull
        # the zones of the vessels that move, and apart those of moored ones (``still``:
        # no hold opens them); the two sets are those of one call, danger and lanes being
        # the moving vessels' only
        def zones_of(ks: list[int]) -> list:
            return encounter_zones([encs[k] for k in ks], [now[k] for k in ks], here, psi_here,
                                   scn.colregs, sweep=sweep, gap=gap, area=area,
                                   passage=2.5 * scn.cell[1])  # fmt: skip

        zones = zones_of([k for k, o in enumerate(now) if o.speed > STILL])
        still = zones_of([k for k, o in enumerate(now) if o.speed <= STILL])
        astern = any(e.act and e.situation == "overtaken" for e in encs)
        # holding is no safe action where a vessel that keeps its course would run the own
        # ship down (colregs.zones.in_the_way): then the best climbing neighbour, the escape
        # lane's way; cut off from the target elsewhere, the own ship first closes in on it
        # through the cells where holding is safe, then holds (rule 8: a speed change)
        in_way = in_the_way(encs, now, here, scn.colregs, sweep=sweep, gap=gap)

        def safe_wait(point: FloatArray) -> bool:
            # judged when and as the own ship would lie there: the vessels move on
            # meanwhile, and its heading is about that of the way there
            d = np.asarray(point, float) - here
            t_there = float(np.linalg.norm(d)) / scn.speed
            psi = float(np.arctan2(d[1], d[0])) if t_there > 0 else psi_here
            then = [o.moved(t_there) for o in now]
            return not in_the_way(encs, then, point, scn.colregs, sweep=sweep, gap=gap,
                                  overtaken=True, heading=psi, sweeps=HOLD_SWEEPS)  # fmt: skip

        # from where holding is safe, a hold (rule 8(e)) instead of a side step, unless a
        # rule asks for a turn or the way has not opened in HOLD_SWEEPS sweeps of holding;
        # the zones of moored vessels (``still``), like static obstacles, no hold opens
        held = 0.0 if held_from is None else step * dt - held_from
        aside = any(e.needs_turn for e in encs) or held >= HOLD_SWEEPS * sweep
        # the middle-half rule serves where to hold; while a head-on vessel asks for a turn
        # (rule 14), zones close every cell they reach into
        head_on = any(e.act and e.situation == "head-on" for e in encs)
        local.set_moving_obstacles(now, here, psi_here, zones=zones, still=still,
                                   core=1.0 if head_on else core, hold=not (astern or in_way),
                                   step_aside=aside, safe_wait=safe_wait)  # fmt: skip

    vessels_move = any(o.speed > STILL for o in others)  # waits for them end

    def to_go(eta: FloatArray) -> float:
        """Distance still to go along the route from ``eta`` [m] (the stall guard's)."""
        rest = np.linalg.norm(np.diff(route[leg + 1 :], axis=0), axis=1).sum()
        return float(np.linalg.norm(eta[:2] - route[leg + 1]) + rest)

    def stall_reason(waited: float) -> str | None:
        """After a stretch: the stall guard's reason to stop, or None.

        ``waited`` [s] of holding for moving vessels is left out of the count (they pass).
        """
        if vessels_move and waited > 0:
            stall.waited(waited)
        if not stall.stalled(k * dt, to_go(STATE.get(rec.state, "eta"))):
            return None
        events.append((k * dt, "stalled", _stalled(guard)))
        return _stalled(guard)

    try:
        while k < n_total:
            if target is None:  # decide the next local waypoint (eq. 6.5-6.6)
                x_k = rec.state
                eta_hat = STATE.get(x_k, "eta_hat")
                # The decision is the next neuron from the waypoint being approached, at the
                # path's heading there; it is made decision_distance before that waypoint,
                # so the speed profile can be replanned from where the path point is
                # (bumpless) and the vessel slows down before a hard turn, not inside it.
                if path.segments:
                    here = path.waypoints[-1]
                    psi_here = float(path.reference(path.s_max).eta_d[2])
                    replan: float | None = float(STATE.get(x_k, "s")) - (len(path.segments) - 1)
                else:
                    here, psi_here, replan = eta_hat[:2], float(eta_hat[2]), None
                mark_moving(k, eta_hat, STATE.get(x_k, "nu_hat"), here, psi_here)
                try:
                    dec, tier = choose_waypoint(local, path, here, psi_here, static_raw, rules,
                                                replan_from=replan)  # fmt: skip
                    if tier > 0:
                        events.append((k * dt, "relaxed", "waypoint rules relaxed to tier "
                                       f"{tier}: {CHOICE_TIERS[tier]}"))  # fmt: skip
                except NoPathError as exc:
                    reason = f"cannot proceed: {exc}"
                    break
                if dec.status != "wait":
                    held_from = None
                elif held_from is None:
                    held_from = k * dt
                if record_landscapes:
                    landscapes.append(landscape_record(local, k * dt))
                if dec.status == "wait" and not path.segments:
                    # Blocked before the first segment (a vessel's COLREG zones close the way
                    # at the start): there is no path to hold on, so the own ship stays where
                    # it is, at rest as it starts, for one stretch's time, then looks again.
                    events.append((k * dt, "wait", "blocked at the start; holding"))
                    m = min(runner.steps, n_total - k)
                    eta_k = STATE.get(rec.state, "eta")
                    rec.hold(m, LOG.pack(eta_d=eta_k))  # the reference: where it holds
                    k += m
                    if (why := stall_reason(m * dt)) is not None:
                        reason = why
                        break
                    continue
                if dec.status == "wait":
                    events.append((k * dt, "wait", "every neighbour cell blocked; holding"))
                    target_pt = np.array([1e9, 1e9])  # no event: one stretch, then look again
                else:
                    if dec.status == "reached" and leg + 2 < len(route):  # not the goal itself
                        end = leg_end(path, dec.waypoint, within=max(scn.cell))
                        if np.any(end != dec.waypoint):
                            events.append((k * dt, "leg end", "p_k+1 lies behind the path's "
                                           "end in its cell; the leg ends at the path's end"))
                            dec = replace(dec, waypoint=end)
                    if np.linalg.norm(dec.waypoint - path.waypoints[-1]) > 1e-9:
                        try:
                            path.extend(dec.waypoint, replan_from=replan)
                        except InputError as exc:  # e.g. a reversal the path cannot make
                            reason = f"cannot proceed: {exc}"
                            break
                        waypoints.append(dec.waypoint.copy())
                    target_pt = dec.waypoint
                    events.append((k * dt, dec.status, f"waypoint ({target_pt[0]:.2f}, "
                                                       f"{target_pt[1]:.2f})"))  # fmt: skip
                final = dec.status == "reached" and leg + 2 >= len(route)
                radius = scn.acceptance_radius if final else decision_radius
                target = (target_pt, dec.status, radius)
            i0 = max(len(path.segments) - K_SEGMENTS, 0)
            C = path.window(i0, K_SEGMENTS)
            # A stretch runs to its event (the generated loop stops there), at most
            # STRETCH_MAX steps so that the guards look in between; a hold runs one hold
            # interval (runner.steps) and looks again.
            n = min(runner.steps if target[1] == "wait" else STRETCH_MAX, n_total - k)
            t_steps = (k + np.arange(n)) * dt
            noise = noise_at(k, n)
            valid = measurement_valid(t_steps, scn.dropouts)
            in_service = np.ones((6, n))
            for idx, when in scn.failures:
                in_service[idx - 1, t_steps >= when] = 0.0
            consts = [C, float(i0), path.s_max, target[0], target[2], scn.speed,
                      np.asarray(scn.current, float), np.zeros(3), dt, gains,
                      np.asarray(scn.coverage, float)]  # fmt: skip
            Xs, logs = runner.run(rec.state, noise, valid, in_service, consts,
                                  out=(out_X[:, :n], out_log[:, :n]))  # fmt: skip
            hit = np.flatnonzero(LOG.get(logs, "event") > 0.5)
            # steps up to and including the event (a runner may stop at it: fewer columns)
            m = int(hit[0]) + 1 if hit.size else logs.shape[1]
            bad = first_divergence(Xs[:, :m], guard)
            bad_log = np.flatnonzero(~np.isfinite(logs[:, :m]).all(axis=0))
            if bad is not None or bad_log.size:
                # state column j is the state at (k + j + 1) dt, log column j the outputs at
                # (k + j) dt; the record keeps the j steps before either went bad
                j, why = bad if bad is not None else (m, "")
                t_bad = (k + j + 1) * dt
                if bad_log.size and bad_log[0] <= j:
                    j, why = int(bad_log[0]), "non-finite control output"
                    t_bad = (k + j) * dt
                rec.append(Xs[:, :j], logs[:, :j])  # up to the last state inside the ranges
                k += j
                diverged, reason = True, f"diverged at t = {t_bad:.2f} s: {why}"
                events.append((t_bad, "diverged", why))
                break
            rec.append(Xs[:, :m], logs[:, :m])
            k += m
            rec.state[STATE.index("done")] = 0.0  # the event is consumed
            bar.update(k * dt)
            waited = 0.0
            if hit.size:
                status = target[1]
                if status == "reached":
                    if leg + 2 >= len(route):
                        # the circle is judged on the estimate, as on board; the simulator
                        # knows where the vessel is (a long dropout may leave them apart)
                        off = float(np.linalg.norm(STATE.get(rec.state, "eta")[:2] - goal))
                        if off <= ESTIMATE_SLACK * scn.acceptance_radius:
                            reached, reason = True, "goal reached"
                            events.append((k * dt, "goal", "inside the circle of acceptance "
                                           "of pt"))  # fmt: skip
                        else:
                            reason = (f"the estimate reached pt, the vessel did not: it is "
                                      f"{off:.2f} m from pt")  # fmt: skip
                            events.append((k * dt, "goal", reason))
                        break
                    leg += 1
                    local = new_local(leg, start=target[0])
                    events.append((k * dt, "leg", f"global leg {leg + 1} of {len(route) - 1}"))
                target = None
            elif target[1] == "wait":  # held on the path while a vessel passes
                target, waited = None, m * dt
            if (why := stall_reason(waited)) is not None:
                reason = why
                break
    except KeyboardInterrupt as exc:  # SIGINT, or SIGTERM as Terminated
        signum = signal_of(exc)
        reason = f"interrupted by {signal_name(signum)} at t = {rec.k * dt:.1f} s"
        events.append((rec.k * dt, "interrupted", reason))
    finally:
        bar.close()  # the progress bar's line is ended before anything else is printed
    X, log = rec.arrays()
    t = np.arange(rec.k + 1) * dt
    result = VoyageResult(
        scn, backend, t, X, log, np.array(waypoints), np.asarray(route), path,
        _positions(others, t), world, local_obs, reached, reason,
        time.perf_counter() - t_wall, events, assessed, diverged, signum is not None,
        landscapes,
    )  # fmt: skip
    if signum is not None:
        raise Interrupted(signum, result)
    return result


ESTIMATE_SLACK = 2.0
"""The goal counts as reached when the true position lies within this many acceptance radii
of pt (the circle itself is judged on the observer's estimate, as on board)."""

STRETCH_MAX = 4096
"""Most steps of one call of the generated loop: 82 s at dt = 0.02 s (decisions come sooner)."""


class _MeasurementNoise:
    """The pose measurement's noise of each step, the same however the voyage is cut.

    Step k's noise is column ``k % BLOCK`` of block ``k // BLOCK``, drawn from
    ``default_rng([seed, block])``: a stretch ending at an event does not shift the stream.
    """

    BLOCK = 4096

    def __init__(self, scn: Scenario) -> None:
        self.seed = scn.seed
        self.sigma = np.array([[scn.position_noise], [scn.position_noise], [scn.heading_noise]])
        self.noisy = bool(np.any(self.sigma > 0))
        self._block: tuple[int, FloatArray] | None = None

    def _draw(self, b: int) -> FloatArray:
        if self._block is None or self._block[0] != b:
            self._block = (b, np.random.default_rng([self.seed, b]).normal(size=(3, self.BLOCK)))
        return self._block[1]

    def __call__(self, k: int, n: int) -> FloatArray:
        """Noise of steps k .. k + n - 1 (3, n) [m, m, rad]."""
        if not self.noisy:
            return np.zeros((3, n))
        out = np.empty((3, n))
        done = 0
        while done < n:
            b, j = divmod(k + done, self.BLOCK)
            m = min(self.BLOCK - j, n - done)
            out[:, done : done + m] = self._draw(b)[:, j : j + m]
            done += m
        return out * self.sigma


def _stalled(limits: GuardLimits) -> str:
    return (f"no progress for {limits.stall_time:g} s (the distance still to go along the route "
            f"shrank by less than {limits.progress:g} m)")  # fmt: skip


def _positions(others: list[MovingObstacle], t: FloatArray) -> FloatArray:
    """Positions of the moving obstacles at the times ``t``: (k, N + 1, 2) [m]."""
    if not others:
        return np.zeros((0, t.size, 2))
    p0 = np.array([o.position for o in others])
    v = np.array([o.velocity for o in others])
    return p0[:, None, :] + t[None, :, None] * v[:, None, :]  # constant velocity
