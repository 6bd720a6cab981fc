"""Guidance figures: each against a hand computation on a synthetic voyage, and on a real one."""

import dataclasses
import json

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from autovoyage.pathgen import StepwisePath
from autovoyage.planning import Map
from autovoyage.planning.binn import MovingObstacle
from autovoyage.sim.metrics import (
    GuidanceTargets,
    _centre_distance_bounds,
    _least_outline_distance,
    check_targets,
    guidance_metrics,
    outline_distances,
    tau_capacity,
)
from autovoyage.sim.report import summarize
from autovoyage.sim.scenario import Scenario, scenario_from_dict
from autovoyage.sim.voyage import VoyageResult, simulate_voyage
from autovoyage.symbolic.layout import LOG, STATE
from autovoyage.vessel.outline import hull_outline

N = 110  # steps of 1 s; the straight 10 m path at 0.1 m/s is nominally 100 s
SETTLE = 30.0


def _synthetic(*, reached: bool = True) -> VoyageResult:
    """A voyage along x at 0.1 m/s with chosen errors, forces and unmet fractions."""
    t = np.arange(N + 1, dtype=float)
    eta = np.zeros((3, N + 1))
    eta[0] = 0.1 * t
    eta[1] = np.where(t < SETTLE, 0.5, 0.05)  # 0.5 m off before settling, 0.05 m after
    eta[1, 70] = 0.12  # the largest error after settling
    eta[2] = np.where(t < SETTLE, 0.4, np.where(t.astype(int) % 2 == 0, 0.1, -0.1))
    eta[2, 40] = 2 * np.pi + 0.1  # the same heading as 0.1: wrapped
    X = np.zeros((STATE.size, N + 1))
    X[STATE.slice("eta")] = eta
    log = np.zeros((LOG.size, N))
    eta_d = np.zeros((3, N))
    eta_d[0] = 0.1 * t[:N]
    log[LOG.slice("eta_d")] = eta_d
    cap = np.array(tau_capacity())
    tau = np.zeros((3, N))
    tau[0, 50] = 2.0 * cap[0]
    tau[1, 10] = -1.5 * cap[1]
    tau[2, 80] = -4.0 * cap[2]  # worst axis: N, 4 times its capacity
    log[LOG.slice("tau_commanded")] = tau
    unmet = np.zeros(N)
    unmet[[5, 60, 61]] = 0.3
    unmet[90] = 1e-9  # at the threshold: not saturated
    log[LOG.index("unmet")] = unmet
    path = StepwisePath([0.0, 0.0], lam=0.5, heading=0.0)
    path.extend([10.0, 0.0])  # straight: arc length 10 m
    scn = Scenario(start=(0.0, 0.0), goal=(10.0, 0.0), speed=0.1, dt=1.0, duration=200.0)
    world = Map(box(-5, -10, 20, 10), (box(-5, 3.0, 20, 4.0),))  # 3 m east of the track
    local = [box(-5, -2.5, 20, -2.0)]  # 2 m west, unknown to the global planner
    return VoyageResult(scn, "c", t, X, log, np.array([[0.0, 0.0], [10.0, 0.0]]),
                        np.array([[0.0, 0.0], [10.0, 0.0]]), path, np.zeros((0, N + 1, 2)),
                        world, local, reached, "goal reached" if reached else "time limit",
                        1.0)  # fmt: skip


def test_each_figure_equals_its_hand_computation():
    r = _synthetic()
    m = guidance_metrics(r, settle=SETTLE)
    # heading: +-0.1 rad on every step from t = 30 s (t = 40 s is 2 pi + 0.1, wrapped)
    assert m["rms_heading_error_rad"] == pytest.approx(0.1, abs=1e-12)
    # position: 0.05 m after settling, 0.12 m at t = 70 s; the 0.5 m before do not count
    assert m["max_position_error_m"] == pytest.approx(0.12, abs=1e-12)
    assert m["tau_ratio"] == pytest.approx([2.0, 1.5, 4.0], rel=1e-12)
    assert m["max_tau_ratio"] == pytest.approx(4.0, rel=1e-12)
    assert m["saturated_fraction"] == pytest.approx(3 / N)
    # the hull's corners nearest each wall, from the outline at every pose
    east = min(3.0 - hull_outline(r.eta[:, k])[1].max() for k in range(N + 1))
    west = min(hull_outline(r.eta[:, k])[1].min() + 2.0 for k in range(N + 1))
    assert min(east, west) < 1.8  # the local obstacle is the nearer one
    assert m["min_obstacle_distance_m"] == pytest.approx(min(east, west), abs=1e-12)
    assert m["path_length_m"] == pytest.approx(10.0, rel=1e-9)
    assert m["nominal_time_s"] == pytest.approx(100.0, rel=1e-9)
    assert m["time_to_goal_s"] == N
    assert m["time_ratio"] == pytest.approx(N / 100.0, rel=1e-9)
    assert m["reached"] is True and m["settle_s"] == SETTLE


def test_check_targets_names_each_missed_target_with_figure_and_bound():
    m = guidance_metrics(_synthetic(), settle=SETTLE)
    assert check_targets(m) == [
        "rms_heading_error_rad 0.1 > 0.05",
        "max_tau_ratio 4 > 3",
        "saturated_fraction 0.0273 > 0.02",
    ]
    loose = GuidanceTargets(max_rms_heading_error=0.2, max_tau_ratio=5.0,
                            max_saturated_fraction=0.05)  # fmt: skip
    assert check_targets(m, loose) == []
    near = dataclasses.replace(loose, min_obstacle_distance=2.0)
    assert check_targets(m, near) == [f"min_obstacle_distance_m {m['min_obstacle_distance_m']:.3g}"
                                      " < 2"]  # fmt: skip


def test_goal_not_reached_and_nothing_after_settling_are_misses():
    m = guidance_metrics(_synthetic(reached=False), settle=1000.0)
    assert m["time_ratio"] is None and m["time_to_goal_s"] is None
    assert m["rms_heading_error_rad"] is None and m["max_position_error_m"] is None
    missed = check_targets(m, GuidanceTargets(max_tau_ratio=5.0, max_saturated_fraction=0.05))
    assert missed == [
        "rms_heading_error_rad (no step after settling) > 0.05",
        "max_position_error_m (no step after settling) > 0.15",
        "time_ratio (goal not reached) > 1.25",
    ]


def test_default_targets_are_the_issue_bounds():
    t = GuidanceTargets()
    assert (t.max_rms_heading_error, t.max_position_error, t.max_tau_ratio,
            t.max_saturated_fraction, t.min_obstacle_distance, t.max_time_ratio) == (
        0.05, 0.15, 3.0, 0.02, 0.3, 1.25)  # fmt: skip
    assert np.allclose(tau_capacity(), 9.0, atol=0.5)  # about 9 N, 9 N, 9 N m


@pytest.fixture(scope="module")
def short_voyage():
    doc = {
        "map": {"local_obstacles": [[[4.0, 1.2], [6.0, 1.2], [6.0, 2.5], [4.0, 2.5]]]},
        "voyage": {"start": [0.0, 0.0], "goal": [9.0, 0.0]},
        "planner": {"global": False, "cell": [2.0, 1.0], "local_area": [10.0, 3.0]},
        "environment": {"current": [0.01, 0.01]},
        "moving_obstacles": [{"start": [12.0, -3.0], "heading": 3.0, "speed": 0.05}],
        "simulation": {"duration": 400.0},
    }
    return simulate_voyage(scenario_from_dict(doc, name="short"))


def test_real_voyage_figures_agree_with_the_summary_and_a_plain_loop(short_voyage):
    r = short_voyage
    assert r.reached, r.reason
    s = summarize(r)
    m0 = guidance_metrics(r, settle=0.0)  # from t = 0 they are the summary's whole-voyage ones
    assert m0["rms_heading_error_rad"] == pytest.approx(s["rms_heading_error_rad"], rel=1e-12)
    assert m0["max_position_error_m"] == pytest.approx(s["max_position_error_m"], rel=1e-12)
    assert m0["saturated_fraction"] == pytest.approx(
        s["allocation"]["saturated_steps"] / s["steps"])  # fmt: skip
    # the vectorised outline distance against one shapely call per pose
    hulls = [Polygon(hull_outline(r.eta[:, k]).T) for k in range(r.X.shape[1])]
    d_static = min(h.distance(r.local_obstacles[0]) for h in hulls)
    spec = r.scenario.moving_obstacles[0]
    d_moving = min(h.distance(MovingObstacle(r.moving[0, k], spec.heading, spec.speed,
                                             spec.size, 1.0).footprint())
                   for k, h in enumerate(hulls))  # fmt: skip
    assert outline_distances(r) == pytest.approx((d_static, d_moving), abs=1e-12)
    assert s["targets"]["min_obstacle_distance_m"] == pytest.approx(d_static, abs=1e-12)
    assert s["targets"]["missed"] == check_targets(guidance_metrics(r))
    assert json.loads(json.dumps(s["targets"])) == s["targets"]  # JSON as it stands


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31), st.integers(1, 40))
def test_sampled_centre_bounds_hold_and_keep_the_least_outline_distance(seed, stride):
    """Lower bounds from every ``stride``-th centre never exceed a centre's distance, their
    least measured is at least the least distance, and the least hull distance found from
    them equals one shapely call per pose."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 300))
    centre = np.cumsum(rng.normal(scale=0.05, size=(2, n)), axis=1) + rng.uniform(-2, 2, (2, 1))
    land = shapely.union_all([box(*(c := rng.uniform(-4, 4, 2)), *(c + rng.uniform(0.2, 2, 2)))
                              for _ in range(3)])  # fmt: skip
    shapely.prepare(land)
    exact = shapely.distance(shapely.points(centre.T), land)
    lower, least = _centre_distance_bounds(centre, land, stride)
    assert np.all(lower <= exact + 1e-12) and least >= exact.min() - 1e-12
    eta = np.vstack([centre, rng.uniform(-np.pi, np.pi, n)])
    outline = hull_outline(eta)
    reach = float(np.max(np.linalg.norm(outline - centre[:, None, :], axis=0)))
    brute = min(Polygon(outline[:, :, k].T).distance(land) for k in range(n))
    got = _least_outline_distance(outline, lower, reach, lambda h, i: land, least)
    assert got == pytest.approx(brute, abs=1e-12)
