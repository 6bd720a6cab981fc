"""The rules written into the BINN's activity landscape: obstacle zones per encounter.

The thesis' BINN avoids another vessel because its cells are obstacle neurons (ch. 6.2.2);
activity then flows around it, and the next-neuron rule (eq. 6.6) climbs that activity.
A rule is kept the same way, not by a separate controller: the water the rule forbids
becomes obstacle neurons too, so the landscape's only open way round is the lawful one.
Every zone is a rectangle in the other vessel's frame (``a`` along its heading, ``b`` to its
starboard), grown by the safety distance, the own hull's extent towards it and a margin:

- **hull zone**, every vessel, always: its outline swept ``sweep`` seconds ahead (the time
  the own ship commits to the path of one decision), with the thesis' inflated footprint;
- **crossing, give-way** (rules 15, 16): its track ahead, from the bow to ``far`` past the
  point where it crosses the own ship's track: the own ship cannot cross ahead of it and
  passes astern, which for a vessel on the starboard side is a turn to starboard;
- **head-on** (rule 14): its whole track ahead, and the water on its starboard side (the own
  ship's port side of it) beside the track: the way round is to starboard, port to port.
  An own ship still far ahead on its starboard side (a vessel fine on the port bow whose
  track passes the own ship to starboard) gets the turn to starboard across its track: the
  track is closed only to ``cross_from`` ahead of it (the front of the lane's test,
  :func:`in_the_way`, plus the margin and the track's half width) and behind the own ship,
  and its starboard side up to 1.5 ``gap / 2`` short of the own ship;
- **overtaking** (rule 13): the track ahead of it for ``ahead`` metres: the own ship keeps
  clear on either side until past and clear ahead;
- **overtaken** (rules 13, 17(a)(ii)): its track ahead, but for a strip across it at the own
  ship's position, open only towards its starboard side (the own starboard, for a vessel
  coming up astern on about the own course): the own ship steps out of its way to starboard,
  and does not hold (:meth:`~autovoyage.planning.binn.LocalPlanner.set_moving_obstacles`
  ``hold``: holding would let it run the own ship down); its hull zone is not swept ahead
  (that would cover the own ship);
- **crossing, stand-on**, once it must act (rule 17(b), 17(c)): its track ahead to ``far``
  (no crossing ahead of it) and the own ship's port side ahead of it (no turn to port for a
  vessel on the port side): what is left is to hold back, a speed change (rule 8(b)), or a
  turn to starboard;
- **in its way already** (rules 2(b), 17(b)), any situation but overtaken: when a vessel
  would bring its outline within the safety distance of an own ship that stays where it is
  within ``LANE_SWEEPS`` sweeps (:func:`in_the_way`), the rule zones of every vessel are
  left out (the danger overrides the rules, rule 2(b); the hull zones stay), its
  track stays closed (from its stern to ``FAR`` past the own ship) and an escape lane, a
  band across its track from the own ship out to the side of the track the own ship is on,
  is cut out of its zones: holding there would let it run the own ship down, so the
  landscape's way leads sideways out of its path, not on along its track towards it, nor
  across it, nor away along it (backing away along the track of a vessel that comes is no
  way out of its way). Where no neighbour climbs, the planner still does not hold but takes
  an open neighbour, one where holding is safe first
  (:meth:`~autovoyage.planning.binn.LocalPlanner.decide`).
- **where to stop** (rule 8, a speed change): the voyage's ``safe_wait`` asks
  :func:`in_the_way` with a reach of at least ``HOLD_SWEEPS`` sweeps of the own run (a
  hold lasts until the way opens), vessels
  coming up from astern counted, when and as the own ship would lie there (the heading of
  the way there: after a side step it lies across its leg); the planner takes no step from
  where stopping is safe to where it is not, and where stopping is not safe it makes for
  the nearest open cell where it is before it holds. A vessel that does not move threatens
  nobody (its footprint and hull zone are obstacles all the same).

Before the stand-on vessel must act, only the hull zone is drawn, so it keeps its course and
speed (rule 17(a)(i)). A vessel slower than ``STILL`` does not move: it is an obstacle (its
footprint and hull zone), no encounter, and in nobody's way. A track zone that has the own
ship inside leaves it a way out: a strip across the track at the own ship (``gap`` towards
the other vessel, ``gap / 2`` beyond), open only towards the side it may leave by (to
starboard in a head-on, else the nearer side); otherwise every neighbour cell would be
closed and the own ship would hold where the other vessel is going.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import shapely
from shapely.geometry import Polygon

from autovoyage.colregs.situation import STILL, ColregSettings, Encounter
from autovoyage.planning.binn.obstacles import MovingObstacle
from autovoyage.types import FloatArray
from autovoyage.vessel import CSADParameters

__all__ = ["HOLD_SWEEPS", "LANE_SWEEPS", "encounter_zones", "in_the_way", "own_extent"]

TURN_ALLOWANCE = np.deg2rad(30.0)  # [rad] own heading change the extents allow for
FAR = 60.0  # [m] "to the edge of the local area" for the long zones
SIDE = 12.0  # [m] width of the side closures
LANE_SWEEPS = 2.0  # the escape lane opens this many sweeps before the vessel would arrive
HOLD_SWEEPS = 4.0  # where the own ship may stop (safe_wait): no vessel within this many
# sweeps of the own run (a hold lasts until the way opens, often longer than the lane's two
# sweeps, and an own ship that stopped across its leg after a side step cannot turn back)
TIE = 0.05  # [m] an own ship this near a head-on vessel's track line escapes to starboard
LANE_INNER = 1.0  # [m] the lane reaches this far past the own ship towards the track's far
# side: the cells beside the own ship on the lane's side are then open whole (a sliver of
# zone in one would close it, and the corner-cut rule the diagonal moves past it)


def own_extent(course: float, params: CSADParameters | None = None) -> tuple[float, float]:
    """Return how far the own hull reaches along and across another vessel's track.

    Parameters
    ----------
    course : float
        The other vessel's heading minus the own heading, ``chi`` [rad].
    params : CSADParameters, optional
        The own vessel (CSAD by default).

    Returns
    -------
    along, across : float
        Largest reach of the own outline from its centre along the other's heading and
        across it [m], over own headings within :data:`TURN_ALLOWANCE` of the present one.

    Examples
    --------
    >>> [round(e, 2) for e in own_extent(np.pi)]  # head-on: across the track, about B/2
    [1.29, 0.84]
    """
    h = (params or CSADParameters()).hull
    half_l, half_b = h.length_pp / 2, h.beam / 2
    angles = course + np.array([-TURN_ALLOWANCE, 0.0, TURN_ALLOWANCE])
    along = np.abs(np.cos(angles)) * half_l + np.abs(np.sin(angles)) * half_b
    across = np.abs(np.sin(angles)) * half_l + np.abs(np.cos(angles)) * half_b
    return float(min(along.max(), half_l)), float(min(across.max(), half_l))


def _box(other: MovingObstacle, back: float, front: float, port: float, stbd: float) -> Polygon:
    """Rectangle ``a`` in [back, front] along, ``b`` in [-port, stbd] across, in its frame."""
    f = np.array([np.cos(other.heading), np.sin(other.heading)])
    s = np.array([-f[1], f[0]])
    corners = [(back, -port), (front, -port), (front, stbd), (back, stbd)]
    return Polygon([other.position + a * f + b * s for a, b in corners])


def _along(other: MovingObstacle, point: FloatArray) -> tuple[float, float]:
    """``(a, b)`` of ``point`` in the other vessel's frame [m]."""
    f = np.array([np.cos(other.heading), np.sin(other.heading)])
    d = np.asarray(point, float) - other.position
    return float(d @ f), float(d[0] * -f[1] + d[1] * f[0])


def _crossing(other: MovingObstacle, own_position: FloatArray, own_heading: float) -> float:
    """Distance along the other's track to where it meets the own ship's track line [m]."""
    f = np.array([np.cos(other.heading), np.sin(other.heading)])
    g = np.array([np.cos(own_heading), np.sin(own_heading)])
    den = f[0] * g[1] - f[1] * g[0]
    d = np.asarray(own_position, float) - other.position
    if abs(den) < 1e-6:
        return _along(other, own_position)[0]
    return float((d[0] * g[1] - d[1] * g[0]) / den)


def _corridor(other: MovingObstacle, back: float, end: float, width: float,
              own_position: FloatArray, step: float, near: float, escape: int) -> list[Polygon]:
    """Its track from ``back`` to ``end``, with a way out for an own ship caught inside.

    An own ship inside the track zone would find every neighbour cell closed and hold
    position where the other vessel is going to be. The zone therefore leaves a strip across
    the track at the own ship (from ``2 step`` towards the other vessel to ``step`` beyond),
    open only from the own ship towards ``escape`` (+1: the other's starboard side, -1: its
    port side, 0: the nearer).
    """
    a_own, b_own = _along(other, own_position)
    if not (back < a_own < end and abs(b_own) < width + near):
        return [_box(other, back, end, width, width)]
    side = escape or (1 if b_own >= 0 else -1)
    out = []
    # twice as far towards the other vessel: the way out runs forward and aside, not square
    lo, hi = (a_own - 2 * step, a_own + step)
    if lo > back:
        out.append(_box(other, back, lo, width, width))
    if hi < end:
        out.append(_box(other, hi, end, width, width))
    if side < 0 and b_own + near < width:  # open towards its port side (b < 0)
        out.append(_box(other, lo, hi, -(b_own + near), width))
    elif side > 0 and b_own - near > -width:
        out.append(_box(other, lo, hi, width, b_own - near))
    return out


def _entry(other: MovingObstacle, inner: Polygon, back: float) -> float:
    """``back``, or where the other's track enters ``inner`` if that lies ahead of ``back``."""
    f = np.array([np.cos(other.heading), np.sin(other.heading)])
    line = shapely.LineString([other.position + back * f, other.position + (back + 4 * FAR) * f])
    part = line.intersection(inner)
    if part.is_empty:
        return back
    a = [_along(other, q)[0] for g in getattr(part, "geoms", [part]) for q in g.coords]
    return max(back, min(a))


def encounter_zones(encounters: list[Encounter], others: list[MovingObstacle],
                    own_position: FloatArray, own_heading: float, settings: ColregSettings, *,
                    sweep: float, gap: float, area: Polygon | None = None,
                    passage: float = 2.5) -> list[Polygon]:  # fmt: skip
    """Return the obstacle polygons that encode the encounters in the landscape.

    Parameters
    ----------
    encounters : list of Encounter
        :func:`~autovoyage.colregs.situation.assess` of ``others``, in the same order.
    others : list of MovingObstacle
        The other vessels now.
    own_position : array_like, shape (2,)
        Own ship (north, east) [m], NED.
    own_heading : float
        Own heading [rad].
    settings : ColregSettings
        Safety distance and margin.
    sweep : float
        How long ahead each hull zone sweeps the other's outline [s].
    gap : float
        How far short of the own ship the head-on and overtaken zones stop [m]: more than a
        cell along the leg, so the own ship has cells to move to.
    area : shapely.Polygon, optional
        The local planner's operation area [m, NED]. The way astern of a vessel still
        outside it lies outside the landscape, where activity cannot flow: a long zone then
        starts ``passage`` inside the area's edge instead of at the vessel's stern, so the
        landscape keeps the way round astern open (the hull zone still closes it while the
        vessel is near).
    passage : float, optional
        Width of that opening [m].

    Returns
    -------
    list of shapely.Polygon
        Zones [m, NED] (the module docstring).

    Examples
    --------
    A vessel crossing from starboard: its track ahead is closed across the own ship's
    track, so the own ship's straight course is blocked and the way astern of it is open.

    >>> from autovoyage.colregs.situation import EncounterMemory, assess
    >>> other = MovingObstacle([20, 20], -np.pi / 2, 0.1)
    >>> enc, _ = assess([0, 0], 0.0, [0.1, 0], [other], EncounterMemory(), ColregSettings())
    >>> zones = shapely.union_all(encounter_zones(enc, [other], [0, 0], 0.0, ColregSettings(),
    ...                                           sweep=50.0, gap=6.0))
    >>> enc[0].situation, zones.contains(shapely.Point(20, 0)), zones.contains(shapely.Point(20, 25))
    ('crossing-give-way', True, False)
    """
    result: list[Polygon] = []
    ds, m = settings.safety_distance, settings.margin
    inner = area.buffer(-passage) if area is not None else None
    reach = [own_extent(enc.course) for enc in encounters]  # (e_along, e_across) each
    lanes = []  # each vessel's escape lane, None where the own ship is not in its way
    for enc, other, (e_along, e_across) in zip(encounters, others, reach, strict=True):
        lanes.append(None if enc.situation == "overtaken" or not settings.enabled else
                     _escape_lane(enc, other, own_position, settings, sweep=sweep, gap=gap,
                                  width=_track_width(other, e_across, settings),
                                  e_along=e_along))  # fmt: skip
    # in some vessel's way already (rules 2(b), 17(b)): the danger overrides the rules, so
    # no vessel's rule zones wall off the way out; the hull zones stay
    danger = any(lane is not None for lane in lanes)
    for enc, other, lane, (e_along, e_across) in zip(encounters, others, lanes, reach,
                                                     strict=True):  # fmt: skip
        out: list[Polygon] = []  # this vessel's zones
        half_l = other.size[0] / 2
        width = _track_width(other, e_across, settings)
        back = -half_l - e_along - ds - m
        out.append(other.footprint())  # the thesis' inflated footprint
        if settings.enabled:
            # only the hull zones, less the lane, while in danger; a vessel that does not
            # move is an obstacle, its hull zone only
            _rule_zones(out, replace(enc, act=False) if danger or other.speed <= STILL
                        else enc, other,
                        own_position, own_heading, settings, sweep=sweep, gap=gap,
                        inner=inner, back=back, width=width, e_along=e_along,
                        e_across=e_across)  # fmt: skip
            if lane is not None:
                # its track stays closed but for the lane: the way out of its way is
                # sideways, not on along its track towards it, nor across it, nor (backing
                # away along the track of a vessel that comes) away from it
                a_own, _ = _along(other, own_position)
                out.append(_box(other, back, a_own + FAR, width, width))
                out = [z.difference(lane) for z in out]
        result += out
    return [z for z in result if z.is_valid and not z.is_empty]


def in_the_way(encounters: list[Encounter], others: list[MovingObstacle],
               own_position: FloatArray, settings: ColregSettings, *, sweep: float,
               gap: float, overtaken: bool = False, heading: float | None = None,
               sweeps: float | None = None) -> bool:  # fmt: skip
    """Return whether an own ship holding here would be run down: holding is no safe action.

    By default (the escape lane's test, the case in which :func:`encounter_zones` cuts the
    lane): True when some moving vessel other than one overtaking the own ship (which the
    own ship answers by stepping aside anyway) would bring its outline within the safety
    distance of an own ship that stays where it is within ``LANE_SWEEPS sweep`` seconds. A
    voyage should then take the best climbing neighbour instead of holding
    (:meth:`~autovoyage.planning.binn.LocalPlanner.set_moving_obstacles` ``hold=False``).
    With ``overtaken``, ``heading`` and ``sweeps`` it answers where the own ship may stop
    at all (a voyage's ``safe_wait``).

    Parameters
    ----------
    encounters : list of Encounter
        :func:`~autovoyage.colregs.situation.assess` of ``others``, in the same order.
    others : list of MovingObstacle
        The other vessels now.
    own_position : array_like, shape (2,)
        Own ship (north, east) [m], NED.
    settings : ColregSettings
        Safety distance and margin.
    sweep, gap : float
        As for :func:`encounter_zones` [s], [m].
    overtaken : bool, optional
        Count a vessel that overtakes the own ship as well (one coming up from astern runs
        down an own ship that holds in its way as surely).
    heading : float, optional
        Own heading at ``own_position`` [rad], which sets how far the own hull reaches
        across a vessel's track (after a side step the own ship lies across its leg);
        default: the one each encounter was assessed at.
    sweeps : float, optional
        Reach ahead of a vessel at least the own ship's run in this many sweeps
        (:data:`HOLD_SWEEPS` for where to stop: a hold lasts until the way opens, and a
        slow vessel comes as surely, only later); default: the vessel's run in
        :data:`LANE_SWEEPS` sweeps only.

    Returns
    -------
    bool

    Examples
    --------
    >>> from autovoyage.colregs.situation import EncounterMemory, assess
    >>> other = MovingObstacle([8, 0], np.pi, 0.1)  # 8 m dead ahead, coming at the own ship
    >>> enc, _ = assess([0, 0], 0.0, [0.1, 0], [other], EncounterMemory(), ColregSettings())
    >>> in_the_way(enc, [other], [0, 0], ColregSettings(), sweep=50.0, gap=6.0)
    True
    >>> in_the_way(enc, [other], [0, 5], ColregSettings(), sweep=50.0, gap=6.0)  # 5 m aside
    False
    """
    if not settings.enabled:
        return False
    for enc, other in zip(encounters, others, strict=True):
        if enc.situation == "overtaken" and not overtaken:
            continue
        e_along, e_across = own_extent(enc.course if heading is None
                                       else other.heading - heading)  # fmt: skip
        if _escape_lane(enc, other, own_position, settings, sweep=sweep, gap=gap,
                        width=_track_width(other, e_across, settings), e_along=e_along,
                        sweeps=sweeps) is not None:  # fmt: skip
            return True
    return False


def _track_width(other: MovingObstacle, e_across: float, settings: ColregSettings) -> float:
    """Half width of a vessel's track zone [m]: its half beam, the own reach across it
    (:func:`own_extent`), the safety distance and the margin."""
    return other.size[1] / 2 + e_across + settings.safety_distance + settings.margin


def _lane_reach(other: MovingObstacle, sweep: float, gap: float,
                sweeps: float | None) -> float:  # fmt: skip
    """How far ahead of it a vessel threatens an own ship that holds [m]: its run in
    ``LANE_SWEEPS`` sweeps, at least the own run in ``sweeps`` sweeps (``gap`` less 1 m a
    sweep, a cell and the decision radius) when given."""
    run = LANE_SWEEPS * other.speed * sweep
    return run if sweeps is None else max(run, sweeps * (gap - 1.0))


def _escape_lane(enc: Encounter, other: MovingObstacle, own_position: FloatArray,
                 settings: ColregSettings, *, sweep: float, gap: float, width: float,
                 e_along: float, sweeps: float | None = None) -> Polygon | None:  # fmt: skip
    """The lane out of the way of a vessel that would run down an own ship holding here.

    The own cell is never an obstacle neuron, so the own ship can stand inside a zone; when
    it then holds (a speed change) where the other vessel's outline will pass within the
    safety distance (within its run in ``LANE_SWEEPS`` sweeps, or the reach that
    ``sweeps`` sets, :func:`in_the_way`), holding is no longer a safe action.
    The lane is a band across the other's track at the own ship (``gap / 2 + 1`` m either
    way along it, never nearer its bow than the hull zone's front), from ``LANE_INNER``
    short of the own ship out to the near side of the track and past every zone of that
    vessel. :func:`encounter_zones` cuts it out of this vessel's zones and leaves out every
    vessel's rule zones meanwhile (rules 2(b) and 17(b): the own ship is in its way
    already), but this vessel's track stays closed outside the lane, so the landscape's way
    leads sideways out of its path, not on along it. The side is the one the own ship is
    on: the lane never crosses the track ahead of the vessel (an own ship within ``TIE`` of
    a head-on vessel's track line, on neither side, escapes to starboard, rule 14). None
    when a stationary own ship is in no such danger (a vessel that does not move threatens
    nobody).
    """
    if other.speed <= STILL:
        return None
    a_own, b_own = _along(other, own_position)
    half_l = other.size[0] / 2
    ds = settings.safety_distance
    front = half_l + _lane_reach(other, sweep, gap, sweeps) + e_along + ds
    bow = half_l + e_along + ds + settings.margin
    if not (abs(b_own) < width and bow < a_own < front):
        return None
    side = 1.0 if b_own > 0 else -1.0
    if enc.situation == "head-on" and abs(b_own) < TIE:
        side = -1.0  # on its track: out to the own starboard, port to port (rule 14)
    half = gap / 2 + 1.0
    lo, hi = max(a_own - half, bow), a_own + half
    inner, outer = b_own - side * LANE_INNER, side * (width + SIDE + 2.0)
    return _box(other, lo, hi, -min(inner, outer), max(inner, outer))


def _rule_zones(out: list[Polygon], enc: Encounter, other: MovingObstacle,
                own_position: FloatArray, own_heading: float, settings: ColregSettings, *,
                sweep: float, gap: float, inner: Polygon | None, back: float, width: float,
                e_along: float, e_across: float) -> None:  # fmt: skip
    """Append the hull zone and the rule's zones of one vessel to ``out`` (module doc)."""
    ds, m = settings.safety_distance, settings.margin
    half_l = other.size[0] / 2
    # a vessel closing from astern is not swept ahead: the sweep would cover the own
    # ship, which it has not reached yet, and leave it no cell to move to
    reach = 0.0 if enc.risk and enc.situation == "overtaken" else other.speed * sweep
    out.append(_box(other, back, half_l + reach + e_along + ds + m, width, width))
    if not enc.act:
        return
    a_own, b_own = _along(other, own_position)
    front = half_l + reach
    back_long = back if inner is None else _entry(other, inner, back)
    step, near = gap / 2, 0.5 + e_across
    if enc.situation == "crossing-give-way":
        a_x = _crossing(other, own_position, own_heading)
        if a_x > 0:
            out += _corridor(other, back_long, max(a_x + FAR, front), width, own_position,
                             step, near, 0)  # fmt: skip
    elif enc.situation == "head-on":
        cross_from = half_l + _lane_reach(other, sweep, gap, None) + e_along + ds + m + width
        if b_own > width + near and a_own - 1.5 * step > cross_from:
            # the own ship on its starboard side, still far ahead of it: the turn to
            # starboard crosses its track, well ahead of it (from ``cross_from`` on)
            out.append(_box(other, back, cross_from, width, width))
            out.append(_box(other, a_own + step, a_own + FAR, width, width))
            end = max(a_own - 1.5 * step, front)
        else:
            # its whole track ahead, the own ship's way out only to its starboard (the
            # other's port side)
            out += _corridor(other, back, max(a_own + FAR, front), width, own_position,
                             step, near, -1)  # fmt: skip
            end = max(a_own - step, front)
        out.append(_box(other, back, end, -width, width + SIDE))  # its starboard side
    elif enc.situation == "overtaking":
        out.append(_box(other, back, front + 2 * width + 4.0, width, width))
    elif enc.situation == "overtaken":
        # its track ahead, but for the own ship's beam line (``step`` either way), so
        # that the own ship can only step out of its way sideways
        # (ahead of the own ship only so far: a track that crosses the leg at a fine
        # angle would otherwise wall the own ship off from its target)
        # (the way out is to its starboard side, which for a vessel from astern is the
        # own starboard: never a turn to port towards a vessel crossing from port)
        out += _corridor(other, back, a_own + gap + 2 * width, width, own_position, step,
                         near, 1 if abs(enc.course) < np.pi / 2 else 0)  # fmt: skip
    elif enc.situation == "crossing-stand-on":
        a_x = _crossing(other, own_position, own_heading)
        out += _corridor(other, back_long, max(a_x, 0.0) + FAR, width, own_position, step,
                         near, 0)  # fmt: skip
        if enc.bearing >= 0:
            return  # it is past, on the starboard side now: rule 17(c) no longer binds
        g = np.array([np.cos(own_heading), np.sin(own_heading)])
        port = np.array([g[1], -g[0]])
        p = np.asarray(own_position, float)
        lo = 0.5  # the own lane stays open; the water to port of it closes
        out.append(Polygon([p + lo * port, p + lo * port + FAR * g,
                            p + (lo + SIDE) * port + FAR * g, p + (lo + SIDE) * port]))
