import numpy as np
import pytest

from autovoyage.colregs.generator import (
    BEARINGS, T_MEET, U_OWN, collision_course, encounter_set, multi_encounters, sweep_encounters,
)
from autovoyage.errors import InputError


def test_every_swept_vessel_meets_the_undisturbed_own_ship_at_its_offset():
    cases = sweep_encounters()
    assert len(cases) == 375
    for c in cases:
        v = c.vessels[0]
        p = np.array(v.start) + T_MEET * v.speed * np.array([np.cos(v.heading), np.sin(v.heading)])
        assert np.linalg.norm(p - [U_OWN * T_MEET, 0.0]) == pytest.approx(abs(c.cpa_offset),
                                                                         abs=1e-9)
        assert v.speed == pytest.approx(c.speed_ratio * U_OWN)
        if c.cpa_offset == 0.0:
            bearing = np.rad2deg(np.arctan2(v.start[1], v.start[0])) % 360
            assert bearing == pytest.approx(c.bearing, abs=1e-6) or abs(bearing - c.bearing) > 359


def test_sweep_covers_every_bearing_and_speed_ratio():
    cases = sweep_encounters()
    assert {c.bearing for c in cases} == set(float(b) for b in range(0, 360, 15))
    assert {c.speed_ratio for c in cases} == {0.5, 0.75, 1.0, 1.5, 2.0}


def test_multi_vessel_cases_have_one_to_three_vessels_and_are_reproducible():
    a, b = multi_encounters(3), multi_encounters(3)
    assert len(a) == 66 and [c.vessels for c in a] == [c.vessels for c in b]
    assert {len(c.vessels) for c in a} == {1, 2, 3}
    assert len(sweep_encounters()) + len(multi_encounters(7)) >= 500


def test_slower_vessel_cannot_be_met_abaft_the_beam():
    assert collision_course(120.0, 0.5) is None


@pytest.mark.parametrize("k, t, match", [(0.0, 200.0, "speed_ratio"), (1.0, -1.0, "t_meet")])
def test_bad_geometry_is_refused(k, t, match):
    with pytest.raises(InputError, match=match):
        collision_course(0.0, k, t_meet=t)


def test_negative_seed_count_is_refused():
    with pytest.raises(InputError, match="seeds"):
        multi_encounters(-1)


def test_draw_0_is_the_standard_set_and_fresh_draws_share_no_geometry_with_it():
    """Draw 0 is the sweep and the multi-vessel seeds 0-6 in their order; each fresh draw
    is reproducible, has unique names, none of draw 0's bearings, and no vessel geometry
    of draw 0 or of the other fresh draws."""
    standard = encounter_set(0)
    assert [c.name for c in standard] == [c.name for c in sweep_encounters() + multi_encounters(7)]
    sets = {0: standard}
    for k in (1, 2, 3):
        a, b = encounter_set(k), encounter_set(k)
        assert [c.vessels for c in a] == [c.vessels for c in b]
        assert len({c.name for c in a}) == len(a) >= 500
        sets[k] = a
    for k in (1, 2, 3):
        sweep = [c for c in sets[k] if c.group == "sweep"]
        bearings = {c.bearing for c in sweep}
        assert len(bearings) == len(BEARINGS) and not bearings & set(map(float, BEARINGS))
        for j in sets:
            if j != k:
                assert not {c.name for c in sets[k]} & {c.name for c in sets[j]}
                assert not {c.vessels for c in sets[k]} & {c.vessels for c in sets[j]}
        assert all(-1.0 <= c.cpa_offset <= 1.0 for c in sweep)
    for seeds in (1, 8, 10):  # more seeds than 7: still no multi-vessel case shared
        names = [{c.name for c in encounter_set(k, seeds, single=False)} for k in range(4)]
        assert all(not names[i] & names[j] for i in range(4) for j in range(i))


@pytest.mark.parametrize("draw", [-1, 1.5, True])
def test_a_draw_that_is_no_whole_number_from_0_is_refused(draw):
    with pytest.raises(InputError, match="draw"):
        encounter_set(draw)
