"""Hull-aware next-neuron choice: the best-scored neighbour the hull can reach is taken."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import box

from autovoyage import InputError, NoPathError
from autovoyage.pathgen import StepwisePath, hull_clearance
from autovoyage.planning.binn import LocalPlanner, MovingObstacle

CLEARANCE = 0.2  # [m] asked of the swept hull
# 1 m x 1 m cells, smaller than the 2.6 m hull: a diagonal step turns the hull by 45 degrees
# and swings its stern a cell sideways.
LEG = {"p_k": [0.0, 0.0], "p_next": [20.0, 0.0], "cell": (1.0, 1.0), "width": 10,
       "extension": 4}  # fmt: skip
HERE = (2, 6)  # the vessel's cell: north 2.5, east 2.5, sailing north; the target is west
# A buoy in cell (1, 5), astern and to starboard of the vessel: no neighbour of HERE, so the
# BINN does not see it in any move, but the stern swings into it on a turn to port.
BUOY = box(1.05, 3.05, 1.95, 3.95)


def _planner(obstacles=(BUOY,)):
    return LocalPlanner(LEG["p_k"], LEG["p_next"], cell=LEG["cell"], width=LEG["width"],
                        extension=LEG["extension"], obstacles=obstacles)  # fmt: skip


def _path_to(lp, cell):
    """The path so far: one cell straight north into ``cell``."""
    pos = lp.grid.centre(*cell)
    path = StepwisePath(pos - [1.0, 0.0], heading=0.0)
    path.extend(pos)
    return pos, path


def _hull_clear(path, obstacles):
    return lambda q: hull_clearance(path.preview(q), obstacles) >= CLEARANCE


def _ranking(lp, pos, heading):
    """The candidates in the planner's order, read through an ``accept`` that refuses all."""
    seen = []
    with pytest.raises(NoPathError):
        lp.decide(pos, heading, accept=lambda q: seen.append(lp.grid.cell_of(q)) or False)
    return seen


def test_best_neighbour_that_swings_the_hull_into_an_obstacle_is_passed_over():
    lp = _planner()
    pos, path = _path_to(lp, HERE)
    best, second = _ranking(lp, pos, 0.0)[:2]
    assert best == (3, 7) and second == (2, 7)  # diagonal to port, then straight on
    assert hull_clearance(path.preview(lp.grid.centre(*best)), [BUOY]) == 0.0  # the stern hits
    assert hull_clearance(path.preview(lp.grid.centre(*second)), [BUOY]) > CLEARANCE

    blind = lp.decide(pos, 0.0)
    assert (blind.status, blind.cell, blind.rejected) == ("move", best, 0)
    aware = lp.decide(pos, 0.0, accept=_hull_clear(path, [BUOY]))
    assert (aware.status, aware.cell, aware.rejected) == ("move", second, 1)
    np.testing.assert_allclose(aware.waypoint, lp.grid.centre(*second))


def test_no_accepted_neighbour_with_only_static_obstacles_is_no_path():
    lp = _planner()
    pos, _ = _path_to(lp, HERE)
    n = len(_ranking(lp, pos, 0.0))
    with pytest.raises(NoPathError, match=rf"the hull cannot pass .* all {n} candidate"):
        lp.decide(pos, 0.0, accept=lambda q: False)


def test_no_accepted_neighbour_waits_while_something_moves():
    lp = _planner()
    pos, _ = _path_to(lp, HERE)
    far = MovingObstacle([18.0, -3.0], np.pi, 0.1)  # in the area, nowhere near the vessel
    lp.set_moving_obstacles([far], pos, 0.0)
    seen = []
    dec = lp.decide(pos, 0.0, accept=lambda q: seen.append(q) or False)
    assert dec.status == "wait" and dec.rejected == len(seen) > 0
    np.testing.assert_allclose(dec.waypoint, pos)


def test_the_target_is_judged_as_p_next_and_must_pass_too():
    lp = _planner(obstacles=())
    ti, tj = lp.target_cell
    pos = lp.grid.centre(ti + 1, tj - 1)  # diagonally before the target
    asked = []
    dec = lp.decide(pos, 0.0, accept=lambda q: asked.append(q) or True)
    assert (dec.status, dec.cell) == ("reached", lp.target_cell)
    np.testing.assert_allclose(asked[0], lp.grid.p_next)  # p_k+1, not the target cell's centre
    # refused: the next-best neighbour instead, which is a plain move
    dec = lp.decide(pos, 0.0, accept=lambda q: not np.allclose(q, lp.grid.p_next))
    assert dec.status == "move" and dec.rejected == 1
    # inside the target cell, p_k+1 is the only candidate
    inside = lp.grid.centre(ti, tj)
    assert lp.decide(inside, 0.0, accept=lambda q: True).status == "reached"
    with pytest.raises(NoPathError, match=r"the hull cannot pass .* all 1 candidate"):
        lp.decide(inside, 0.0, accept=lambda q: False)


def test_a_candidate_the_path_cannot_reach_is_rejected_not_raised():
    lp = _planner(obstacles=())
    pos = lp.grid.centre(*HERE)
    first = _ranking(lp, pos, 0.0)[0]

    def accept(q):
        if lp.grid.cell_of(q) == first:
            raise InputError("the segment to waypoint 3 reverses direction")
        return True

    dec = lp.decide(pos, 0.0, accept=accept)
    assert dec.cell != first and dec.rejected == 1


@given(i=st.integers(0, 9), j=st.integers(0, 27), heading=st.floats(-np.pi, np.pi))
def test_accepting_everything_is_the_plain_choice(i, j, heading):
    lp = _planner()
    if lp.obstacle[i, j]:
        return
    pos = lp.grid.centre(i, j)
    try:
        plain = lp.decide(pos, heading)
    except NoPathError:
        with pytest.raises(NoPathError):
            lp.decide(pos, heading, accept=lambda q: True)
        return
    aware = lp.decide(pos, heading, accept=lambda q: True)
    assert (aware.status, aware.cell, aware.rejected) == (plain.status, plain.cell, 0)
    np.testing.assert_array_equal(aware.waypoint, plain.waypoint)
