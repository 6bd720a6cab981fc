import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from autovoyage.colregs import ColregSettings, EncounterMemory, assess
from autovoyage.colregs.situation import OVERTAKING_SECTOR
from autovoyage.errors import InputError
from autovoyage.planning.binn import MovingObstacle

deg = np.deg2rad


def _rot(p, a):
    c, s = np.cos(a), np.sin(a)
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def _scene(psi0, bearing, course, dist, speed):
    """Own ship at the origin heading psi0; the other at `bearing`, heading psi0 + course."""
    pos = dist * np.array([np.cos(psi0 + bearing), np.sin(psi0 + bearing)])
    return MovingObstacle(pos, psi0 + course, speed)


def _assess(psi0, other, u=0.1):
    v = u * np.array([np.cos(psi0), np.sin(psi0)])
    enc, mem = assess([0, 0], psi0, v, [other], EncounterMemory(), ColregSettings())
    return enc[0], mem


heading = st.floats(-np.pi, np.pi)


@given(heading, st.floats(-20, 20), st.floats(-20, 20), st.floats(10, 40))
def test_head_on_sector_whatever_the_own_heading(psi0, b, dc, dist):
    e, _ = _assess(psi0, _scene(psi0, deg(b), np.pi + deg(dc), dist, 0.1))
    assert e.situation == "head-on" and e.rule == "14" and e.role == "give-way"


@given(heading, st.floats(30, 100), st.floats(-150, -30), st.floats(10, 40))
def test_vessel_on_starboard_crossing_to_port_is_give_way(psi0, b, c, dist):
    e, _ = _assess(psi0, _scene(psi0, deg(b), deg(c), dist, 0.1))
    # unless the own ship lies in its stern sector (then the own ship overtakes it)
    assume(abs(np.angle(np.exp(1j * (deg(b) + np.pi - deg(c))))) <= OVERTAKING_SECTOR)
    assert e.situation == "crossing-give-way" and e.role == "give-way"


@given(heading, st.floats(-100, -30), st.floats(30, 150), st.floats(10, 40))
def test_vessel_on_port_crossing_to_starboard_is_stand_on(psi0, b, c, dist):
    e, _ = _assess(psi0, _scene(psi0, deg(b), deg(c), dist, 0.1))
    assume(abs(np.angle(np.exp(1j * (deg(b) + np.pi - deg(c))))) <= OVERTAKING_SECTOR)
    assert e.situation == "crossing-stand-on" and e.role == "stand-on" and e.rule == "17"


@given(heading, st.floats(-30, 30), st.floats(-30, 30), st.floats(5, 30))
def test_slower_vessel_ahead_on_the_same_course_is_overtaken_by_us(psi0, b, c, dist):
    other = _scene(psi0, deg(b), deg(c), dist, 0.03)
    e, _ = _assess(psi0, other)
    if abs(e.aspect) > OVERTAKING_SECTOR and e.t_cpa > 0:
        assert e.situation == "overtaking" and e.role == "give-way"


@given(heading, st.floats(150, 210), st.floats(-20, 20), st.floats(5, 30))
def test_faster_vessel_from_astern_overtakes_us_and_we_stand_on(psi0, b, c, dist):
    e, _ = _assess(psi0, _scene(psi0, deg(b), deg(c), dist, 0.25))
    assert e.situation == "overtaken" and e.role == "stand-on"


def test_situation_is_latched_while_the_own_ship_turns():
    other = MovingObstacle([20, 20], -np.pi / 2, 0.1)
    enc, mem = assess([0, 0], 0.0, [0.1, 0], [other], EncounterMemory(), ColregSettings())
    assert enc[0].situation == "crossing-give-way" and enc[0].risk
    # turned hard to starboard, heading east towards the other's stern: the angles now read
    # as a head-on, but the encounter is still the crossing it began as
    enc, mem = assess([4, 1], np.pi / 2, [0, 0.1], [other.moved(40)], mem, ColregSettings())
    assert enc[0].situation == "crossing-give-way"


def test_stand_on_keeps_course_until_the_tcpa_threshold_then_acts_and_stays_acting():
    s = ColregSettings(stand_on_tcpa=100.0)
    other = MovingObstacle([20, -20], np.pi / 2, 0.1)  # from port, crossing to starboard
    enc, mem = assess([0, 0], 0.0, [0.1, 0], [other], EncounterMemory(), s)
    assert enc[0].situation == "crossing-stand-on" and enc[0].risk and not enc[0].act
    enc, mem = assess([11, 0], 0.0, [0.1, 0], [other.moved(110)], mem, s)
    assert enc[0].act
    # holding back (speed 0) lengthens the TCPA; the action is not undone
    enc, mem = assess([11, 0], 0.0, [0.0, 0], [other.moved(115)], mem, s)
    assert enc[0].act


@given(st.floats(72.0, 78.0), st.floats(0.1, 0.2), st.floats(-0.2, 0.2))
def test_stand_on_acts_only_while_the_crossing_is_still_a_danger(early, v, dh):
    """Latched as stand-on, inside the TCPA threshold: the own ship acts (rule 17(b)) only
    if the predicted CPA is still below the safety distance plus the margin; one whose CPA
    has opened meanwhile (the own ship moved for another vessel) keeps course and speed."""
    s = ColregSettings(stand_on_tcpa=100.0)
    mem = EncounterMemory({0: ("crossing-stand-on", False)})
    h = np.pi / 2 + dh  # from port, across the own track
    f, meet = np.array([np.cos(h), np.sin(h)]), np.array([8.0, 0.0])  # the own ship at 80 s
    collide = MovingObstacle(meet - v * 80.0 * f, h, v)
    enc, _ = assess([0, 0], 0.0, [0.1, 0], [collide], mem, s)
    assert enc[0].t_cpa < 100 and enc[0].d_outline < 2.5 and enc[0].act
    ahead = MovingObstacle(meet - v * (80.0 - early) * f, h, v)  # there `early` s before
    enc, mem2 = assess([0, 0], 0.0, [0.1, 0], [ahead], mem, s)
    assert enc[0].t_cpa < 100 and enc[0].d_outline >= s.safety_distance + s.risk_margin
    assert enc[0].risk and not enc[0].act and mem2.latched[0] == ("crossing-stand-on", False)


def test_no_risk_when_the_outlines_pass_beyond_the_safety_distance():
    other = MovingObstacle([30, 4], np.pi, 0.1)  # 4 m off: outlines ~3.6 m apart
    e, mem = _assess(0.0, other)
    assert not e.risk and mem.latched == {}
    e, _ = assess([0, 0], 0.0, [0.1, 0], [other], EncounterMemory(),
                  ColregSettings(safety_distance=4.0))[0][0], None
    assert e.risk


@pytest.mark.parametrize("kw, match", [
    ({"safety_distance": -1.0}, "safety_distance"),
    ({"margin": -0.1}, "margin"),
    ({"tcpa_horizon": 0.0}, "tcpa_horizon"),
    ({"stand_on_tcpa": -5.0}, "stand_on_tcpa"),
])
def test_bad_settings_are_refused_naming_the_key(kw, match):
    with pytest.raises(InputError, match=match):
        ColregSettings(**kw)
