"""Stepwise C^3 path: boundary conditions, continuity at joints, heading and speed."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from autovoyage import InputError
from autovoyage.pathgen import StepwisePath, generate_path
from autovoyage.symbolic import pathgen as sym

POINT, HEADING, SPEED = sym.path_point(), sym.heading(), sym.speed()


def _point(c, theta):
    return [np.array(o).ravel() for o in POINT(c, theta)]


@st.composite
def waypoint_walks(draw, max_points=9):
    """Random walks: legs 1.5-30 m, turns below 150 degrees (no reversal)."""
    n = draw(st.integers(2, max_points))
    origin = np.array(draw(st.tuples(st.floats(-500, 500), st.floats(-500, 500))))
    heading = draw(st.floats(-np.pi, np.pi))
    points = [origin]
    for _ in range(n - 1):
        heading += draw(st.floats(-2.6, 2.6))
        length = draw(st.floats(1.5, 30.0))
        points.append(points[-1] + length * np.array([np.cos(heading), np.sin(heading)]))
    return np.array(points)


def _path_or_refusal(walk, **kwargs):
    """The path through ``walk``, or None where it is refused for a cusp (a clear error).

    With lambda proportional to the chord a sharp turn after a long chord makes the next
    short segment double back; the path then refuses it with an InputError that says so.
    """
    try:
        return generate_path(walk, **kwargs)
    except InputError as exc:
        assert "reverses direction" in str(exc) or "turns through" in str(exc), exc
        return None


@given(walk=waypoint_walks(), lam=st.floats(0.2, 1.0), rule=st.sampled_from(["chord", "fixed"]))
def test_segments_meet_their_conditions_7_3_to_7_7(walk, lam, rule):
    path = _path_or_refusal(walk, lam=lam, lam_rule=rule)
    assume(path is not None)
    prev = None
    for seg in path.segments:
        chord = seg.qt - seg.q0
        unit = chord / np.linalg.norm(chord)
        # the lambda rule: proportional to the chord, or fixed (the thesis)
        expected_lam = lam * np.linalg.norm(chord) if rule == "chord" else lam
        assert seg.lam == pytest.approx(expected_lam, rel=1e-14)
        # Positions hold to 1e-12 of the coordinates, derivatives to 1e-12 of the segment's
        # largest derivative coefficient (its rounding).
        pos_scale = max(np.max(np.abs(walk)), 1.0)
        coeffs = np.r_[seg.c[1:8], seg.c[9:16]]
        scale = max(np.max(np.abs(coeffs)), 1.0)
        p0, d0, dd0, ddd0 = _point(seg.c, 0.0)
        p1, d1, dd1, ddd1 = _point(seg.c, 1.0)
        np.testing.assert_allclose(p0, seg.q0, atol=1e-12 * pos_scale)  # eq. 7.3
        np.testing.assert_allclose(p1, seg.qt, atol=1e-12 * pos_scale)
        if prev is None:  # eq. 7.4: along the chord (unit length in the thesis)
            first = seg.lam if rule == "chord" else 1.0
            np.testing.assert_allclose(d0, first * unit, atol=1e-12 * scale)
        else:  # eq. 7.5: the previous segment's lambda times the unit tangent at q_0,i
            assert np.linalg.norm(d0) == pytest.approx(prev.lam, rel=1e-12)
        np.testing.assert_allclose(d1, seg.lam * unit, atol=1e-12 * scale)
        for v in (dd0, dd1, ddd0, ddd1):  # eq. 7.6-7.7
            np.testing.assert_allclose(v, 0.0, atol=1e-12 * scale)
        prev = seg


@given(walk=waypoint_walks())
def test_path_is_c3_and_heading_continuous_at_every_joint(walk):
    path = _path_or_refusal(walk)
    assume(path is not None)
    jumps = path.joint_jumps()
    assert np.all(jumps[:4] < 1e-9), jumps  # p, p', p'', p''' relative to the spread
    assert jumps[4] < 1e-12  # psi_d, rad


@given(walk=waypoint_walks(max_points=5), theta=st.floats(0.02, 0.98))
def test_heading_derivatives_agree_with_central_differences(walk, theta):
    path = _path_or_refusal(walk)
    assume(path is not None)
    for seg in path.segments:
        psi, psi_t, psi_tt = (float(v) for v in HEADING(seg.c, theta))
        h = 1e-5
        psi_p, psi_t_p, _ = (float(v) for v in HEADING(seg.c, theta + h))
        psi_m, psi_t_m, _ = (float(v) for v in HEADING(seg.c, theta - h))
        assert psi_t == pytest.approx((psi_p - psi_m) / (2 * h), rel=1e-5, abs=1e-6)
        assert psi_tt == pytest.approx((psi_t_p - psi_t_m) / (2 * h), rel=1e-4, abs=1e-5)


def test_heading_derivatives_equal_automatic_differentiation():
    # eq. 7.11-7.12 as corrected, against CasADi's derivatives of psi_d = eq. 7.10.
    c, theta = ca.SX.sym("c", sym.SEGMENT_SIZE), ca.SX.sym("theta")
    psi, psi_t, psi_tt = HEADING(c, theta)
    d_psi = ca.jacobian(psi, theta)
    dd_psi = ca.jacobian(d_psi, theta)
    check = ca.Function("check", [c, theta], [psi_t - d_psi, psi_tt - dd_psi])
    rng = np.random.default_rng(11)
    for _ in range(200):
        e1, e2 = (float(v) for v in check(rng.normal(size=sym.SEGMENT_SIZE), rng.uniform()))
        assert abs(e1) < 1e-9 and abs(e2) < 1e-7


@given(walk=waypoint_walks(max_points=4), theta=st.floats(0.0, 1.0), u_d=st.floats(0.01, 0.3))
def test_speed_assignment_moves_the_path_point_at_u_d(walk, theta, u_d):
    path = _path_or_refusal(walk)
    assume(path is not None)
    for seg in path.segments:
        v_s, v_s_t, v_s_theta = (float(v) for v in SPEED(seg.c, theta, u_d, 0.002))
        _, d1, d2, _ = _point(seg.c, theta)
        assert v_s * np.linalg.norm(d1) == pytest.approx(u_d, rel=1e-12)  # eq. 7.13
        assert v_s_t * np.linalg.norm(d1) == pytest.approx(0.002, rel=1e-12)  # eq. 7.14
        assert v_s_theta == pytest.approx(float(DV_S(seg.c, theta, u_d)), rel=1e-8, abs=1e-10)


def _dv_s_dtheta():
    c, theta, u_d = ca.SX.sym("c", sym.SEGMENT_SIZE), ca.SX.sym("theta"), ca.SX.sym("u_d")
    v_s = SPEED(c, theta, u_d, 0.0)[0]
    return ca.Function("dv_s", [c, theta, u_d], [ca.jacobian(v_s, theta)])


DV_S = _dv_s_dtheta()  # eq. 7.15 checked against CasADi's derivative of eq. 7.13


def test_stepwise_extension_equals_batch_generation():
    walk = np.array([[0, 0], [10, 1], [14, 9], [8, 16], [9, 25]], float)
    online = StepwisePath(walk[0], backend="casadi")
    for q in walk[1:]:
        online.extend(q)
    batch = generate_path(walk, backend="c")
    for a, b in zip(online.segments, batch.segments, strict=True):
        np.testing.assert_allclose(a.c, b.c, rtol=1e-12, atol=1e-12)


def test_handover_between_global_legs_is_bumpless():
    # Local waypoints of one leg, then of the next leg (a 60-degree turn at the global
    # waypoint): the joint at the global waypoint is as smooth as any other.
    leg1 = np.column_stack([np.linspace(0, 20, 6), np.zeros(6)])
    turn = np.array([np.cos(np.pi / 3), np.sin(np.pi / 3)])
    leg2 = leg1[-1] + np.outer(np.linspace(4, 20, 5), turn)
    path = generate_path(np.vstack([leg1, leg2]))
    assert np.all(path.joint_jumps()[:4] < 1e-12)
    s = np.linspace(0, path.s_max, 4000)
    refs = [path.reference(x) for x in s]
    assert np.all(np.isfinite([r.eta_d for r in refs]))
    assert np.max(np.abs(np.diff([r.eta_d[2] for r in refs]))) < 0.05  # no heading jump


def test_heading_unwraps_from_the_vessel_heading_and_never_jumps_by_2pi():
    # A path that circles twice: psi_d keeps increasing past 2 pi.
    angles = np.linspace(0, 4 * np.pi, 17)
    circle = 10 * np.column_stack([np.sin(angles), 1 - np.cos(angles)])
    path = generate_path(circle, heading=2 * np.pi)
    psi = path.sample(20)["psi"]
    first_chord = circle[1] - circle[0]
    assert psi[0] == pytest.approx(2 * np.pi + np.arctan2(first_chord[1], first_chord[0]))
    assert np.max(np.abs(np.diff(psi))) < 0.5 and psi[-1] > psi[0] + 3.5 * np.pi


def test_huge_coordinates_keep_continuity_and_no_nan():
    offset = np.array([1e7, -3e6])
    walk = offset + np.array([[0, 0], [10, 0], [18, 6], [20, 16]], float)
    path = generate_path(walk)
    assert np.all(path.joint_jumps()[:4] < 1e-9)
    ref = path.reference(1.5)
    assert np.all(np.isfinite(ref.eta_d)) and np.isfinite(ref.v_s)


def test_short_segment_next_to_long_ones_is_fine_or_refused_clearly():
    ok = generate_path([[0, 0], [20, 0], [21.0, 0.5], [40, 5]], lam=0.5, lam_rule="fixed")
    assert np.all(ok.joint_jumps()[:4] < 1e-9)
    with pytest.raises(InputError, match=r"chord 0\.05 m, lam 0\.5\) reverses direction"):
        generate_path([[0, 0], [20, 0], [20.05, 0.0], [40, 0]], lam=0.5, lam_rule="fixed")


@pytest.mark.parametrize(
    ("waypoints", "match"),
    [
        ([[0, 0], [10, 0], [10, 0]], r"waypoint 3 \(10, 0\) coincides with waypoint 2"),
        ([[0, 0], [10, 0], [0, 0]], r"to waypoint 3 \(chord 10 m, lam 10\) reverses direction"),
        ([[0, 0], [np.nan, 1.0]], r"`q` must be a finite point"),
        ([[0, 0]], r"`waypoints` must have shape \(n >= 2, 2\)"),
    ],
)
def test_degenerate_waypoints_raise_clear_errors(waypoints, match):
    with pytest.raises(InputError, match=match):
        generate_path(np.array(waypoints, dtype=float))


def test_locate_is_the_hybrid_parametrisation_8_41():
    path = generate_path([[0, 0], [10, 0], [10, 10], [0, 10]])
    assert path.locate(0.0) == (1, 0.0)
    assert path.locate(1.25) == (2, 0.25)
    assert path.locate(3.0) == (3, 1.0)  # the end of the last segment
    assert path.locate(7.0) == (3, 1.0)  # clamped
    with pytest.raises(InputError, match="`s` must be finite"):
        path.locate(np.nan)


def test_guidance_moves_s_at_v_s_on_the_path_and_faster_when_ahead():
    g = sym.guidance()
    eta_d, eta_d_s = np.array([1.0, 2.0, 0.3]), np.array([3.0, 4.0, 0.1])
    assert float(g(eta_d, eta_d, eta_d_s, 0.05, 0.2)) == pytest.approx(0.05)
    ahead = eta_d + 0.1 * eta_d_s / np.linalg.norm(eta_d_s)
    assert float(g(ahead, eta_d, eta_d_s, 0.05, 0.2)) == pytest.approx(0.05 + 0.2 * 0.1)
    assert float(g(ahead, eta_d, eta_d_s, 0.05, 0.0)) == pytest.approx(0.05)  # mu = 0


@given(waypoint_walks(max_points=6), st.integers(2, 40), st.sampled_from(["c", "casadi"]))
def test_sample_is_the_path_point_and_heading_at_each_theta(walk, per_segment, backend):
    """The batched sample (one mapped call per segment) equals the symbolic path point and
    heading evaluated point by point, to 1e-12; the curvature is psi_t / |p_t|."""
    path = _path_or_refusal(walk, backend=backend)
    assume(path is not None)
    got = path.sample(per_segment)
    segs = path.segments
    k = 0
    for seg in segs:
        for theta in np.linspace(0, 1, per_segment, endpoint=seg is segs[-1]):
            p, p1, _, _ = _point(seg.c, theta)
            psi, psi_t, _ = (float(o) for o in HEADING(seg.c, theta))
            assert got["s"][k] == seg.index - 1 + theta
            np.testing.assert_allclose(got["p"][:, k], p, rtol=1e-12, atol=1e-9)
            assert got["psi"][k] == pytest.approx(psi, abs=1e-12)
            assert got["curvature"][k] == pytest.approx(psi_t / np.linalg.norm(p1), rel=1e-9,
                                                        abs=1e-12)  # fmt: skip
            k += 1
    assert k == got["s"].size == got["p"].shape[1]
