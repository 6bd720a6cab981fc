"""Voyages through generated encounters: the properties the rules ask for, on random draws."""

import numpy as np
import pytest

from autovoyage.colregs.generator import (
    EncounterCase, base_scenario, collision_course, multi_encounters, sweep_encounters,
    with_vessels,
)
from autovoyage.colregs.outcome import measure_outcome
from autovoyage.sim.scenario import MovingObstacleSpec
from autovoyage.sim.voyage import simulate_voyage

SAFETY = base_scenario().colregs.safety_distance
SWEEP = sweep_encounters()
# geometry classes of the sweep (bearing at the start, deg; speed ratio), one random draw each
CLASSES = {
    "head-on": lambda c: c.bearing in (0.0, 15.0, 345.0) and c.speed_ratio >= 1.0,
    "crossing-give-way": lambda c: 30 <= c.bearing <= 105 and c.speed_ratio >= 1.0,
    "crossing-stand-on": lambda c: 255 <= c.bearing <= 330 and c.speed_ratio >= 1.0,
    "overtaken": lambda c: 150 <= c.bearing <= 210 and c.speed_ratio >= 1.5,
    "overtaking": lambda c: "n-" in c.name,
}
RNG = np.random.default_rng(2026)
DRAWS = [(name, [c for c in SWEEP if pick(c)][RNG.integers(1_000_000) % len([c for c in SWEEP if pick(c)])])
         for name, pick in CLASSES.items()]


@pytest.fixture(scope="module")
def reference():
    r = simulate_voyage(base_scenario(), progress=False)
    assert r.reached
    return float(r.t[-1])


def _run(case, reference):
    r = simulate_voyage(with_vessels(base_scenario(), case), progress=False)
    return measure_outcome(r, case, reference)


@pytest.mark.parametrize("kind, case", DRAWS, ids=[f"{k}:{c.name}" for k, c in DRAWS])
def test_random_encounter_keeps_the_safety_distance_and_the_rules_side(kind, case, reference):
    o = _run(case, reference)
    assert o.reached, o.reason
    v = o.vessels[0]
    assert v.min_distance >= SAFETY, (v.situation, v.min_distance)
    # a Python bool or None (a numpy False would pass ``is not False``, as head-on's did)
    assert v.side_ok is None or type(v.side_ok) is bool
    assert v.side_ok is not False, (v.situation, v.side)
    assert o.continuity < 1e-6  # C^3 at every joint, psi_d without jumps


def test_random_multi_vessel_case_keeps_the_safety_distance(reference):
    cases = multi_encounters(2, first_seed=1)
    case = cases[int(np.random.default_rng(7).integers(len(cases)))]
    o = _run(case, reference)
    assert o.reached and o.min_distance >= SAFETY, (case.name, o.min_distance)
    assert all(v.side_ok is not False for v in o.vessels), [v.side for v in o.vessels]


def test_issue_starboard_crossing_gives_way_astern(reference):
    # issue 13's case: before, the own ship crossed ahead and the hulls touched at t = 215 s
    other = MovingObstacleSpec(start=(20.0, 20.0), heading=-np.pi / 2, speed=0.1)
    case = EncounterCase("issue-13", "sweep", (other,), 45.0, 1.0, 0.0)
    o = _run(case, reference)
    v = o.vessels[0]
    assert o.reached and v.situation == "crossing-give-way"
    assert v.min_distance >= SAFETY and v.side_ok and v.side.endswith("astern")


# Geometries off the standard sweep's bearings (fresh draws, ``encounter_set(K)``) that ended
# below the safety distance or on the wrong side before; one seeded random draw each
FRESH = np.random.default_rng(1213)
OFF_SWEEP = {
    # head-on, fine on the port bow: its track passes the own ship's start to starboard,
    # so port to port means crossing its track well ahead of it
    "head-on-port-bow": dict(bearing=-FRESH.uniform(4.0, 10.0), k=FRESH.uniform(1.0, 2.0),
                             cpa=FRESH.uniform(-1.0, 1.0)),
    # a slow crosser from the port bow: the own ship stepped onto its track and held there
    "stand-on-slow": dict(bearing=-FRESH.uniform(14.0, 22.0), k=FRESH.uniform(0.5, 0.8),
                          cpa=FRESH.uniform(-1.0, 1.0)),
    # overtaking a slow vessel whose track runs over the goal: the own ship, ahead of it,
    # stepped across its track towards the goal and was caught there
    "overtaking-over-the-goal": dict(bearing=FRESH.uniform(-8.0, 8.0), k=0.5,
                                     cpa=FRESH.uniform(-1.0, 1.0), near=True),
}


@pytest.mark.parametrize("kind", list(OFF_SWEEP))
def test_off_sweep_encounter_keeps_the_safety_distance_and_the_rules_side(kind, reference):
    g = OFF_SWEEP[kind]
    spec = collision_course(g["bearing"], g["k"], cpa_offset=g["cpa"], near=g.get("near", False))
    assert spec is not None
    case = EncounterCase(kind, "sweep", (spec,), g["bearing"] % 360.0, g["k"], g["cpa"])
    o = _run(case, reference)
    v = o.vessels[0]
    assert o.reached, o.reason
    assert v.min_distance >= SAFETY, (v.situation, v.min_distance)
    assert v.side_ok is None or type(v.side_ok) is bool
    assert v.side_ok is not False, (v.situation, v.side)  # (overtaking: either side)
    if kind == "head-on-port-bow":
        assert v.situation == "head-on" and v.side.startswith("port")


def test_a_moored_vessel_near_the_track_is_passed_clear(reference):
    """A vessel with speed 0 beside or on the own track, at a seeded random place and
    heading: the own ship goes round it, the safety distance kept, and arrives (before, a
    moored vessel's COLREG zones along its heading could hold the own ship at the start for
    good)."""
    from autovoyage.sim.scenario import MovingObstacleSpec as Spec

    rng = np.random.default_rng(31)
    spec = Spec(start=(rng.uniform(5.0, 30.0), rng.uniform(-2.0, 2.0)),
                heading=rng.uniform(-np.pi, np.pi), speed=0.0)  # fmt: skip
    case = EncounterCase("moored", "sweep", (spec,), 0.0, 0.0, 0.0)
    o = _run(case, reference)
    assert o.reached, o.reason
    assert o.vessels[0].situation == "no risk"
    assert o.vessels[0].min_distance >= SAFETY
