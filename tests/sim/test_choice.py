"""The voyage's choice of local waypoint: the BINN's ranking, judged by the path it makes."""

import numpy as np
import pytest
from shapely.geometry import box

from autovoyage.errors import NoPathError
from autovoyage.pathgen import StepwisePath, hull_clearance
from autovoyage.pathgen.speed_profile import SpeedLimits
from autovoyage.planning.binn import LocalPlanner
from autovoyage.sim.choice import TIERS, ChoiceRules, choose_waypoint, leg_end


def _planner(obstacles=()):
    return LocalPlanner(np.array([0.0, 0.0]), np.array([12.0, 0.0]), cell=(2.0, 1.0), width=6.0,
                        extension=2.0, obstacles=tuple(obstacles))  # fmt: skip


def test_in_open_water_the_choice_is_the_binns_own():
    local = _planner()
    path = StepwisePath([0.0, 0.0], limits=SpeedLimits.for_vessel(0.1), heading=0.0)
    dec, tier = choose_waypoint(local, path, np.zeros(2), 0.0, None, ChoiceRules())
    plain = _planner().decide(np.zeros(2), 0.0)
    assert tier == 0 and dec.rejected == 0
    np.testing.assert_array_equal(dec.waypoint, plain.waypoint)


def test_a_waypoint_whose_swept_hull_is_too_close_is_not_taken_at_full_clearance():
    # An obstacle beside the straight course, 0.2 m from the swept hull: with a 0.3 m rule
    # the straight cell is refused, and whatever is taken keeps the clearance of its tier.
    obstacle = box(1.0, 0.42, 3.0, 2.0)  # the hull's half beam is 0.222 m
    local = _planner([obstacle.buffer(0.222)])
    path = StepwisePath([0.0, 0.0], heading=0.0)
    rules = ChoiceRules(hull_clearance=0.3)
    dec, tier = choose_waypoint(local, path, np.zeros(2), 0.0, obstacle, rules)
    seg = path.preview(dec.waypoint)
    share = TIERS[tier][1]
    assert hull_clearance(seg, obstacle) >= share * rules.hull_clearance
    straight = _planner([obstacle.buffer(0.222)]).decide(np.zeros(2), 0.0)
    if hull_clearance(path.preview(straight.waypoint), obstacle) < rules.hull_clearance:
        assert dec.rejected >= 1 or tier > 0


def test_a_leg_ends_at_the_path_end_when_its_waypoint_lies_just_behind():
    # The last cell centre before the target cell lies past p_k+1: going back to p_k+1 and
    # on along the next leg would be a double reversal, so the leg ends where the path does.
    path = StepwisePath([0.0, 0.0], heading=0.0)
    path.extend([4.0, 0.0])
    behind, ahead, far = np.array([3.0, 0.3]), np.array([5.0, 0.3]), np.array([-2.0, 0.0])
    np.testing.assert_array_equal(leg_end(path, behind, within=4.0), path.waypoints[-1])
    np.testing.assert_array_equal(leg_end(path, ahead, within=4.0), ahead)
    np.testing.assert_array_equal(leg_end(path, far, within=4.0), far)  # not within a cell


def test_relaxed_tiers_take_the_least_hard_turn_not_the_binns_favourite():
    # With no candidate inside the slack rule, the tier that drops it takes the candidate
    # whose speed plan breaks the limits least.
    local = _planner()
    path = StepwisePath([0.0, 0.0], limits=SpeedLimits.for_vessel(0.1), heading=0.0)
    strict = ChoiceRules(hull_clearance=0.3, max_slack=-1.0)  # nothing passes tier 0
    dec, tier = choose_waypoint(local, path, np.zeros(2), 0.0, None, strict)
    assert tier == 1
    seen = []
    with pytest.raises(NoPathError):  # refusing every candidate lists them all
        _planner().decide(np.zeros(2), 0.0, accept=lambda q: seen.append(q) is None and False)
    assert len(seen) >= 2
    slacks = [path.preview(q).slack for q in seen]
    assert path.preview(dec.waypoint).slack == min(slacks)
