import numpy as np
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st

from autovoyage.colregs import ColregSettings, EncounterMemory, assess, encounter_zones
from autovoyage.colregs.generator import collision_course
from autovoyage.colregs.zones import HOLD_SWEEPS, _escape_lane, in_the_way
from autovoyage.planning.binn import MovingObstacle

S = ColregSettings()


def _zones(other, own=(0.0, 0.0), psi=0.0, u=0.1, memory=None, settings=S):
    v = u * np.array([np.cos(psi), np.sin(psi)])
    enc, mem = assess(own, psi, v, [other], memory or EncounterMemory(), settings)
    z = shapely.union_all(encounter_zones(enc, [other], own, psi, settings, sweep=50.0,
                                          gap=6.0))
    return enc[0], z, mem


def _vessel(bearing, k, t_meet=200.0):
    spec = collision_course(bearing, k, t_meet=t_meet)
    if spec is None:
        return None
    return MovingObstacle(spec.start, spec.heading, spec.speed, spec.size, spec.inflate)


@given(st.floats(20, 110), st.floats(1.2, 2.0), st.floats(120, 250))
def test_give_way_zone_closes_the_crossing_ahead_and_leaves_astern_open(b, k, t):
    other = _vessel(b, k, t)
    assume(other is not None)
    enc, z, _ = _zones(other)
    if enc.situation != "crossing-give-way":
        return  # fine bow and fast: may read as head-on
    meet = np.array([0.1 * t, 0.0])
    assert z.contains(shapely.Point(meet))  # crossing its track where it will be: closed
    f = np.array([np.cos(other.heading), np.sin(other.heading)])
    astern = other.position - (other.size[0] / 2 + 4.5) * f  # 4.5 m behind its stern
    assert not z.contains(shapely.Point(astern))


@given(st.floats(-8, 8), st.floats(1.0, 2.0))
def test_head_on_zone_closes_the_own_port_side_and_leaves_starboard_open(b, k):
    other = _vessel(b, k)
    enc, z, _ = _zones(other)
    assert enc.situation == "head-on"
    f = np.array([np.cos(other.heading), np.sin(other.heading)])
    stbd_of_other = np.array([-f[1], f[0]])  # its starboard: the own ship's port side of it
    side = 4.0
    assert z.contains(shapely.Point(other.position + side * stbd_of_other))
    assert not z.contains(shapely.Point(other.position - side * stbd_of_other))


@given(st.floats(-14, -4), st.floats(0.75, 2.0))
def test_head_on_from_the_port_bow_leaves_the_crossing_to_port_to_port_well_ahead_of_it(b, k):
    """A head-on vessel fine on the port bow whose track passes the own ship to starboard:
    port to port (rule 14) means crossing its track. Where the own ship lies on its
    starboard side, well clear of its track, the track is open for that crossing just ahead
    of the own ship, closed near its bow, and its starboard side stays closed."""
    other = _vessel(b, k)
    enc, z, _ = _zones(other)
    assume(enc.situation == "head-on")  # (a finer bow and slower: crossing, stand-on)
    f = np.array([np.cos(other.heading), np.sin(other.heading)])
    n = np.array([-f[1], f[0]])  # its starboard
    a_own, b_own = -other.position @ f, -other.position @ n
    assume(b_own > 4.0)  # well clear of its track (width and own hull: about 3.2 m)
    crossing = other.position + (a_own - 4.0) * f  # on its track, 4 m towards it
    assert not z.contains(shapely.Point(crossing))
    assert not z.contains(shapely.Point(crossing - 4.0 * n))  # and on to its port side
    assert z.contains(shapely.Point(other.position + 6.0 * f))  # just ahead of its bow
    assert z.contains(shapely.Point(other.position + 4.0 * n))  # its starboard side


def test_stand_on_keeps_course_before_rule_17b_then_may_not_turn_to_port():
    other = MovingObstacle([20, -20], np.pi / 2, 0.1)  # from port, will cross to starboard
    enc, z, mem = _zones(other)
    assert enc.situation == "crossing-stand-on" and not enc.act
    assert not z.contains(shapely.Point(20, 0))  # only its hull zone: nothing on the course
    enc, z, _ = _zones(other.moved(110), own=(11.0, 0.0), memory=mem)
    assert enc.act
    assert z.contains(shapely.Point(20, 0))  # no crossing ahead of it
    assert z.contains(shapely.Point(14, -3))  # no turn to port
    assert not z.contains(shapely.Point(14, 3))  # starboard stays open


def test_disabled_settings_give_the_thesis_footprint_only():
    other = MovingObstacle([20, 20], -np.pi / 2, 0.1)
    s = ColregSettings(enabled=False)
    _, z, _ = _zones(other, settings=s)
    assert z.equals(other.footprint())


@given(st.floats(-np.pi, np.pi), st.floats(0.05, 0.2), st.floats(0.0, 1.0),
       st.floats(0.1, 1.2), st.sampled_from([-1.0, 1.0]), st.floats(-0.5, 0.5))
def test_an_own_ship_in_a_vessel_s_way_gets_a_lane_out_to_its_near_side(h, v, s, b, side,
                                                                          dpsi):  # fmt: skip
    """Standing inside a vessel's track within two sweeps of its bow, the own ship finds the
    water beside it towards the near side open (a hold would be run down), the far side
    and the vessel's own footprint still closed."""
    other = MovingObstacle([0.0, 0.0], h, v)
    f = np.array([np.cos(h), np.sin(h)])
    n = np.array([-f[1], f[0]])  # its starboard
    a = 4.5 + s * (v * 50.0 - 1.0)  # ahead of its bow, inside its swept hull zone
    own = a * f + side * b * n
    psi = h + np.pi + dpsi  # about head-on to it
    enc, z, _ = _zones(other, own=tuple(own), psi=psi)
    if enc.situation != "overtaken":  # (a vessel from astern is answered by stepping aside)
        assert in_the_way([enc], [other], own, S, sweep=50.0, gap=6.0)  # holding: run down
    beside = own + side * 3.5 * n  # towards the near side, past the track's closure
    assert not z.contains(shapely.Point(beside))
    assert z.contains(shapely.Point(own - side * (b + 1.0) * n))  # the far side: closed
    assert z.contains(shapely.Point(other.position))
    # its track stays closed beyond the lane, towards it and away from it: the way out is
    # sideways, never on along its track
    for along in (max(a - 5.5, 0.0), a + 5.5):
        assert z.contains(shapely.Point(along * f))
    # farther ahead than two sweeps, or beside its track: no danger in holding, no lane
    for spot in ((a + 2 * v * 50.0 + 6.0) * f + side * b * n, a * f + side * 4.0 * n):
        enc, _ = assess(spot, psi, 0.1 * np.array([np.cos(psi), np.sin(psi)]), [other],
                        EncounterMemory(), S)  # fmt: skip
        assert _escape_lane(enc[0], other, spot, S, sweep=50.0, gap=6.0, width=2.74,
                            e_along=1.29) is None  # fmt: skip
        assert not in_the_way(enc, [other], spot, S, sweep=50.0, gap=6.0)


@given(st.floats(-np.pi, np.pi), st.floats(0.01, 0.05), st.floats(7.5, 12.0), st.floats(-1.0, 1.0))
def test_stopping_on_a_slow_vessel_s_track_is_unsafe_as_far_as_the_own_ship_runs(h, v, a, b):
    """A slow vessel coming along its track: where to stop (``sweeps``) looks as far ahead
    of it as the own ship runs in those sweeps (2 x 5 m here), not only as far as the
    vessel runs (0.5-2.5 m a sweep): stuck there, the own ship is run down as surely, only
    later. The escape lane's test (the default) counts the vessel's run; a vessel that does
    not move is in nobody's way."""
    other = MovingObstacle([0.0, 0.0], h, v)
    f = np.array([np.cos(h), np.sin(h)])
    n = np.array([-f[1], f[0]])
    own = (a + 1.25) * f + b * n  # ``a`` m ahead of its bow, on its track
    psi = h + np.pi  # about head-on to it

    def enc_at(p, vessel):
        return assess(p, psi, 0.1 * np.array([np.cos(psi), np.sin(psi)]), [vessel],
                      EncounterMemory(), S)[0]  # fmt: skip

    enc = enc_at(own, other)
    assert in_the_way(enc, [other], own, S, sweep=50.0, gap=6.0, sweeps=2.0)
    assert not in_the_way(enc, [other], own, S, sweep=50.0, gap=6.0)  # beyond its run
    far = (a + 1.25 + 10.0) * f + b * n  # past the own ship's two sweeps
    enc = enc_at(far, other)
    assert not in_the_way(enc, [other], far, S, sweep=50.0, gap=6.0, sweeps=2.0)
    moored = MovingObstacle([0.0, 0.0], h, 0.0)
    near = 4.5 * f + b * n  # just off its bow
    enc = enc_at(near, moored)
    assert not in_the_way(enc, [moored], near, S, sweep=50.0, gap=6.0, sweeps=HOLD_SWEEPS)


@given(st.floats(-0.3, 0.3), st.floats(5.0, 10.0), st.sampled_from([-1.0, 1.0]))
def test_whether_holding_is_safe_counts_a_vessel_from_astern_and_the_own_heading(dh, d, side):
    """A vessel coming up from astern (overtaken): the hold rule leaves it out (the own ship
    answers it by stepping aside), but holding in its way is unsafe all the same
    (``overtaken=True``). And an own ship beside a track, clear of it along the track, lies
    in it across the track (after a side step, as the path's tangent turns it)."""
    f = np.array([np.cos(dh), np.sin(dh)])
    other = MovingObstacle(-d * f, dh, 0.12)  # astern, on about the own course, at it
    enc, _ = assess([0, 0], 0.0, [0.1, 0.0], [other], EncounterMemory(), S)
    assert enc[0].situation == "overtaken"
    assert not in_the_way(enc, [other], [0, 0], S, sweep=50.0, gap=6.0)
    assert in_the_way(enc, [other], [0, 0], S, sweep=50.0, gap=6.0, overtaken=True)
    beside = other.position + d * f + side * 2.45 * np.array([-f[1], f[0]])
    enc, _ = assess(beside, 0.0, [0.1, 0.0], [other], EncounterMemory(), S)
    assert not in_the_way(enc, [other], beside, S, sweep=50.0, gap=6.0, overtaken=True,
                          heading=dh)  # fmt: skip
    assert in_the_way(enc, [other], beside, S, sweep=50.0, gap=6.0, overtaken=True,
                      heading=dh + np.pi / 2)  # fmt: skip


@given(st.floats(-np.pi, np.pi), st.floats(0.01, 0.05), st.floats(14.0, 20.0))
def test_where_to_stop_looks_further_ahead_than_the_escape_lane(h, v, a):
    """A hold lasts until the way opens: whether to stop on a slow vessel's track at all
    looks HOLD_SWEEPS (4) sweeps of the own run ahead, the escape lane two."""
    other = MovingObstacle([0.0, 0.0], h, v)
    f = np.array([np.cos(h), np.sin(h)])
    own = (a + 1.25) * f
    psi = h + np.pi
    enc, _ = assess(own, psi, 0.1 * np.array([np.cos(psi), np.sin(psi)]), [other],
                    EncounterMemory(), S)  # fmt: skip
    assert not in_the_way(enc, [other], own, S, sweep=50.0, gap=6.0)
    assert in_the_way(enc, [other], own, S, sweep=50.0, gap=6.0, sweeps=HOLD_SWEEPS)


def test_in_one_vessel_s_way_no_other_vessel_s_rule_zones_wall_off_the_way_out():
    """Rule 2(b): standing in a head-on vessel's way, the own ship's way out is not walled
    off by a crosser's rule zones (its track ahead, closed while the danger is away); the
    crosser's hull zone stays."""
    crosser = MovingObstacle([20.0, 20.0], -np.pi / 2, 0.1)  # from starboard, gives way
    head_on = MovingObstacle([9.0, 0.0], np.pi, 0.1)  # 9 m dead ahead, coming
    for vessels, danger in (([crosser], False), ([crosser, head_on], True)):
        enc, _ = assess([0, 0], 0.0, [0.1, 0.0], vessels, EncounterMemory(), S)
        assert enc[0].situation == "crossing-give-way" and enc[0].act
        assert in_the_way(enc, vessels, [0, 0], S, sweep=50.0, gap=6.0) == danger
        z = shapely.union_all(encounter_zones(enc, vessels, [0, 0], 0.0, S, sweep=50.0,
                                              gap=6.0))  # fmt: skip
        crossing_ahead = shapely.Point(20.0, -6.0)  # its track, well past its hull zone
        assert z.contains(crossing_ahead) != danger
        assert z.contains(shapely.Point(crosser.position))  # its hull, always


@given(st.floats(8.0, 30.0), st.floats(-3.0, 3.0), st.floats(-np.pi, np.pi))
def test_a_vessel_that_does_not_move_is_an_obstacle_not_an_encounter(x, y, h):
    """A moored vessel (speed below STILL): never a risk, no rule zones along a heading that
    says nothing of where it goes (they would never clear), only its footprint and hull
    zone; and it is in nobody's way."""
    moored = MovingObstacle([x, y], h, 0.0)
    enc, mem = assess([0, 0], 0.0, [0.1, 0.0], [moored], EncounterMemory(), S)
    assert not enc[0].risk and not mem.latched
    zones = encounter_zones(enc, [moored], [0, 0], 0.0, S, sweep=50.0, gap=6.0)
    z = shapely.union_all(zones)
    assert z.contains(shapely.Point(x, y))
    f = np.array([np.cos(h), np.sin(h)])
    assert not z.contains(shapely.Point(*(np.array([x, y]) + 12.0 * f)))  # no track zone
    at_bow = np.array([x, y]) + 4.0 * f
    enc, _ = assess(at_bow, h + np.pi, [0.0, 0.0], [moored], EncounterMemory(), S)
    assert not in_the_way(enc, [moored], at_bow, S, sweep=50.0, gap=6.0, overtaken=True,
                          sweeps=HOLD_SWEEPS)  # fmt: skip
