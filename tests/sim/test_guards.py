"""The voyage's guards: divergence stops it with the record up to there; so does a stall."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from autovoyage.sim.guards import GuardLimits, StallWatch, first_divergence
from autovoyage.sim.record import Record
from autovoyage.sim.report import json_safe, summarize
from autovoyage.sim.scenario import scenario_from_dict
from autovoyage.sim.voyage import simulate_voyage
from autovoyage.symbolic.layout import LOG, STATE


def _scenario(**sections):
    base = {"voyage": {"start": [0.0, 0.0], "goal": [8.0, 0.0]},
            "planner": {"global": False, "cell": [1.0, 1.0]}}  # fmt: skip
    for key, table in sections.items():
        if isinstance(table, dict):
            base.setdefault(key, {}).update(table)
        else:
            base[key] = table
    return scenario_from_dict(base)


@given(st.integers(0, 49), st.sampled_from(["nan", "u", "r_hat", "x"]))
def test_first_divergence_finds_the_first_bad_column(j, what):
    X = np.zeros((STATE.size, 50))
    X[STATE.slice("nu")] = 0.2  # a ship at speed: inside every range
    row = {"nan": STATE.slice("b_hat").start, "u": STATE.slice("nu").start,
           "r_hat": STATE.slice("nu_hat").start + 2, "x": STATE.slice("eta").start}[what]
    X[row, j:] = {"nan": np.nan, "u": 6.0, "r_hat": 11.0, "x": 2e6}[what]
    found = first_divergence(X, GuardLimits())
    assert found is not None and found[0] == j
    label = {"nan": "non-finite state (b_hat_X)", "u": "u = 6 m/s", "r_hat": "r_hat = 11 rad/s",
             "x": "x = 2e+06 m"}[what]  # fmt: skip
    assert found[1].startswith(label)
    assert first_divergence(X[:, :j], GuardLimits()) is None


def test_an_unstable_observer_is_a_divergence_with_a_finite_record_and_strict_json():
    # observer injection gains of 100 at a 1 s step: the explicit step is unstable
    from autovoyage.control import ObserverGains

    r = simulate_voyage(_scenario(simulation={"dt": 1.0}),
                        observer=ObserverGains(K2=(100.0, 100.0, 100.0)))  # fmt: skip
    assert r.diverged and not r.reached and r.reason.startswith("diverged at t = ")
    assert np.isfinite(r.X).all() and np.isfinite(r.log).all()
    assert r.X.shape[1] == r.log.shape[1] + 1 == r.t.size
    text = json.dumps(json_safe(summarize(r)), allow_nan=False)  # raises on NaN/inf
    assert json.loads(text)["diverged"] is True


def test_no_progress_for_the_stall_time_stops_the_voyage():
    # a head current stronger than the ship can stem: it holds nowhere near the goal
    scn = _scenario(environment={"current": [-0.6, 0.0]}, simulation={"duration": 1e6})
    r = simulate_voyage(scn, guard=GuardLimits(stall_time=40.0))
    assert not r.reached and r.reason.startswith("no progress for 40 s")
    assert r.t[-1] < 200.0  # not the 1e6 s limit


def test_the_record_grows_with_the_steps_simulated_not_with_the_time_limit():
    short = simulate_voyage(_scenario())
    long_limit = simulate_voyage(_scenario(simulation={"duration": 1e7}))
    assert short.reached and long_limit.reached
    np.testing.assert_array_equal(short.X, long_limit.X)
    rec = Record(np.zeros(STATE.size), LOG.size, limit=10**9)  # allocates nothing for it
    rec.append(np.ones((STATE.size, 3)), np.ones((LOG.size, 3)))
    X, log = rec.arrays()
    assert X.shape == (STATE.size, 4) and log.shape == (LOG.size, 3)


@given(st.lists(st.integers(1, 3000), min_size=1, max_size=12))
def test_record_keeps_every_appended_column_in_order(blocks):
    rec = Record(np.zeros(2), 1, limit=sum(blocks))
    k = 0
    for m in blocks:
        cols = np.arange(k + 1, k + m + 1, dtype=float)
        rec.append(np.vstack([cols, -cols]), cols[None] - 1)
        k += m
    X, log = rec.arrays()
    np.testing.assert_array_equal(X[0], np.arange(k + 1))
    np.testing.assert_array_equal(log[0], np.arange(k))
    with pytest.raises(ValueError, match="limit"):
        rec.append(np.zeros((2, 1)), np.zeros((1, 1)))
    rec2 = Record(np.zeros(2), 1, limit=10)
    rec2.hold(3)
    np.testing.assert_array_equal(rec2.arrays()[0], np.zeros((2, 4)))


def test_stall_watch_counts_from_the_last_real_progress():
    w = StallWatch(GuardLimits(stall_time=10.0, progress=0.5))
    assert not w.stalled(0.0, 100.0)
    assert not w.stalled(9.0, 99.8)  # 0.2 m: not progress
    assert w.stalled(10.5, 99.7)
    assert not w.stalled(11.0, 99.0)  # 1 m: progress again


WALLS = [[[7, -3], [13, -3], [13, -2], [7, -2]], [[7, 2], [13, 2], [13, 3], [7, 3]],
         [[7, -2], [8, -2], [8, 2], [7, 2]], [[12, -2], [13, -2], [13, 2], [12, 2]]]


def test_a_voyage_of_no_steps_has_null_figures_not_zeros():
    # the goal walled in, no global planner: the first decision finds no way, 0 steps
    r = simulate_voyage(_scenario(voyage={"goal": [10.0, 0.0]}, map={"obstacles": WALLS}))
    assert r.log.shape[1] == 0 and r.reason.startswith("cannot proceed")
    s = json_safe(summarize(r))
    json.dumps(s, allow_nan=False)
    assert s["max_cross_track_error_m"] is None and s["rms_heading_error_rad"] is None
    assert s["max_position_error_m"] is None and s["real_time_factor"] is None


def test_waiting_for_a_slow_crosser_is_not_a_stall_but_a_vessel_at_rest_is():
    # a long, slow vessel crossing the own track ahead: the own ship holds for longer than
    # the stall time, then goes on (the wait is not counted); at rest across the whole
    # local area, it never clears (at rest it is an obstacle, no encounter: one that leaves
    # a way round is passed, one that closes the area is a stall)
    def crosser(speed, start=(20.0, 12.0), length=20.0):
        return _scenario(voyage={"goal": [40.0, 0.0]}, planner={"cell": [4.0, 1.0],
                         "local_area": [20.0, 4.0]},
                         moving_obstacles=[{"start": list(start), "heading": -np.pi / 2,
                                            "speed": speed, "size": [length, 1.0]}],
                         simulation={"duration": 4000.0, "stall_time": 150.0})  # fmt: skip

    moving = simulate_voyage(crosser(0.015))
    assert moving.reached, moving.reason
    waits = [t for t, kind, _ in moving.events if kind == "wait"]
    assert waits and max(waits) - min(waits) > 150.0  # it did wait longer than stall_time
    passed = simulate_voyage(crosser(0.0))  # at rest, 2 m clear of the own track
    assert passed.reached, passed.reason
    at_rest = simulate_voyage(crosser(0.0, start=(20.0, 0.0), length=30.0))
    assert not at_rest.reached and at_rest.reason.startswith("no progress for 150 s")


@pytest.mark.parametrize("kwargs, match", [
    ({"scenario": "scenarios/complete_fig9_7.toml"}, "must be a Scenario"),
    ({"backend": "fortran"}, "`backend` must be 'c' or 'casadi'"),
    ({"guard": {"speed": 1}}, "`guard` must be GuardLimits"),
])  # fmt: skip
def test_simulate_voyage_refuses_wrong_types_in_one_line(kwargs, match):
    from autovoyage.errors import InputError

    args = {"scenario": _scenario(), **kwargs}
    with pytest.raises(InputError, match=match):
        simulate_voyage(args.pop("scenario"), **args)


@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf"), "5", True, None])
def test_guard_limits_must_be_positive_finite_numbers(value):
    from autovoyage.errors import InputError

    with pytest.raises(InputError, match="`stall_time` must be a positive finite number"):
        GuardLimits(stall_time=value)


@given(st.lists(st.integers(1, 9000), min_size=1, max_size=6), st.integers(0, 3))
def test_measurement_noise_does_not_depend_on_where_the_stretches_end(cuts, seed):
    from autovoyage.sim.voyage import _MeasurementNoise

    noise = _MeasurementNoise(_scenario(sensors={"position_noise": 0.01, "heading_noise": 0.002,
                                                 "seed": seed}))  # fmt: skip
    whole = noise(0, sum(cuts))
    parts, k = [], 0
    for n in cuts:
        parts.append(noise(k, n))
        k += n
    np.testing.assert_array_equal(np.hstack(parts), whole)
    assert np.allclose(whole[:2].std(axis=1), 0.01, rtol=0.5) or whole.shape[1] < 200
    other = _MeasurementNoise(_scenario(sensors={"position_noise": 0.01, "seed": seed + 1}))
    assert not np.array_equal(other(0, 10)[:2], whole[:2, :10])


def test_the_goal_reached_by_the_estimate_only_is_not_reached():
    # pose measurements lost for the whole voyage: the observer dead-reckons, and the estimate
    # reaching pt is not the vessel reaching it
    import dataclasses
    from pathlib import Path

    from autovoyage.sim.scenario import load_scenario
    from autovoyage.sim.voyage import ESTIMATE_SLACK

    path = Path(__file__).parents[2] / "scenarios" / "head_on_fig9_6.toml"
    scn = dataclasses.replace(load_scenario(path), dropouts=((0.0, 1e9),), duration=600.0)
    r = simulate_voyage(scn)
    off = float(np.linalg.norm(r.eta[:2, -1] - np.array(scn.goal)))
    assert r.reached == (off <= ESTIMATE_SLACK * scn.acceptance_radius)
    if not r.reached and r.reason.startswith("the estimate reached pt"):
        assert f"{off:.2f} m from pt" in r.reason


def test_a_vessel_starting_on_the_own_ship_is_refused():
    from autovoyage.errors import InputError

    with pytest.raises(InputError, match=r"`moving_obstacles\[0\]` starts on the own ship"):
        simulate_voyage(_scenario(moving_obstacles=[{"start": [0.5, 0.0], "heading": 0.0,
                                                     "speed": 0.1}]))  # fmt: skip
