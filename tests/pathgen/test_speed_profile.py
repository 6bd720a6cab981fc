"""Curvature-aware speed profiles: limits held along the path, continuity at joints."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from autovoyage import InputError
from autovoyage.allocation import ThrustAllocator
from autovoyage.pathgen import StepwisePath, generate_path
from autovoyage.pathgen.speed_profile import SpeedLimits, _tangents, curvature, plan_profile
from autovoyage.symbolic import pathgen as sym
from autovoyage.vessel import CSADParameters

LIMITS = SpeedLimits.for_vessel(0.1)
SPEED, RATIO = sym.speed(), sym.speed_ratio()


@st.composite
def gentle_walks(draw):
    """Walks a DP vessel can follow at u_d: legs 4-8 m, turns up to 0.5 rad."""
    n = draw(st.integers(3, 6))
    heading = draw(st.floats(-np.pi, np.pi))
    points = [np.zeros(2)]
    for _ in range(n - 1):
        heading += draw(st.floats(-0.5, 0.5))
        points.append(points[-1] + draw(st.floats(4.0, 8.0)) * np.array([np.cos(heading),
                                                                          np.sin(heading)]))
    return np.array(points)


def _fly(path, u_d, dt=0.1):
    """March s with s' = v_s (RK2) and return t, psi_d, the speed and the curvature."""
    s, t, out = 0.0, 0.0, []
    while s < path.s_max - 1e-9:
        ref = path.reference(s, u_d)
        mid = path.reference(min(s + 0.5 * dt * ref.v_s, path.s_max), u_d)
        i, theta = path.locate(s)
        speed, kappa, _ = curvature(path.segments[i - 1].c, np.array([theta]))
        out.append((t, ref.eta_d[2], ref.v_s * np.linalg.norm(ref.eta_d_s[:2]), kappa[0]))
        s, t = s + dt * mid.v_s, t + dt
    return np.array(out).T


def test_limits_follow_the_thrust_capacity_with_the_margin():
    p = CSADParameters()
    cap = ThrustAllocator(p.thrusters).capacity()
    M = p.M()
    lim = SpeedLimits.for_vessel(0.1, margin=0.5)
    assert lim.a_max == pytest.approx(0.5 * cap.X_max / M[0, 0], rel=1e-12)
    assert lim.r_dot_max == pytest.approx(0.5 * cap.N_max / M[2, 2], rel=1e-12)
    assert lim.r_max == pytest.approx(0.5 * cap.Y_max / (M[0, 0] * 0.1), rel=1e-12)
    # the documented figures for margin 1/3 at 0.1 m/s
    assert (LIMITS.a_max, LIMITS.r_dot_max, LIMITS.r_max) == pytest.approx(
        (0.0229, 0.0410, 0.2247), abs=2e-4)
    with pytest.raises(InputError, match="margin"):
        SpeedLimits.for_vessel(0.1, margin=0.0)
    with pytest.raises(InputError, match="r_max"):
        SpeedLimits(0.1, -1.0, 0.1, 0.1)


@settings(max_examples=6, deadline=None)
@given(walk=gentle_walks())
def test_profile_holds_every_limit_along_the_flown_path(walk):
    path = generate_path(walk, limits=LIMITS, lam_cap=4.0)
    assert all(seg.slack == 0.0 for seg in path.segments)
    t, psi, u, kappa = _fly(path, LIMITS.u_d)
    r = np.gradient(psi, t)
    tol = 1.05  # finite differences and the LP's grid between its samples
    assert np.max(np.abs(u)) <= LIMITS.u_d * (1 + 1e-9)
    assert np.max(np.abs(r)) <= tol * LIMITS.r_max
    assert np.max(np.abs(np.gradient(r, t))) <= tol * LIMITS.r_dot_max + 2e-3
    assert np.max(np.abs(np.gradient(u, t))) <= tol * LIMITS.a_max + 2e-3
    np.testing.assert_allclose(r, kappa * u, atol=2e-3)  # r_d = kappa u


def test_a_sharp_turn_is_slowed_and_a_straight_line_is_not():
    straight = generate_path([[0, 0], [5, 0], [10, 0]], limits=LIMITS)
    for seg in straight.segments:
        np.testing.assert_allclose(seg.c[sym.FLOWN.start :], 1.0, atol=1e-12)
    turn = generate_path([[0, 0], [5, 0], [6, 3]], limits=LIMITS)
    c = turn.segments[1].c
    g = np.array([float(RATIO(c, th)[0]) for th in np.linspace(0, 1, 101)])
    assert np.min(g) < 0.6 and np.min(g) >= LIMITS.g_min - 1e-12 and np.max(g) <= 1 + 1e-12


@settings(max_examples=10, deadline=None)
@given(walk=gentle_walks(), theta=st.floats(0.0, 1.0))
def test_speed_assignment_is_u_d_g_and_its_theta_derivative_is_exact(walk, theta):
    c_sym, th_sym, u_sym = ca.SX.sym("c", sym.SEGMENT_SIZE), ca.SX.sym("th"), ca.SX.sym("u")
    v_s_sym = SPEED(c_sym, th_sym, u_sym, 0.0)[0]
    dv = ca.Function("dv", [c_sym, th_sym, u_sym], [ca.jacobian(v_s_sym, th_sym)])
    g_sym = RATIO(c_sym, th_sym)[0]
    dg = ca.Function("dg", [c_sym, th_sym], [ca.jacobian(g_sym, th_sym)])
    for seg in generate_path(walk, limits=LIMITS, lam_cap=4.0).segments:
        v_s, v_s_t, v_s_theta = (float(v) for v in SPEED(seg.c, theta, 0.1, 0.003))
        g, g_t = (float(v) for v in RATIO(seg.c, theta))
        speed = curvature(seg.c, np.array([theta]))[0][0]
        assert v_s * speed == pytest.approx(0.1 * g, rel=1e-12)  # eq. 7.13 with u_d g
        assert v_s_t * speed == pytest.approx(0.003 * g, rel=1e-12)  # eq. 7.14
        assert v_s_theta == pytest.approx(float(dv(seg.c, theta, 0.1)), rel=1e-9, abs=1e-12)
        assert g_t == pytest.approx(float(dg(seg.c, theta)), rel=1e-9, abs=1e-12)


@settings(max_examples=10, deadline=None)
@given(walk=gentle_walks())
def test_v_s_and_its_derivatives_are_continuous_across_joints(walk):
    path = generate_path(walk, limits=LIMITS, lam_cap=4.0)
    for prev, nxt in zip(path.segments, path.segments[1:], strict=False):
        end = [float(v) for v in SPEED(prev.c, 1.0, 0.1, 0.0)]
        start = [float(v) for v in SPEED(nxt.c, 0.0, 0.1, 0.0)]
        np.testing.assert_allclose(end, start, rtol=0, atol=1e-9)


def test_unreachable_limits_report_their_slack():
    # A right angle over a 1 m chord after a 5 m one: it starts at u_d and cannot slow down
    # in time within a_max, so the plan breaks the limits and says by how much.
    path = generate_path([[0, 0], [5, 0], [5, 1]], limits=LIMITS)
    assert path.segments[1].slack > 0.1
    plan = plan_profile(path.segments[1].c, LIMITS)
    assert plan.slack == pytest.approx(path.segments[1].slack)


def _lateral_step(replan_from=None):
    """A 4.78 m leg, then a 1 m step across it (a BINN move to the next row)."""
    path = generate_path([[0.0, 12.0], [4.5, 13.6]], limits=LIMITS)
    path.extend([4.6, 14.6], replan_from=replan_from)
    return path


@given(theta0=st.floats(0.55, 0.95))
@settings(max_examples=10, deadline=None)
def test_replanning_the_flown_segment_is_bumpless(theta0):
    # Where the path point is when the profile is replanned, v_s and v_s^s (which the law
    # feeds forward) are what they were: the switch does not kick the vessel.
    before = generate_path([[0.0, 12.0], [4.5, 13.6]], limits=LIMITS)
    after = _lateral_step(replan_from=theta0)
    for u_d_dot in (0.0, 0.01):
        a = before.reference(theta0, 0.1, u_d_dot)
        b = after.reference(theta0, 0.1, u_d_dot)
        np.testing.assert_allclose([b.v_s, b.v_s_t, b.v_s_s], [a.v_s, a.v_s_t, a.v_s_s],
                                   rtol=0, atol=1e-9)
    left = [float(v) for v in SPEED(after.segments[0].c, 1.0, 0.1, 0.0)]  # and at the joint
    right = [float(v) for v in SPEED(after.segments[1].c, 0.0, 0.1, 0.0)]
    np.testing.assert_allclose(left, right, rtol=0, atol=1e-9)


def test_planning_one_decision_ahead_slows_down_before_a_hard_turn():
    # Planned alone the step across starts at u_d and cannot slow down in time; planned from
    # 1 m before its start (where the next waypoint is decided) it keeps every limit, by
    # arriving at the joint slower than u_d.
    late = _lateral_step()
    early = _lateral_step(replan_from=0.79)
    assert late.segments[1].slack > 0.1
    assert early.segments[1].slack == 0.0 and early.segments[0].slack == 0.0
    assert float(RATIO(early.segments[0].c, 1.0)[0]) < 0.95


@given(st.lists(st.tuples(st.floats(1.0, 4.0), st.floats(-2.0, 2.0)), min_size=2, max_size=5),
       st.floats(0.0, 0.9))  # fmt: skip
def test_extend_after_preview_is_the_previewed_segment_planned_once(steps, replan):
    from autovoyage.pathgen import speed_profile, stepwise

    walk = np.cumsum([[0.0, 0.0], *steps], axis=0)
    fresh, reused = (StepwisePath(walk[0], limits=LIMITS, lam_cap=4.0) for _ in range(2))
    calls = {"n": 0}

    def counted(f):
        def planned(*a, **k):
            calls["n"] += 1
            return f(*a, **k)
        return planned

    for i, q in enumerate(walk[1:]):
        r = None if i == 0 else replan
        try:
            expected = fresh.extend(q, replan_from=r)
        except InputError:  # a turn the path cannot make: the preview refuses it alike
            with pytest.raises(InputError):
                reused.preview(q, replan_from=r)
            return
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(stepwise, "plan_profiles", counted(speed_profile.plan_profiles))
            mp.setattr(stepwise, "plan_profile", counted(speed_profile.plan_profile))
            before = calls["n"]
            seen = reused.preview(q, replan_from=r)
            after_preview = calls["n"]
            got = reused.extend(q, replan_from=r)
            assert calls["n"] == after_preview  # extend did not plan again
            assert after_preview > before  # the preview planned (a replan may fall back)
        assert got is seen
        np.testing.assert_array_equal(got.c, expected.c)
        np.testing.assert_array_equal(reused.segments[-1].c, fresh.segments[-1].c)
        if len(fresh.segments) > 1:  # the replanned previous segment is the same too
            np.testing.assert_array_equal(reused.segments[-2].c, fresh.segments[-2].c)


def test_a_preview_made_before_an_extend_is_built_again_from_the_new_end():
    path = StepwisePath([0.0, 0.0], limits=LIMITS, lam_cap=4.0)
    path.extend([3.0, 0.0])
    early = path.preview([6.0, 1.0], replan_from=0.5)
    path.extend([5.0, -1.0], replan_from=0.5)
    later = path.preview([6.0, 1.0], replan_from=0.5)
    assert later is not early
    np.testing.assert_array_equal(later.q0, [5.0, -1.0])  # from the path's new end
    path.lam_cap = 2.0  # a public setting the build reads: no stale segment either
    assert path.preview([6.0, 1.0], replan_from=0.5) is not later


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3), min_size=42, max_size=42),
       st.lists(st.floats(0.0, 1.0), min_size=1, max_size=50))
def test_tangents_are_numpy_s_polyder_and_polyval_bit_for_bit(c, theta):
    """The segment's theta derivatives are the numbers numpy's polynomial routines give,
    exactly (the speed profiles, and so every voyage, unchanged)."""
    from numpy.polynomial import polynomial as npoly

    c, theta = np.array(c), np.array(theta)
    a, b = c[: sym.ORDER + 1], c[sym.ORDER + 1 : 2 * sym.ORDER + 2]
    for j, (x, y) in zip((1, 2, 3), _tangents(c, theta), strict=True):
        assert np.array_equal(x, npoly.polyval(theta, npoly.polyder(a, j)))
        assert np.array_equal(y, npoly.polyval(theta, npoly.polyder(b, j)))
