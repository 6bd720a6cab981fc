"""Encounter assessment: which COLREG situation another vessel poses, and whether to act.

Angles (NED, from north towards east, wrapped to (-pi, pi]):

- relative bearing ``beta``: the direction of the other vessel from the own ship, relative
  to the own heading, + to starboard;
- relative course ``chi``: the other vessel's heading minus the own heading;
- aspect ``alpha``: the direction of the own ship from the other vessel, relative to *its*
  heading.

Sectors (tested in this order, the first that holds decides):

1. **overtaking** (rule 13, own ship give-way): the own ship comes up from more than
   22.5 deg abaft the other's beam, ``|alpha| > OVERTAKING_SECTOR`` = 112.5 deg (its
   sternlight sector), and closes (``t_cpa > 0``);
2. **overtaken** (rules 13 and 17, own ship stand-on): the other vessel lies more than
   112.5 deg from the own bow, ``|beta| > OVERTAKING_SECTOR``, and closes;
3. **head-on** (rule 14): nearly ahead and on a nearly reciprocal course,
   ``|beta| <= HEAD_ON_BEARING`` and ``|chi| >= pi - HEAD_ON_COURSE`` (both 22.5 deg: rule
   14(c) asks to assume a head-on situation when in doubt, so the band is wide, one
   compass point either side of dead ahead and of the reciprocal);
4. **crossing**: otherwise, give-way (rules 15, 16) when the other vessel is on the own
   starboard side (``beta > 0``), stand-on (rule 17) when on the port side.

Action is needed (``risk``) when the predicted distance between the hull outlines (not the
centres: :func:`~autovoyage.colregs.cpa.outline_cpa`) falls below the safety distance plus a
risk margin (the prediction is a straight line, the own path is not) within the TCPA
horizon. Once a vessel is a risk, its situation is kept (latched in
:class:`EncounterMemory`) until the vessels open (``t_cpa <= 0``) with the outlines farther
apart than the safety distance: the own ship's manoeuvre changes the angles, and a situation
that flipped mid-manoeuvre would undo it (a give-way turn that reclassified the crosser as
"overtaken" would turn back). One change is kept: a vessel latched as crossing that the own
ship now comes up on from more than 22.5 deg abaft its beam has crossed ahead, and the own
ship is overtaking it (rule 13): it is relatched as "overtaking" (the stand-on closures of
the own port side would otherwise wall off a goal behind it for good).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from autovoyage.colregs.cpa import cpa_tcpa, outline_cpa
from autovoyage.errors import InputError
from autovoyage.inputs import real
from autovoyage.planning.binn.obstacles import MovingObstacle
from autovoyage.types import FloatArray

__all__ = ["HEAD_ON_BEARING", "HEAD_ON_COURSE", "OVERTAKING_SECTOR", "OVERTAKING_COURSE", "RULES",
           "STILL", "Encounter", "EncounterMemory", "ColregSettings", "assess", "classify"]

OVERTAKING_SECTOR = np.deg2rad(112.5)  # [rad] 22.5 deg abaft the beam (rule 13(b))
HEAD_ON_BEARING = np.deg2rad(22.5)  # [rad] "ahead or nearly ahead" (rule 14(b))
HEAD_ON_COURSE = np.deg2rad(22.5)  # [rad] "reciprocal or nearly reciprocal" band (rule 14(a))
DISTANCE_MAX = 1e3  # [m] largest safety distance, risk margin or zone margin (1e300 froze)
TCPA_MAX = 1e5  # [s] largest TCPA horizon (1e300 overflowed the predicted positions)
OVERTAKING_COURSE = np.deg2rad(45.0)  # [rad] a vessel overtaken on about the own course (one
# further off crosses the own leg, and holding back lets it clear the way: Encounter.needs_turn)
STILL = 1e-3  # [m/s] a vessel this slow does not move: an obstacle, never an encounter (its
# heading says nothing of where it goes, and zones along it would never clear)

#: situation -> (the rules that govern it, the own ship's role)
RULES = {
    "head-on": ("14", "give-way"),
    "crossing-give-way": ("15, 16", "give-way"),
    "crossing-stand-on": ("17", "stand-on"),
    "overtaking": ("13, 16", "give-way"),
    "overtaken": ("13, 17", "stand-on"),
}


def _wrap(a: float) -> float:
    return float(np.angle(np.exp(1j * a)))


@dataclass(frozen=True)
class ColregSettings:
    """When the own ship must act, and how its landscape is shaped (scenario ``[colregs]``).

    Parameters
    ----------
    safety_distance : float
        Least distance between the hull outlines [m] (1.0 m: about 0.4 of CSAD's 2.58 m).
    risk_margin : float
        Action is needed when the predicted outline CPA is below ``safety_distance +
        risk_margin`` [m]: the prediction is a straight line, the own ship's path is not.
    tcpa_horizon : float
        A CPA further ahead than this is no risk yet [s].
    stand_on_tcpa : float
        The stand-on vessel keeps course and speed until the CPA is this close in time and
        the give-way vessel has not made it safe, then acts (rule 17(a)(ii), 17(b)) [s].
    margin : float
        Extra width of the landscape's zones for the path between cell centres and the
        tracking error [m].
    enabled : bool
        False: the thesis' behaviour (inflated footprints and the two zones of
        :func:`~autovoyage.planning.binn.obstacles.colreg_zones`).

    Raises
    ------
    InputError
        A distance or margin that is negative or above :data:`DISTANCE_MAX`, or a horizon
        that is not positive or above :data:`TCPA_MAX`.
    """

    safety_distance: float = 1.0
    risk_margin: float = 1.5
    tcpa_horizon: float = 250.0
    stand_on_tcpa: float = 100.0
    margin: float = 0.25
    enabled: bool = True

    def __post_init__(self) -> None:
        for key in ("safety_distance", "risk_margin", "margin"):
            value = real(getattr(self, key), f"colregs.{key}", lo=0, hi=DISTANCE_MAX, unit="m")
            object.__setattr__(self, key, value)
        for key in ("tcpa_horizon", "stand_on_tcpa"):
            value = real(getattr(self, key), f"colregs.{key}", lo=0, lo_open=True, hi=TCPA_MAX,
                         unit="s")  # fmt: skip
            object.__setattr__(self, key, value)


@dataclass(frozen=True)
class Encounter:
    """The assessment of one other vessel at one decision.

    Parameters
    ----------
    index : int
        The vessel's index among the scenario's moving obstacles.
    situation : str
        A key of :data:`RULES`.
    bearing, course, aspect : float
        ``beta``, ``chi`` and ``alpha`` of the module docstring [rad].
    d_cpa, t_cpa : float
        Centre distance at the CPA [m] and the time to it [s] (:func:`cpa_tcpa`).
    d_outline : float
        Least predicted outline distance within the horizon [m].
    risk : bool
        Action needed (or still latched) under the module's rule.
    act : bool
        Whether the own ship acts on it now: always as give-way and when being overtaken;
        as stand-on in a crossing once the CPA is within ``stand_on_tcpa`` while the
        predicted outline CPA is still below the safety distance plus the margin (rule
        17(b)), and from then on.
    """

    index: int
    situation: str
    bearing: float
    course: float
    aspect: float
    d_cpa: float
    t_cpa: float
    d_outline: float
    risk: bool
    act: bool

    @property
    def rule(self) -> str:
        """The COLREG rules that govern the situation, e.g. ``"15, 16"``."""
        return RULES[self.situation][0]

    @property
    def role(self) -> str:
        """``"give-way"`` or ``"stand-on"``."""
        return RULES[self.situation][1]

    @property
    def needs_turn(self) -> bool:
        """Whether the own ship, acting, must alter course: holding back answers nothing.

        Head-on (rule 14(a): each alters course to starboard), and overtaking a vessel on
        about the own course (rule 13, within :data:`OVERTAKING_COURSE`: holding back behind
        it never brings the own ship past). A speed change can answer any other encounter
        (rule 8(e)): a crossing vessel, or one overtaken across the own leg, clears the way.
        """
        if not self.act:
            return False
        return self.situation == "head-on" or (self.situation == "overtaking"
                                               and abs(_wrap(self.course)) < OVERTAKING_COURSE)


@dataclass(frozen=True)
class EncounterMemory:
    """Situations latched per vessel index (explicit state of :func:`assess`).

    Parameters
    ----------
    latched : dict of int to (str, bool)
        Vessel index -> (situation, whether the own ship has begun to act), for the vessels
        that are (still) a risk. Acting is latched too: a stand-on vessel that has begun to
        act (rule 17(b)) does not resume its course when holding back lengthens the TCPA.
    """

    latched: dict = field(default_factory=dict)


def classify(bearing: float, course: float, aspect: float, closing: bool) -> str:
    """Return the situation of the module's sectors.

    Parameters
    ----------
    bearing, course, aspect : float
        ``beta``, ``chi`` and ``alpha`` [rad].
    closing : bool
        Whether the vessels are closing (``t_cpa > 0``).

    Returns
    -------
    str
        A key of :data:`RULES`.

    Examples
    --------
    >>> classify(0.0, np.pi, 0.0, True)
    'head-on'
    >>> classify(np.pi / 2, -np.pi / 2, 0.0, True)  # from starboard, heading across to port
    'crossing-give-way'
    >>> classify(np.deg2rad(-30), np.deg2rad(80), np.deg2rad(-70), True)
    'crossing-stand-on'
    >>> classify(0.0, 0.0, np.pi, True)  # dead ahead on the same course, slower
    'overtaking'
    >>> classify(np.pi, 0.0, 0.0, True)  # dead astern, faster
    'overtaken'
    """
    if closing and abs(aspect) > OVERTAKING_SECTOR:
        return "overtaking"
    if closing and abs(bearing) > OVERTAKING_SECTOR:
        return "overtaken"
    if abs(bearing) <= HEAD_ON_BEARING and abs(course) >= np.pi - HEAD_ON_COURSE:
        return "head-on"
    return "crossing-give-way" if bearing > 0 else "crossing-stand-on"


def assess(own_position: FloatArray, own_heading: float, own_velocity: FloatArray,
           others: list[MovingObstacle], memory: EncounterMemory, settings: ColregSettings
           ) -> tuple[list[Encounter], EncounterMemory]:  # fmt: skip
    """Assess every other vessel from CPA and TCPA, and update the latched situations.

    Parameters
    ----------
    own_position : array_like, shape (2,)
        Own ship (north, east) [m], NED.
    own_heading : float
        Own heading psi [rad].
    own_velocity : array_like, shape (2,)
        Own velocity over ground (north, east) [m/s], NED.
    others : list of MovingObstacle
        The other vessels now (their index is their place in the list).
    memory : EncounterMemory
        The situations latched at the previous decision.
    settings : ColregSettings
        Safety distance and horizons.

    Returns
    -------
    encounters : list of Encounter
        One per vessel in ``others``.
    memory : EncounterMemory
        The new latched situations.

    Examples
    --------
    >>> enc, mem = assess([0, 0], 0.0, [0.1, 0], [MovingObstacle([20, 0], np.pi, 0.1)],
    ...                   EncounterMemory(), ColregSettings())
    >>> enc[0].situation, enc[0].risk, mem.latched
    ('head-on', True, {0: ('head-on', True)})
    >>> enc, mem = assess([0, 0], 0.0, [0.1, 0], [MovingObstacle([20, 9], np.pi, 0.1)],
    ...                   EncounterMemory(), ColregSettings())  # passes 9 m off: no risk
    >>> enc[0].risk, mem.latched
    (False, {})
    """
    p_o = np.asarray(own_position, float)
    v_o = np.asarray(own_velocity, float)
    latched = dict(memory.latched)
    out = []
    for i, other in enumerate(others):
        d = other.position - p_o
        bearing = _wrap(np.arctan2(d[1], d[0]) - own_heading)
        course = _wrap(other.heading - own_heading)
        aspect = _wrap(np.arctan2(-d[1], -d[0]) - other.heading)
        d_cpa, t_cpa = cpa_tcpa(p_o, v_o, other.position, other.velocity)
        d_out, _ = outline_cpa(p_o, own_heading, v_o, other.position, other.heading,
                               other.velocity, other.size, horizon=settings.tcpa_horizon)  # fmt: skip
        closing = t_cpa > 0
        # a vessel that does not move is an obstacle, no encounter: no rule governs it
        danger = (other.speed > STILL
                  and d_out < settings.safety_distance + settings.risk_margin)
        if i in latched and not closing and d_out >= settings.safety_distance:
            del latched[i]  # passed and clear: the encounter is over
        now_is = classify(bearing, course, aspect, closing)
        if i in latched and latched[i][0].startswith("crossing") and now_is == "overtaking":
            # the crossing is over, the other vessel has crossed ahead; the own ship, come
            # up from more than 22.5 deg abaft its beam, is overtaking it (rule 13)
            latched[i] = ("overtaking", False)
        if i not in latched and danger:
            latched[i] = (now_is, False)
        situation, acting = latched.get(i, (now_is, False))
        risk = i in latched
        # rule 17(a)(ii), 17(b): the stand-on vessel in a crossing acts once the give-way
        # vessel has not made the CPA safe by stand_on_tcpa before it (the other vessels
        # here never react); one that is being overtaken acts at once, since a vessel
        # closing from astern on a collision course is apparently not keeping out of the way
        # and stepping aside takes the own ship long at this scale
        # (only while it is a danger still: the stand-on vessel that finds the CPA safe, the
        # own ship having moved for another vessel, say, keeps its course and speed)
        act = risk and (acting or situation != "crossing-stand-on"
                        or (t_cpa < settings.stand_on_tcpa and danger))  # fmt: skip
        if risk:
            latched[i] = (situation, act)
        out.append(Encounter(i, situation, bearing, course, aspect, d_cpa, t_cpa, d_out, risk,
                             act))  # fmt: skip
    return out, EncounterMemory(latched)
