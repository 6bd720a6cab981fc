"""Voyages through generated encounters: the properties the rules ask for, on random draws."""

import numpy as np
import pytest

from autovoyage.colregs.generator import (
    EncounterCase, base_scenario, multi_encounters, sweep_encounters, with_vessels,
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
