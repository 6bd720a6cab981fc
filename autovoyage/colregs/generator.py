"""Generated encounters: swept single-vessel geometries and multi-vessel cases.

The own ship sails the issue's voyage: from (0, 0) north to (``leg``, 0) at ``u`` = 0.1 m/s,
one local frame (no global planner), the default BINN settings. Each other vessel is put on
a collision course: it would meet the own ship's undisturbed position at ``t_meet`` (the
middle of the leg by default), shifted sideways by a CPA offset. For a relative bearing
``beta`` at the start (+ to starboard) and a speed ratio ``k = v / u`` the start distance D
solves ``|C - D (cos beta, sin beta)| = k u t_meet`` for the meeting point C = (u t_meet, 0):

    D = u t_meet (cos beta + sqrt(k^2 - sin^2 beta)),

which exists when ``k >= |sin beta|``; a slower vessel (k < 1) can only be met ahead of the
beam, where the root with ``- sqrt`` is a second geometry: a vessel going the own way, to be
overtaken. Geometries without a root, or starting closer than ``MIN_START`` m, are left out.

Sweep (:func:`sweep_encounters`): bearings 0-345 deg in 15 deg steps, speed ratios 0.5, 0.75,
1, 1.5 and 2, CPA offsets -1, -0.5, 0, 0.5 and 1 m, both roots for the slower vessels: 375
feasible single-vessel encounters.

Multi-vessel cases (:func:`multi_encounters`): :data:`TEMPLATES` has 22 cases of 1-3 vessels
laid out after the structure of Imazu's problem set (Imazu 1987: 22 situations combining
head-on, crossing from either side and overtaking, with one to three target ships); the
geometries here are this module's (bearing, speed ratio, meeting time), not Imazu's
coordinates. Each seed perturbs every vessel (bearing +-7.5 deg, speed ratio x [0.8, 1.25],
meeting time +-40 s, CPA offset +-1 m).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from autovoyage.errors import InputError
from autovoyage.sim.scenario import MovingObstacleSpec, Scenario

__all__ = ["BEARINGS", "CPA_OFFSETS", "MAX_SEEDS", "SPEED_RATIOS", "TEMPLATES", "EncounterCase",
           "base_scenario", "collision_course", "encounter_set", "multi_encounters",
           "sweep_encounters", "with_vessels"]

BEARINGS = tuple(range(0, 360, 15))  # [deg] relative bearing at the start
SPEED_RATIOS = (0.5, 0.75, 1.0, 1.5, 2.0)  # other vessel's speed / own speed
CPA_OFFSETS = (-1.0, -0.5, 0.0, 0.5, 1.0)  # [m] sideways shift of the other's track
MIN_START = 8.0  # [m] closest start distance of another vessel's centre
MAX_SEEDS = 1000  # draws per multi-vessel template at most: 22,000 cases
U_OWN = 0.1  # [m/s] own speed
LEG = 40.0  # [m] own voyage, north
T_MEET = 200.0  # [s] undisturbed meeting time: the middle of the leg

#: 22 cases of (bearing deg, speed ratio, meeting time s) per vessel, after Imazu's set
TEMPLATES: tuple[tuple[tuple[float, float, float], ...], ...] = (
    ((0, 1.0, 200),),                                # 1 head-on
    ((90, 1.5, 200),),                               # 2 crossing from starboard
    ((0, 0.5, 200),),                                # 3 overtaking
    ((45, 1.5, 200),),                               # 4 crossing from starboard, fine bow
    ((0, 1.0, 200), (90, 1.5, 230)),                 # 5 head-on and crossing
    ((90, 1.5, 200), (-90, 1.5, 230)),               # 6 crossing from both sides
    ((0, 0.5, 200), (60, 1.5, 200)),                 # 7 overtaking and crossing
    ((0, 1.0, 200), (180, 1.5, 200)),                # 8 head-on and overtaken
    ((45, 1.0, 180), (-45, 1.0, 220)),               # 9 crossing, both bows
    ((120, 1.5, 200), (0, 1.0, 230)),                # 10 crossing from abaft the beam, head-on
    ((30, 1.0, 200), (-60, 1.0, 200)),               # 11 crossing from both bows at once
    ((0, 0.5, 170), (90, 1.5, 230)),                 # 12 overtaking, then crossing
    ((-30, 1.0, 200), (180, 2.0, 200)),              # 13 stand-on crossing and overtaken
    ((0, 1.0, 200), (90, 1.5, 200), (-90, 1.5, 200)),    # 14 head-on, crossing both sides
    ((45, 1.0, 180), (90, 1.5, 210), (135, 1.5, 240)),   # 15 three from starboard
    ((-45, 1.0, 180), (-90, 1.5, 210), (0, 1.0, 240)),   # 16 two from port, head-on
    ((0, 0.5, 170), (0, 1.0, 230), (90, 1.5, 200)),      # 17 overtaking, head-on, crossing
    ((60, 1.5, 160), (-60, 1.5, 200), (0, 1.0, 240)),    # 18 crossing both sides, head-on
    ((90, 1.5, 200), (180, 1.5, 200), (-90, 1.5, 230)),  # 19 crossing, overtaken, crossing
    ((15, 1.0, 190), (-15, 1.0, 210), (90, 2.0, 200)),   # 20 two nearly head-on, fast crosser
    ((30, 1.0, 180), (60, 1.0, 200), (90, 1.5, 220)),    # 21 crossing traffic from starboard
    ((-30, 1.0, 180), (30, 1.0, 200), (180, 2.0, 220)),  # 22 both bows and overtaken
)


@dataclass(frozen=True)
class EncounterCase:
    """One generated encounter.

    Parameters
    ----------
    name : str
        Unique name, e.g. ``"sweep-b090-k1.00-c+0.0"`` or ``"multi-05-s3"``.
    group : {"sweep", "multi"}
        Which generator made it.
    vessels : tuple of MovingObstacleSpec
        The other vessels (constant course and speed).
    bearing : float
        Relative bearing of the first vessel at the start [deg], 0-360.
    speed_ratio : float
        The first vessel's speed over the own speed.
    cpa_offset : float
        The first vessel's track shift [m].
    """

    name: str
    group: str
    vessels: tuple[MovingObstacleSpec, ...]
    bearing: float
    speed_ratio: float
    cpa_offset: float


def base_scenario(*, duration: float = 1500.0) -> Scenario:
    """Return the own voyage every encounter shares (the module docstring).

    Parameters
    ----------
    duration : float, optional
        Time limit of each voyage [s].

    Returns
    -------
    Scenario
        No map, start (0, 0) heading north, goal (40, 0), u_d 0.1 m/s, default BINN.
    """
    return Scenario(start=(0.0, 0.0), goal=(LEG, 0.0), heading=0.0, speed=U_OWN,
                    use_global=False, duration=duration, name="encounter")  # fmt: skip


def collision_course(bearing: float, speed_ratio: float, *, t_meet: float = T_MEET,
                     cpa_offset: float = 0.0, near: bool = False
                     ) -> MovingObstacleSpec | None:  # fmt: skip
    """Return a vessel that meets the undisturbed own ship at ``t_meet``, or None.

    Parameters
    ----------
    bearing : float
        Relative bearing at the start [deg], + to starboard.
    speed_ratio : float
        Its speed over the own ship's, > 0.
    t_meet : float, optional
        When it would meet the own ship [s].
    cpa_offset : float, optional
        Shift of its track towards its starboard side [m].
    near : bool, optional
        For a slower vessel (``speed_ratio < 1``), the nearer root ``cos beta - sqrt(...)``:
        a vessel ahead going the own way, to be overtaken (the far root comes towards the
        own ship). None where the two roots coincide.

    Returns
    -------
    MovingObstacleSpec or None
        None when no such course exists or it would start within :data:`MIN_START` m.

    Raises
    ------
    InputError
        A speed ratio or meeting time that is not positive.

    Examples
    --------
    The issue's case, from starboard on a collision course:

    >>> v = collision_course(90.0, 1.0)
    >>> v is None  # at k = 1 a vessel abeam would have to start on top of the own ship
    True
    >>> v = collision_course(45.0, 1.0)
    >>> [round(c, 2) for c in v.start], round(v.heading, 4)
    ([20.0, 20.0], -1.5708)
    """
    if not (speed_ratio > 0 and t_meet > 0):
        raise InputError(f"`speed_ratio` and `t_meet` must be positive, got {speed_ratio!r} "
                         f"and {t_meet!r}")  # fmt: skip
    b = np.deg2rad(bearing)
    reach = U_OWN * t_meet
    disc = speed_ratio**2 - np.sin(b) ** 2
    if disc < 0:
        return None
    if near and (speed_ratio >= 1 or disc < 1e-9):
        return None
    dist = reach * (np.cos(b) + (-1 if near else 1) * np.sqrt(disc))
    if dist < MIN_START:
        return None
    start = dist * np.array([np.cos(b), np.sin(b)])
    meet = np.array([reach, 0.0])
    heading = float(np.arctan2(*(meet - start)[::-1]))
    stbd = np.array([-np.sin(heading), np.cos(heading)])
    start = start + cpa_offset * stbd
    return MovingObstacleSpec(start=(float(start[0]), float(start[1])), heading=heading,
                              speed=speed_ratio * U_OWN)  # fmt: skip


def sweep_encounters(*, bearings: tuple = BEARINGS, speed_ratios: tuple = SPEED_RATIOS,
                     cpa_offsets: tuple = CPA_OFFSETS) -> list[EncounterCase]:  # fmt: skip
    """Return the single-vessel sweep (bearing x speed ratio x CPA offset).

    Parameters
    ----------
    bearings : tuple of float, optional
        Relative bearings at the start [deg].
    speed_ratios : tuple of float, optional
        The vessel's speed over the own speed.
    cpa_offsets : tuple of float, optional
        Track shifts [m].

    Returns
    -------
    list of EncounterCase
        The feasible geometries (:func:`collision_course`).

    Examples
    --------
    >>> len(sweep_encounters())
    375
    """
    out = []
    for k in speed_ratios:
        for b in bearings:
            for c in cpa_offsets:
                for near in (False, True):
                    v = collision_course(b, k, cpa_offset=c, near=near)
                    if v is not None:
                        tag = "n" if near else ""
                        name = f"sweep-b{_tag(b % 360, 0)}-k{k:.2f}{tag}-c{_tag(c, 1, '+')}"
                        out.append(EncounterCase(name, "sweep", (v,), float(b % 360),
                                                 float(k), float(c)))  # fmt: skip
    return out


def _tag(value: float, digits: int, sign: str = "") -> str:
    """``value`` in a case name with ``digits`` decimals, more where it has more (up to 6).

    Bearings (``sign`` "") are zero-padded to three integer digits: ``007.5``, ``345``.
    """
    d = next((d for d in range(digits, 7) if abs(round(value, d) - value) < 1e-9), 6)
    return f"{value:+.{d}f}" if sign else f"{value:0{3 + (d + 1 if d else 0)}.{d}f}"


def encounter_set(draw: int = 0, seeds: int = 7, *, single: bool = True) -> list[EncounterCase]:
    """Return the encounters of one draw: 0 the standard set, 1, 2, ... fresh sets.

    Draw 0 is :func:`sweep_encounters` with its defaults and :func:`multi_encounters`
    ``(seeds)``: the set the README's figures come from. A fresh draw ``k`` > 0 shifts every
    bearing of the sweep by one offset drawn in [0.5, 14.5] deg (to 0.01 deg: never a
    bearing of draw 0), draws its five CPA offsets in [-1, 1] m (one in each fifth of the
    range, to 0.01 m) and takes the multi-vessel seeds ``seeds k ... seeds k + seeds - 1``
    (none of another draw's with the same ``seeds``): geometries that other draws almost
    surely do not have, to judge the planner on encounters it was not tuned to.

    Parameters
    ----------
    draw : int, optional
        Which draw, >= 0.
    seeds : int, optional
        Draws per multi-vessel template (:func:`multi_encounters`).
    single : bool, optional
        Include the draw's single-vessel sweep (first, as always).

    Returns
    -------
    list of EncounterCase

    Raises
    ------
    InputError
        ``draw`` or ``seeds`` negative.

    Examples
    --------
    >>> len(encounter_set(0, 1)) == len(sweep_encounters()) + 22
    True
    >>> {c.name for c in encounter_set(1, 1)} & {c.name for c in encounter_set(0, 1)}
    set()
    """
    if isinstance(draw, bool) or not isinstance(draw, int | np.integer) or draw < 0:
        raise InputError(f"`draw` must be a whole number >= 0, got {draw!r}")
    if draw == 0:
        return (sweep_encounters() if single else []) + multi_encounters(seeds)
    rng = np.random.default_rng([13, 0, int(draw)])
    shift = round(float(rng.uniform(0.5, 14.5)), 2)
    offsets = tuple(round(float(x), 2) + 0.0 for x in -1.0 + 0.4 * (np.arange(5) + rng.uniform(
        0.05, 0.95, 5)))  # fmt: skip (+ 0.0: no -0.0)
    swept = sweep_encounters(bearings=tuple(b + shift for b in BEARINGS),
                             cpa_offsets=offsets) if single else []  # fmt: skip
    return swept + multi_encounters(seeds, first_seed=seeds * int(draw))


def multi_encounters(seeds: int = 7, *, first_seed: int = 0) -> list[EncounterCase]:
    """Return the 22 templates, each perturbed by ``seeds`` random draws.

    Parameters
    ----------
    seeds : int, optional
        Draws per template (seed 0 is the template unperturbed).
    first_seed : int, optional
        Seed of the first draw.

    Returns
    -------
    list of EncounterCase
        ``22 * seeds`` cases at most (a draw without a feasible course for some vessel is
        redrawn up to 20 times, then left out).

    Raises
    ------
    InputError
        ``seeds`` < 0.

    Examples
    --------
    >>> len(multi_encounters(2))
    44
    """
    if not 0 <= seeds <= MAX_SEEDS:
        raise InputError(f"`seeds` must be in [0, {MAX_SEEDS}], got {seeds!r}")
    out = []
    for n, template in enumerate(TEMPLATES, start=1):
        for s in range(first_seed, first_seed + seeds):
            rng = np.random.default_rng([13, n, s])
            for _ in range(20):
                vessels = []
                for b, k, t in template:
                    if s == 0:
                        db, fk, dt, c = 0.0, 1.0, 0.0, 0.0
                    else:
                        db, fk = rng.uniform(-7.5, 7.5), np.exp(rng.uniform(np.log(0.8),
                                                                            np.log(1.25)))
                        dt, c = rng.uniform(-40, 40), rng.uniform(-1, 1)
                    vessels.append(collision_course(b + db, k * fk, t_meet=t + dt,
                                                    cpa_offset=c, near=k < 1))  # fmt: skip
                if all(v is not None for v in vessels):
                    b0 = template[0][0]
                    out.append(EncounterCase(f"multi-{n:02d}-s{s}", "multi", tuple(vessels),
                                             float(b0 % 360), template[0][1], 0.0))  # fmt: skip
                    break
    return out


def with_vessels(scenario: Scenario, case: EncounterCase) -> Scenario:
    """Return ``scenario`` with the case's vessels and name.

    Parameters
    ----------
    scenario : Scenario
        The own voyage (:func:`base_scenario`).
    case : EncounterCase
        The encounter.

    Returns
    -------
    Scenario
        The same voyage with ``moving_obstacles = case.vessels``.
    """
    return replace(scenario, moving_obstacles=case.vessels, name=case.name)
