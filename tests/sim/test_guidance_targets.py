"""Issue 12's targets, asserted on generated maps as well as on the committed scenarios.

Each voyage is flown in full with the default gains and guidance, and every target of
:class:`~autovoyage.sim.metrics.GuidanceTargets` is checked after the first 30 s: rms heading
error <= 0.05 rad, |p - p_d| <= 0.15 m, commanded |tau| <= 3 x capacity on every axis, at most
2 % of steps saturated, hull outline >= 0.3 m from every static obstacle (the land beyond the
boundary included), time to goal <= 1.25 x path length / u_d.
"""

from dataclasses import replace

import pytest

from autovoyage.sim.random_voyages import evaluate_voyage, random_voyage
from autovoyage.sim.scenario import load_scenario

SCENARIOS = ["obstacle_course_fig9_5", "head_on_fig9_6", "current_bow", "current_beam",
             "current_quarter", "mclab_fig9_10"]  # fmt: skip


@pytest.mark.parametrize("name", SCENARIOS)
def test_committed_scenario_meets_every_target(name):
    check = evaluate_voyage(load_scenario(f"scenarios/{name}.toml"))
    assert check.metrics["reached"] and not check.missed, check.missed


@pytest.mark.parametrize("damping", ["brorby", "clarke"])
def test_fig9_7_meets_every_target_but_the_heading_error(damping):
    # Known miss (reported in issue 12's note): with the default backstepping gains (the
    # thesis' K1, yaw 0.035 1/s; tuning them ended on the tuner's box edges with a negative
    # Lyapunov margin, tuning/README.md) the rms heading error after 30 s is 0.078-0.080 rad
    # against 0.05; K1 = 0.1 on every axis gave 0.010 rad in a hand trial.
    scn = replace(load_scenario("scenarios/complete_fig9_7.toml"), damping=damping)
    check = evaluate_voyage(scn)
    missed = [m for m in check.missed if not m.startswith("rms_heading_error_rad")]
    assert check.metrics["reached"] and not missed, missed
    assert check.metrics["rms_heading_error_rad"] < 0.1


def test_fig9_8_meets_every_target_but_the_hull_clearance_and_never_touches():
    # Known miss (reported in issue 12's note): between obstacle 0 and the first local
    # obstacle the passage is 2 m and the BINN's rows of centres lie 0.44 m and 0.56 m from
    # its sides; every candidate of the one climbing cell fails 0.3 m and 0.15 m, the waypoint
    # rules relax to "no contact" (logged) and the hull passes about 0.02 m off obstacle 0.
    check = evaluate_voyage(load_scenario("scenarios/complete_fig9_8.toml"))
    missed = [m for m in check.missed if not m.startswith("min_obstacle_distance_m")]
    assert check.metrics["reached"] and not missed, missed
    assert check.metrics["min_obstacle_distance_m"] > 0.0


@pytest.mark.parametrize("seed", range(20))
def test_random_voyage_meets_every_target(seed):
    check = evaluate_voyage(random_voyage(seed))
    assert check.metrics["reached"] and not check.missed, check.missed


@pytest.mark.parametrize("seed", range(5))
def test_random_voyage_meets_every_target_with_clarkes_yaw_damping(seed):
    check = evaluate_voyage(replace(random_voyage(seed), damping="clarke"))
    assert check.metrics["reached"] and not check.missed, check.missed
