"""A hold instead of a side step (rule 8(e)): LocalPlanner ``step_aside``, Encounter.needs_turn.

A side step turns the path 90 degrees and back (its heading follows the tangent), so where
holding is safe and only a vessel's zones close the column ahead, the own ship waits for them
to move on; it steps aside where waiting opens nothing (static obstacles, a moored vessel),
where holding is unsafe, and where the rule asks for a turn.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from autovoyage.colregs.situation import OVERTAKING_COURSE, Encounter
from autovoyage.errors import InputError
from autovoyage.planning.binn import LocalPlanner, MovingObstacle

FAR_AWAY = [MovingObstacle([500.0, 500.0], 0.0, 0.1)]  # the zones below stand for it
CELL = (4.0, 1.0)


def _planner(obstacles=()):
    return LocalPlanner([0, 0], [40, 0], cell=CELL, width=20.0, extension=5.0,
                        decision_steps=60, obstacles=obstacles)  # fmt: skip


def _wall_ahead(x, y):
    """A block closing the three cells of the column ahead of the cell centred at (x, y)."""
    return box(x + CELL[0] / 2 + 0.1, y - 1.4, x + 1.5 * CELL[0] - 0.1, y + 1.4)


cells = st.tuples(st.integers(2, 6), st.integers(-4, 4))  # a cell centre: 4 i, j + 0.5


@settings(max_examples=20, deadline=None)
@given(cells)
def test_where_holding_is_safe_a_vessel_s_zone_ahead_is_waited_for_not_stepped_round(ij):
    """A zone closes the column ahead and the cells beside are open: with ``step_aside``
    False the own ship holds; allowed to step aside, or where holding is not safe, or where
    it may not hold at all, it takes the side step (the same column)."""
    pos = np.array([4.0 * ij[0], ij[1] + 0.5])
    zone = _wall_ahead(*pos)
    lp = _planner()
    here = lp.grid.cell_of(pos)
    lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=[zone], step_aside=False,
                            safe_wait=lambda p: True)  # fmt: skip
    assert lp.decide(pos, 0.0).status == "wait"
    for kw in ({"step_aside": True, "safe_wait": lambda p: True},  # a rule asks for the turn
               {"step_aside": False, "safe_wait": lambda p: False},  # holding here is unsafe
               {"step_aside": False, "hold": False,  # a vessel would run it down
                "safe_wait": lambda p: True}):
        lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=[zone], **kw)
        dec = lp.decide(pos, 0.0)
        assert dec.status == "move", kw
        assert dec.cell[1] == here[1] and dec.cell[0] != here[0], kw  # a side step


@settings(max_examples=20, deadline=None)
@given(cells)
def test_where_waiting_opens_nothing_the_own_ship_steps_aside(ij):
    """The column ahead closed by a static obstacle, or by the zone of a vessel that does not
    move (``still``), whole or but for a cell the corner rule bars: no hold would open it, so
    the side step is taken though ``step_aside`` is False; a moving zone elsewhere keeps the
    vessel rules in play."""
    pos = np.array([4.0 * ij[0], ij[1] + 0.5])
    wall = _wall_ahead(*pos)
    # two of the three cells ahead: the third is open, but the corner rule bars the
    # diagonal into it, and waiting opens nothing either
    part = box(wall.bounds[0], pos[1] - 0.4, wall.bounds[2], pos[1] + 1.4)
    elsewhere = box(36.0, 8.0, 38.0, 9.0)  # a moving vessel's zone, off the own way
    for lp, zones, still in ((_planner((wall,)), [elsewhere], None),
                             (_planner(), [elsewhere], [wall]),
                             (_planner(), [elsewhere], [part])):  # fmt: skip
        here = lp.grid.cell_of(pos)
        lp.set_moving_obstacles(FAR_AWAY, pos, 0.0, zones=zones, still=still,
                                step_aside=False, safe_wait=lambda p: True)  # fmt: skip
        dec = lp.decide(pos, 0.0)
        assert dec.status == "move"
        assert dec.cell[1] == here[1] and dec.cell[0] != here[0]


def test_still_zones_and_the_core_share_are_checked():
    """``still`` that is not a list of valid polygons (or comes without ``zones``), and a
    ``core`` share outside (0, 1], are refused, naming the argument."""
    bowtie = Polygon([(0, 0), (1, 1), (1, 0), (0, 1)])  # self-intersecting
    for still in ("zone", [(0.0, 0.0)], [bowtie], [box(0, 0, 1, 1).exterior]):
        with pytest.raises(InputError, match="`still`"):
            _planner().set_moving_obstacles(FAR_AWAY, [4.0, 0.5], 0.0, zones=[], still=still)
    with pytest.raises(InputError, match="`still`"):  # marked as zones are: with them only
        _planner().set_moving_obstacles(FAR_AWAY, [4.0, 0.5], 0.0, still=[box(0, 0, 1, 1)])
    for core in (0.0, 1e-300, 0.005, 1.5, True, "half"):
        with pytest.raises(InputError, match="`core`"):
            _planner().set_moving_obstacles(FAR_AWAY, [4.0, 0.5], 0.0, zones=[], core=core)


def _encounter(situation, course, act=True):
    return Encounter(0, situation, 0.0, course, 0.0, 0.0, 100.0, 0.0, True, act)


@given(st.sampled_from(["head-on", "crossing-give-way", "crossing-stand-on", "overtaking",
                        "overtaken"]), st.floats(-3 * np.pi, 3 * np.pi), st.booleans())
def test_a_turn_is_needed_head_on_and_to_overtake_on_about_the_own_course_only(sit, course, act):
    """Head-on (rule 14) and overtaking a vessel within 45 degrees of the own course (rule
    13) need a turn when the own ship acts; every other encounter a speed change answers,
    and an encounter it does not act on asks nothing."""
    wrapped = abs(np.angle(np.exp(1j * course)))
    expected = act and (sit == "head-on" or (sit == "overtaking" and wrapped < OVERTAKING_COURSE))
    assert _encounter(sit, course, act).needs_turn == expected
