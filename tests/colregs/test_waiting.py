"""Waiting for other vessels (rule 8): where the own ship holds, and that it never backs off.

The local planner holds when the moving zones cut it off from its target; given a
``safe_wait`` test it first closes in on the target through the free cells it can still
reach, and with another vessel about it takes no step back along the leg while it may hold.
"""

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import box

from autovoyage.colregs.situation import ColregSettings, EncounterMemory, assess
from autovoyage.colregs.zones import encounter_zones, in_the_way
from autovoyage.planning.binn import LocalPlanner, MovingObstacle
from autovoyage.planning.binn.planner import CORE, SLIVER

FAR_AWAY = [MovingObstacle([500.0, 500.0], 0.0, 0.1)]  # the zones below stand for it


def _planner():
    return LocalPlanner([0, 0], [40, 0], cell=(4.0, 1.0), width=20.0, extension=5.0,
                        decision_steps=60)  # fmt: skip


@settings(max_examples=15, deadline=None)
@given(st.floats(14.0, 30.0), st.floats(2.0, 6.0), st.floats(-0.4, 0.4))
def test_cut_off_the_own_ship_closes_in_on_the_band_then_holds(x0, depth, y0):
    """A band of moving zones across the whole area cuts the own ship off: with a safe_wait
    test it moves to a free cell nearer the target (never into the band) until the next cell
    is the band's, and holds there; without one, or where holding is unsafe, it holds at once."""
    band = box(x0, -30.0, x0 + depth, 30.0)
    lp = _planner()
    pos = np.array([0.0, y0])
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=[band])
    assert lp.decide(pos, 0.0).status == "wait"  # the thesis' hold
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=[band], safe_wait=lambda p: False)
    assert lp.decide(pos, 0.0).status == "wait"  # unsafe anywhere: no approach either
    for _ in range(12):
        lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=[band], safe_wait=lambda p: True)
        dec = lp.decide(pos, 0.0)
        if dec.status == "wait":
            break
        assert dec.status == "move"
        assert np.linalg.norm(dec.waypoint - [40, 0]) < np.linalg.norm(pos - [40, 0])
        assert not lp.obstacle[dec.cell]
        # (a cell that the band reaches into by a sliver of its middle half at most is
        # open: planner.CORE)
        assert lp.grid.cell_boxes(CORE)[dec.cell].intersection(band).area <= SLIVER * CORE * 4.0
        pos = dec.waypoint
    else:
        raise AssertionError("the approach did not stop at the band")
    # it holds in the last free column before the band
    assert pos[0] < x0 and pos[0] + 4.0 > x0 - 4.0


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(4.0, 36.0), st.floats(-8.0, 8.0), st.floats(1.0, 6.0),
                          st.floats(1.0, 6.0)), min_size=1, max_size=4),
       st.floats(2.0, 30.0), st.floats(-6.0, 6.0), st.floats(-np.pi / 2, np.pi / 2))
def test_with_vessels_about_no_step_takes_the_own_ship_back_along_the_leg(rects, x, y, hdg):
    """Random moving zones, a random own position and heading: while it may hold, every
    move keeps the own ship's column or brings it nearer the target's (a side step and back
    is a turn back too); when it may not hold (a vessel would run it down) any way is open."""
    zones = [box(cx - a / 2, cy - b / 2, cx + a / 2, cy + b / 2) for cx, cy, a, b in rects]
    lp = _planner()
    pos = np.array([x, y])
    lp.set_moving_obstacles(FAR_AWAY, pos, hdg, zones=zones)
    dec = lp.decide(pos, hdg)
    here = lp.grid.cell_of(pos)
    if dec.status == "move":
        j_t = lp.target_cell[1]
        assert abs(dec.cell[1] - j_t) <= abs(here[1] - j_t)


def test_on_a_head_on_vessel_s_track_the_escape_lane_leads_to_starboard():
    """An own ship exactly on the track of a head-on vessel, within its two sweeps: the lane
    out of its way opens to the own starboard (rule 14), whichever way rounding tips it."""
    s = ColregSettings()
    for h in np.linspace(-np.pi, np.pi, 13):
        f = np.array([np.cos(h), np.sin(h)])
        other = MovingObstacle(8.0 * f, h + np.pi, 0.1)  # 8 m ahead, coming at the own ship
        enc, _ = assess([0, 0], h, 0.1 * f, [other], EncounterMemory(), s)
        assert enc[0].situation == "head-on"
        assert in_the_way(enc, [other], [0, 0], s, sweep=50.0, gap=6.0)
        z = shapely.union_all(encounter_zones(enc, [other], [0, 0], h, s, sweep=50.0, gap=6.0))
        stbd = np.array([-f[1], f[0]])
        assert not z.contains(shapely.Point(3.5 * stbd))  # open: to starboard, port to port
        assert z.contains(shapely.Point(-1.5 * stbd))  # its track's far side stays closed


@settings(max_examples=12, deadline=None)
@given(st.floats(1.5, 4.5), st.floats(6.0, 18.0), st.floats(-0.5, 0.5))
def test_a_boxed_in_target_is_gone_round_to_wait_beside_it(half, length, y0):
    """Moving zones cover p_k+1 (a vessel's track through the goal): the own ship does not
    hold where it is but goes round, through free cells only, to wait beside the zones
    nearer the target, then holds there."""
    zone = box(40.0 - length, -half, 46.0, half)  # over the goal and beyond it
    lp = _planner()
    pos, hdg = np.array([4.0, y0]), 0.0
    start = np.linalg.norm(pos - [40, 0])
    for _ in range(30):
        lp.set_moving_obstacles(FAR_AWAY, pos, hdg, zones=[zone], safe_wait=lambda p: True)
        dec = lp.decide(pos, hdg)
        if dec.status == "wait":
            break
        assert dec.status == "move" and not lp.obstacle[dec.cell]
        assert lp.grid.cell_boxes()[dec.cell].intersection(zone).area <= SLIVER * 4.0
        d = dec.waypoint - pos
        hdg, pos = float(np.arctan2(d[1], d[0])), dec.waypoint
    else:
        raise AssertionError("the own ship did not settle beside the zones")
    assert np.linalg.norm(pos - [40, 0]) < min(start, half + length + 4.0)
    assert shapely.Point(pos).distance(zone) <= 4.0  # beside the zones, one cell off


@settings(max_examples=25, deadline=None)
@given(st.floats(6.0, 30.0), st.floats(-2.0, 2.0), st.floats(-0.3, 0.3), st.floats(0.2, 0.8))
def test_a_crosser_that_has_crossed_ahead_and_is_caught_up_is_overtaken(ahead, off, dh, k):
    """A vessel latched as crossing that now lies ahead on about the own course, slower, so
    that the own ship comes up from more than 22.5 deg abaft its beam: the crossing is over,
    it is an overtaking (rule 13); one still crossing keeps its latched situation."""
    s = ColregSettings()
    mem = EncounterMemory({0: ("crossing-stand-on", True)})
    other = MovingObstacle([ahead, off], dh, 0.1 * k)
    enc, mem2 = assess([0, 0], 0.0, [0.1, 0], [other], mem, s)
    assert enc[0].situation == "overtaking" and mem2.latched[0][0] == "overtaking"
    crossing = MovingObstacle([ahead, -ahead], np.pi / 2, 0.1)  # from port, across the bow
    enc, _ = assess([0, 0], 0.0, [0.1, 0], [crossing], mem, s)
    assert enc[0].situation == "crossing-stand-on"


@settings(max_examples=25, deadline=None)
@given(st.floats(-np.pi, np.pi), st.floats(6.0, 9.0), st.floats(-1.0, 1.0), st.floats(0.1, 0.15))
def test_in_a_head_on_vessel_s_way_the_lane_leads_aside_not_back_along_its_track(h, d, b, v):
    """A head-on vessel that would run down an own ship holding: the lane opens beside the
    own ship, but its track farther on (behind the own ship, where it is going) stays
    closed: backing away along it is no way out of its way."""
    s = ColregSettings()
    f = np.array([np.cos(h), np.sin(h)])
    stbd = np.array([-f[1], f[0]])
    own = b * stbd
    other = MovingObstacle(d * f, h + np.pi, v)  # ahead, coming at the own ship
    enc, _ = assess(own, h, 0.1 * f, [other], EncounterMemory(), s)
    assert enc[0].situation == "head-on"
    assert in_the_way(enc, [other], own, s, sweep=50.0, gap=6.0)
    z = shapely.union_all(encounter_zones(enc, [other], own, h, s, sweep=50.0, gap=6.0))
    side = 1.0 if b > -0.05 else -1.0  # the near side (on the track: starboard, rule 14)
    assert not z.contains(shapely.Point(own + side * 3.5 * stbd))  # aside: open
    for back in (6.0, 10.0):
        assert z.contains(shapely.Point(own - back * f))  # back along its track: closed


@settings(max_examples=15, deadline=None)
@given(st.floats(22.5, 24.9), st.floats(-0.9, -0.1), st.floats(1.1, 1.9), st.floats(17.0, 19.0))
def test_where_holding_is_unsafe_and_only_a_turn_back_is_open_the_own_ship_takes_it(
        wall, port, stbd, safe_x):  # fmt: skip
    """Boxed in by a vessel's zones (ahead, to port, to starboard), in its way: holding
    would let it run the own ship down (``hold=False``), and the only open cells lie astern,
    turns back the ranking leaves out while vessels move. The own ship does not hold but
    turns back to a cell where holding is safe. Allowed to hold (the vessel farther off),
    it still makes for that cell while there is time; with no cell near where holding is
    safe, it holds."""
    zones = [box(wall, -30.0, 50.0, 30.0), box(-10.0, -30.0, wall, port),
             box(18.2, stbd, wall, 30.0)]  # fmt: skip
    lp = _planner()
    pos = np.array([20.0, 0.5])

    def safe(p):
        return p[0] < safe_x  # astern is out of its way

    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=zones, hold=False, safe_wait=safe)
    dec = lp.decide(pos, 0.0)
    assert dec.status == "move" and safe(dec.waypoint) and not lp.obstacle[dec.cell]
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=zones, safe_wait=safe)
    dec = lp.decide(pos, 0.0)
    assert dec.status == "move" and safe(dec.waypoint)
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=zones, safe_wait=lambda p: p[0] < -30)
    assert lp.decide(pos, 0.0).status == "wait"


@settings(max_examples=15, deadline=None)
@given(st.floats(-0.4, 0.4), st.floats(0.1, 3.9))
def test_from_where_holding_is_safe_no_step_leads_to_where_it_is_not(y0, line):
    """Open water, a vessel about: where holding is safe the own ship takes no step to a
    cell where it is not (it would stand in the vessel's way once the next cell closes); it
    holds instead. Standing where holding is unsafe already, it sails on."""
    lp = _planner()
    pos = np.array([20.0, 0.5 + y0])
    zones = [box(30.0, 7.2, 34.0, 8.8)]  # the vessel's zone, well off the own way
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=zones, safe_wait=lambda p: True)
    free = lp.decide(pos, 0.0)
    assert free.status == "move" and free.waypoint[0] > 22.0  # on towards the target
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=zones, safe_wait=lambda p: p[0] < 20 + line)
    dec = lp.decide(pos, 0.0)  # the cells 4 m on are unsafe: hold, or a side step at most
    assert dec.status == "wait" or (dec.status == "move" and dec.waypoint[0] < 20 + line)
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=zones, safe_wait=lambda p: p[0] > 20 + line)
    assert lp.decide(pos, 0.0).status == "move"


@settings(max_examples=15, deadline=None)
@given(st.floats(22.5, 24.9), st.floats(0.6, 3.4), st.sampled_from([-1.0, 1.0]))
def test_cut_off_where_holding_is_unsafe_the_own_ship_makes_for_where_it_is_safe(wall, off,
                                                                                 side):  # fmt: skip
    """Cut off by a band of zones ahead, standing where a hold would not be safe (a vessel
    would come within HOLD_SWEEPS): rather than hold there, the own ship moves, cell by
    cell, to the nearest open cell where holding is safe, and holds there."""
    band = box(wall, -30.0, wall + 3.0, 30.0)
    lp = _planner()
    pos, hdg = np.array([20.0, 0.5]), 0.0

    def safe(p):
        return side * (p[1] - 0.5) > off  # that far aside, out of its way

    for _ in range(8):
        lp.set_moving_obstacles(FAR_AWAY, pos, hdg, zones=[band], safe_wait=safe)
        dec = lp.decide(pos, hdg)
        if dec.status == "wait":
            break
        assert dec.status == "move" and side * (dec.waypoint[1] - pos[1]) > 0  # aside
        d = dec.waypoint - pos
        hdg, pos = float(np.arctan2(d[1], d[0])), dec.waypoint
    else:
        raise AssertionError("the own ship did not settle")
    assert safe(pos) and abs(pos[1] - 0.5) <= off + 1.0  # the nearest such cell


@settings(max_examples=15, deadline=None)
@given(st.floats(22.5, 24.9))
def test_out_of_a_vessel_s_way_a_cell_where_holding_is_safe_comes_first(wall):
    """The way out of a vessel's way when nothing climbs (``LocalPlanner._escape``): of the
    open cells beside the own ship, the one where holding is safe is taken, whichever side
    it is on, so safety and not the activity decides (for one of the two sides the activity
    alone would have chosen the other)."""
    lp = _planner()
    pos = np.array([20.0, 0.5])
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=[box(wall, -30.0, 50.0, 30.0)])
    here = lp.grid.cell_of(pos)
    for side in (-1.0, 1.0):
        def safe(p, side=side):
            return side * (p[1] - 0.5) > 0.5  # only beside, on that side
        lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=[box(wall, -30.0, 50.0, 30.0)],
                                hold=False, safe_wait=safe)  # fmt: skip
        cell = lp._escape(here, 0.0, None)
        assert cell is not None and safe(lp.grid.centre(*cell)) and not lp.obstacle[cell]


@settings(max_examples=15, deadline=None)
@given(st.floats(-0.45, 0.45), st.floats(0.2, 0.9))
def test_a_vessel_s_zone_over_the_goal_is_waited_for_a_moored_one_s_is_not(dy, size):
    """A moving vessel's zone over p_k+1 only (the target cell is never an obstacle
    neuron): the own ship beside it does not take p_k+1 (it holds or moves to another open
    cell), nor reports "no path"; the same zone of a moored vessel (``still``) does not bar
    the goal."""
    lp = _planner()
    i_t, j_t = lp.target_cell
    pos = lp.grid.centre(i_t, j_t - 1)  # the cell before the target's
    c = dy * size  # the zone's centre across: p_k+1 = (40, 0) well inside it
    zone = box(40.0 - size, c - size, 40.0 + size, c + size)
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=[zone], safe_wait=lambda p: True)
    dec = lp.decide(pos, 0.0)  # (before: "reached", p_k+1 inside the zone)
    assert dec.status in ("wait", "move") and not zone.intersects(shapely.Point(dec.waypoint))
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=[], still=[zone], safe_wait=lambda p: True)
    dec = lp.decide(pos, 0.0)
    assert dec.status == "reached" and np.allclose(dec.waypoint, [40.0, 0.0])
