"""The hull swept along a segment: covers the outline at every theta, exact clearance on a line."""

import numpy as np
import pytest
import shapely
from hypothesis import assume, given
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon, box

from autovoyage import InputError
from autovoyage.codegen.load import call
from autovoyage.pathgen import StepwisePath, hull_clearance, swept_hull
from autovoyage.pathgen.sweep import SWEEP_STEP
from autovoyage.vessel import CSADParameters
from autovoyage.vessel.outline import hull_outline

HULL = CSADParameters().hull
HALF_L, HALF_B = HULL.length_pp / 2, HULL.beam / 2


def _outline(segment, theta):
    p = call("path_point", "c", segment.c, theta)[0]
    psi = call("path_heading", "c", segment.c, theta)[0][0]
    return Polygon(hull_outline([p[0], p[1], psi]).T)


@st.composite
def second_segments(draw):
    """A path's second segment: after a straight first leg, a turn below 150 degrees.

    Legs as short as a BINN cell (1 m) with lambda up to 1: the sharpest segments a local
    planner asks for.
    """
    origin = np.array(draw(st.tuples(st.floats(-50, 50), st.floats(-50, 50))))
    heading = draw(st.floats(-np.pi, np.pi))
    turn = draw(st.floats(-2.6, 2.6))
    l1, l2 = draw(st.floats(1.0, 8.0)), draw(st.floats(1.0, 8.0))
    lam = draw(st.floats(0.2, 1.0))
    q1 = origin + l1 * np.array([np.cos(heading), np.sin(heading)])
    q2 = q1 + l2 * np.array([np.cos(heading + turn), np.sin(heading + turn)])
    path = StepwisePath(origin, lam=lam, heading=heading)
    path.extend(q1)
    try:
        return path.preview(q2)
    except InputError:  # a cusp the path generator refuses: not a segment to sweep
        assume(False)


@given(segment=second_segments(), samples=st.integers(2, 40))
def test_swept_hull_contains_every_sampled_outline(segment, samples):
    area = swept_hull(segment, samples=samples).buffer(1e-9)
    for theta in np.linspace(0.0, 1.0, samples):
        assert area.covers(_outline(segment, theta))


@given(segment=second_segments(), thetas=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=8))
def test_swept_hull_covers_the_outline_between_samples(segment, thetas):
    # The continuity claim: with the default samples no hull point moves more than
    # SWEEP_STEP between two of them, so the outline at any theta lies within SWEEP_STEP / 2
    # of the union; on these segments (the sharpest a BINN asks for) the miss is centimetres.
    area = swept_hull(segment)
    for theta in thetas:
        outline = _outline(segment, theta)
        assert area.buffer(SWEEP_STEP / 2).covers(outline)
        corners = shapely.points(np.asarray(outline.exterior.coords))
        assert float(np.max(shapely.distance(area, corners))) < 0.03  # m


@given(
    origin=st.tuples(st.floats(-50, 50), st.floats(-50, 50)),
    heading=st.floats(-np.pi, np.pi),
    length=st.floats(1.0, 20.0),
    offset=st.floats(0.3, 5.0),
)
def test_clearance_of_a_straight_segment_is_the_hand_computed_distance(
    origin, heading, length, offset
):
    # A path's first segment runs along its chord at constant heading: the sweep is the hull
    # stretched by the chord. A point abeam of mid-chord is offset - B/2 from its side; a
    # point ahead on the track is offset from the bow point at the end; one astern is offset
    # from the flat stern at the start.
    o = np.array(origin)
    t = np.array([np.cos(heading), np.sin(heading)])
    n = np.array([-t[1], t[0]])
    segment = StepwisePath(o, heading=heading).preview(o + length * t)
    abeam = Point(o + 0.5 * length * t + offset * n)
    ahead = Point(o + (length + HALF_L + offset) * t)
    astern = Point(o - (HALF_L + offset) * t)
    assert hull_clearance(segment, [abeam]) == pytest.approx(offset - HALF_B, abs=1e-9)
    assert hull_clearance(segment, [ahead]) == pytest.approx(offset, abs=1e-9)
    assert hull_clearance(segment, [astern]) == pytest.approx(offset, abs=1e-9)
    assert hull_clearance(segment, [ahead, abeam, astern]) == pytest.approx(
        min(offset - HALF_B, offset), abs=1e-9
    )
    # exact, not just close: the area is the stretched hexagon, the bow triangle included
    area = swept_hull(segment).area
    expected = HULL.beam * (length + 1.7 * HALF_L) + 0.5 * HULL.beam * 0.3 * HALF_L
    assert area == pytest.approx(expected, rel=1e-9)


def test_clearance_is_zero_on_contact_and_infinite_without_obstacles():
    segment = StepwisePath([0.0, 0.0]).preview([10.0, 0.0])
    assert hull_clearance(segment, [box(4.0, -1.0, 6.0, 0.0)]) == 0.0
    assert hull_clearance(segment, box(4.0, -1.0, 6.0, 0.0)) == 0.0  # one geometry
    assert hull_clearance(segment, [None, Polygon()]) == np.inf


def test_backends_sweep_the_same_area():
    path = StepwisePath([0.0, 0.0])
    path.extend([4.0, 0.0])
    segment = path.preview([5.0, 1.0])
    c_area, ca_area = swept_hull(segment), swept_hull(segment, backend="casadi")
    assert c_area.symmetric_difference(ca_area).area < 1e-9


def test_a_longer_hull_sweeps_a_larger_area():
    segment = StepwisePath([0.0, 0.0]).preview([10.0, 0.0])
    longer = CSADParameters(hull=type(HULL)(length_pp=2 * HULL.length_pp))
    assert swept_hull(segment, params=longer).area > swept_hull(segment).area


@pytest.mark.parametrize(
    ("call_", "match"),
    [
        (lambda s: swept_hull(s, samples=1), r"`samples` must be an integer >= 2, got 1"),
        (lambda s: swept_hull(s, samples=2.5), r"`samples` must be an integer >= 2, got 2.5"),
        (lambda s: swept_hull(s, backend="fortran"), r"`backend` must be 'c' or 'casadi'"),
        (lambda s: swept_hull("segment"), r"`segment` must be a PathSegment, got 'segment'"),
        (lambda s: hull_clearance(s, [(1.0, 2.0)]), r"obstacle 0 must be a shapely geometry"),
    ],
)
def test_bad_arguments_raise_clear_errors(call_, match):
    segment = StepwisePath([0.0, 0.0]).preview([10.0, 0.0])
    with pytest.raises(InputError, match=match):
        call_(segment)


@given(second_segments(), st.lists(st.tuples(st.floats(-15, 15), st.floats(-15, 15),
                                             st.floats(0.1, 4.0)), min_size=1, max_size=4))
def test_clearance_is_the_distance_from_the_swept_area(segment, discs):
    """hull_clearance, measured piece by piece, equals the distance from the whole swept
    area (the union) to the obstacles, to 1e-9."""
    obstacles = [Point(x, y).buffer(r, 8) for x, y, r in discs]
    area = swept_hull(segment)
    expected = min(area.distance(o) for o in obstacles)
    assert hull_clearance(segment, obstacles) == pytest.approx(expected, abs=1e-9)
