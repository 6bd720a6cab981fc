"""BINN local planner: bounded activity, gradient kept far out, paths avoid obstacles."""

import json
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import box, shape

from autovoyage import InputError, NoPathError
from autovoyage.planning.binn import BINNParameters, LocalGrid, LocalPlanner, MovingObstacle
from autovoyage.planning.binn.dynamics import ShuntingNetwork
from autovoyage.planning.binn.obstacles import encounter


def _load(name):
    data = json.loads(Path(f"scenarios/{name}.geojson").read_text())
    obstacles = [shape(f["geometry"]) for f in data["features"]]
    return data["autovoyage"], obstacles


@given(seed=st.integers(0, 2**32 - 1), steps=st.integers(1, 300))
def test_activity_stays_within_minus_d_and_b(seed, steps):
    rng = np.random.default_rng(seed)
    net = ShuntingNetwork((12, 15), (1.0, 1.0))
    target = np.zeros((12, 15), bool)
    target[rng.integers(12), rng.integers(15)] = True
    obstacle = rng.uniform(size=(12, 15)) < 0.3
    net.set_inputs(target, obstacle)
    net.step(steps)
    x = net.activity()
    p = net.params
    assert np.all(x >= -p.D) and np.all(x <= p.B)
    assert np.all(x[obstacle] <= 0) and np.all(x[~obstacle] >= 0)


def test_log_activity_keeps_the_gradient_where_float64_underflows():
    # A long, narrow leg: 300 cells of 4 m along. Linear activity underflows float64 within
    # ~180 cells; the log-activity keeps a strictly increasing profile towards the target.
    net = ShuntingNetwork((5, 300), (4.0, 1.0))
    target = np.zeros((5, 300), bool)
    target[2, 299] = True
    net.set_inputs(target, np.zeros((5, 300), bool))
    net.step(420)
    row = net.log_activity()[2]
    assert np.all(np.isfinite(row)) and row[0] < -700  # far below float64's smallest number
    assert np.all(np.diff(row) > 0)
    assert np.exp(row[0]) == 0.0  # the linear activity there has underflowed


def test_step_size_above_the_stability_bound_is_refused():
    net = ShuntingNetwork((4, 4), (1.0, 1.0))
    with pytest.raises(InputError, match=r"above the explicit-Euler stability bound"):
        ShuntingNetwork((4, 4), (1.0, 1.0), BINNParameters(dt=1.01 * net.dt_stability))
    with pytest.raises(InputError, match=r"above the positivity bound"):
        ShuntingNetwork((4, 4), (1.0, 1.0), BINNParameters(dt=1.5 * net.dt_positivity))


def test_local_frame_y_axis_points_to_the_next_waypoint():
    grid = LocalGrid(np.array([10.0, 5.0]), np.array([10.0, 45.0]), cell=(4.0, 1.0), width=10)
    np.testing.assert_allclose(grid.e_y, [0.0, 1.0])
    np.testing.assert_allclose(grid.to_ned(grid.to_local([3.0, 7.0])), [3.0, 7.0])
    assert grid.shape == (10, 13)  # (40 + 2 * 5) / 4 along, 10 / 1 across
    assert grid.cell_of(grid.p_next) is not None


def _segments_clear(waypoints, obstacle):
    return not shapely.LineString(waypoints).intersects(obstacle)


def test_u_shape_target_is_reached_without_entering_an_obstacle_cell():
    spec, obstacles = _load("binn_u_shape")  # thesis Fig. 9.3: the target inside a U
    lp = LocalPlanner(spec["start"], spec["goal"], cell=tuple(spec["cell"]), width=spec["width"],
                      extension=spec["extension"], obstacles=obstacles)  # fmt: skip
    wp = lp.plan_static(spec["start"], spec["heading"])
    np.testing.assert_allclose(wp[-1], spec["goal"])
    cells = [lp.grid.cell_of(p) for p in wp[1:-1]]
    assert not any(lp.obstacle[c] for c in cells)
    assert _segments_clear(wp, obstacles[0])
    assert wp[:, 0].max() > 20.0  # it went round the closed end and came in from the open one


def test_maze_scenario_is_reached():
    spec, obstacles = _load("binn_maze")
    lp = LocalPlanner(spec["start"], spec["goal"], cell=tuple(spec["cell"]), width=spec["width"],
                      extension=spec["extension"], obstacles=obstacles)  # fmt: skip
    wp = lp.plan_static(spec["start"], spec["heading"])
    np.testing.assert_allclose(wp[-1], spec["goal"])
    walls = shapely.union_all(obstacles)
    assert _segments_clear(wp, walls)
    assert 25 <= len(wp) <= 80  # the thesis' maze needed about 39


def test_heading_weight_cannot_swamp_the_activity():
    # Activities differ by factors > 1 / (1 - lambda): the steeper neighbour always wins
    # even when it needs the largest turn.
    lp = LocalPlanner([0, 0], [40, 0], cell=(4.0, 1.0), width=10)
    dec = lp.decide(lp.grid.centre(5, 2), heading=np.pi)  # heading straight away from target
    assert dec.cell[1] == 3  # still steps towards the target


def test_unreachable_target_is_reported_not_wandered():
    wall = box(10, -30, 12, 30)  # across the whole local area
    lp = LocalPlanner([0, 0], [20, 0], cell=(1.0, 1.0), width=20, extension=4, obstacles=[wall])
    with pytest.raises(NoPathError, match="cannot be reached"):
        lp.decide([0.0, 0.0], 0.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (
            {"obstacles": [box(18, -2, 22, 2)]},
            r"target p_k\+1 = \(20, 0\) lies inside an obstacle",
        ),
        ({"cell": (40.0, 1.0)}, r"cell 40 m x 1 m is larger than the leg"),
    ],
)
def test_bad_local_problems_raise_clear_errors(kwargs, match):
    with pytest.raises(InputError, match=match):
        LocalPlanner([0, 0], [20, 0], **kwargs)


def _simulate_encounter(other, *, steps=400, speed=0.1, dt=0.5):
    """Point vessel that follows the planner's decisions; returns both tracks."""
    lp = LocalPlanner([0, 0], [40, 0], cell=(1.0, 1.0), width=16, extension=4,
                      params=BINNParameters(), decision_steps=60)  # fmt: skip
    pos, hdg = np.array([0.0, 0.0]), 0.0
    goal = None
    own, theirs = [pos.copy()], [other.position.copy()]
    for _ in range(steps):
        if goal is None or np.linalg.norm(goal - pos) < 0.3:  # circle of acceptance, eq. 6.5
            lp.set_moving_obstacles([other], pos, hdg)
            dec = lp.decide(pos, hdg)
            if dec.status == "wait":
                goal = None
            else:
                goal = dec.waypoint
                if dec.status == "reached" and np.linalg.norm(goal - pos) < 0.3:
                    break
        if goal is not None:
            d = goal - pos
            hdg = float(np.arctan2(d[1], d[0]))
            pos = pos + min(speed * dt, np.linalg.norm(d)) * d / max(np.linalg.norm(d), 1e-12)
        other = other.moved(dt)
        own.append(pos.copy())
        theirs.append(other.position.copy())
    return np.array(own), np.array(theirs)


def test_head_on_encounter_passes_port_to_port():
    # Own ship north along y = 0 from (0, 0); the other comes south along y = 0 from (20, 0),
    # both at 0.1 m/s (thesis Fig. 9.6). Rule 14: each passes on the other's port side.
    assert encounter([0, 0], 0.0, MovingObstacle([20, 0], np.pi, 0.1)) == "head-on"
    own, theirs = _simulate_encounter(MovingObstacle([20, 0], np.pi, 0.1))
    k = int(np.argmin(np.linalg.norm(own - theirs, axis=1)))
    rel = theirs[k] - own[k]
    assert rel[1] < 0  # at closest approach the other vessel is to the own ship's west: port
    assert np.linalg.norm(rel) > 0.8  # m: cleared by more than the inflated half-beams


def test_crossing_from_starboard_gives_way_and_passes_astern():
    # The other vessel comes from the east heading west across the own ship's course.
    other = MovingObstacle([12, 8], -np.pi / 2, 0.1)
    assert encounter([0, 0], 0.0, other) == "crossing-starboard"
    own, theirs = _simulate_encounter(other)
    # when the own ship crosses the other's track (its x), the other is already west of it
    k = int(np.argmin(np.abs(own[:, 0] - 12.0)))
    assert theirs[k][1] < own[k][1]  # the other has passed ahead: the own ship went astern


@given(seed=st.integers(0, 2**32 - 1))
def test_activity_flows_exactly_along_the_moves_without_corner_cutting(seed):
    # One neighbour rule for the network and the next-neuron choice: a free neighbour is a
    # move unless it is diagonal and one of the two cells beside the step is an obstacle
    # (the step would clip that cell's corner). The rule is symmetric, and after two Euler
    # steps from rest the target's activity has reached exactly the target and its moves.
    rng = np.random.default_rng(seed)
    n, m = 6, 7
    obstacle = rng.uniform(size=(n, m)) < 0.35
    target_cell = (int(rng.integers(n)), int(rng.integers(m)))
    obstacle[target_cell] = False
    net = ShuntingNetwork((n, m), (float(rng.uniform(0.5, 4.0)), 1.0))
    target = np.zeros((n, m), bool)
    target[target_cell] = True
    net.set_inputs(target, obstacle)

    def free(i, j):
        return 0 <= i < n and 0 <= j < m and not obstacle[i, j]

    for i in range(n):
        for j in range(m):
            if obstacle[i, j]:
                continue
            expected = {
                (i + di, j + dj)
                for di in (-1, 0, 1)
                for dj in (-1, 0, 1)
                if (di, dj) != (0, 0)
                and free(i + di, j + dj)
                and (not (di and dj) or (free(i + di, j) and free(i, j + dj)))
            }
            moves = net.neighbours((i, j))
            assert len(moves) == len(set(moves)) and set(moves) == expected
            assert all((i, j) in net.neighbours(c) for c in moves)  # symmetric
    net.step(2)
    reached = {tuple(int(v) for v in c) for c in np.argwhere(np.isfinite(net.log_activity()))}
    assert reached == {target_cell, *net.neighbours(target_cell)}


@given(st.integers(2, 6), st.sampled_from([-1, 1]), st.booleans())
def test_in_the_target_s_column_p_next_is_taken_straight_across(rows, side, walled):
    """Beside p_k+1 in its column, ``rows`` cells off: with the cells across open the next
    waypoint is p_k+1 itself (one turn, not a side step per cell); with an obstacle in
    between, a neighbour cell is taken instead (never a waypoint through the obstacle)."""
    probe = LocalPlanner([0, 0], [40, 0], cell=(4.0, 1.0), width=20.0, extension=5.0)
    i_t, j_t = probe.target_cell
    here = probe.grid.centre(i_t + side * rows, j_t)
    between = probe.grid.centre(i_t + side * (rows // 2 + 1) - side, j_t)
    wall = (box(between[0] - 0.5, between[1] - 0.3, between[0] + 0.5, between[1] + 0.3),)
    lp = LocalPlanner([0, 0], [40, 0], cell=(4.0, 1.0), width=20.0, extension=5.0,
                      obstacles=wall if walled else ())  # fmt: skip
    dec = lp.decide(here, 0.0)
    if walled:
        assert dec.status == "move" and not lp.obstacle[dec.cell]
        assert np.linalg.norm(dec.waypoint - here) < 4.2  # a neighbour
    else:
        assert dec.status == "reached" and np.allclose(dec.waypoint, [40.0, 0.0])
