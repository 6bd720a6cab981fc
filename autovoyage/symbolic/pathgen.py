"""Stepwise C^3 path segments (thesis ch. 7.2) and the guidance law (ch. 8.3) in CasADi.

A segment i is a 7th-order polynomial in theta in [0, 1] per coordinate,
x_i(theta) = sum_k a_k theta^k, y_i(theta) = sum_k b_k theta^k, whose coefficients solve the
eight conditions 7.3-7.7: position at both ends, slope at both ends, and second and third
derivatives zero at both ends. The 8 x 8 system is constant, so it is solved once here and
each segment costs one constant 8 x 4 matrix product per coordinate.

Coefficients travel as one vector ``c`` of 42 numbers: [a_0..a_7, b_0..b_7, psi0, theta_s,
g_0..g_11, h_0..h_11], where psi0 is the unwrapped heading of the segment's start tangent
(the unwrap offset, kept with the segment so that psi_d is continuous across segments), and
theta_s, g and h describe the segment's speed profile u(theta) / u_d (:func:`speed_ratio`):
the Bernstein polynomial g on [0, theta_s) and h, in tau = (theta - theta_s) / (1 - theta_s),
on [theta_s, 1]. A profile is planned when its segment is added (theta_s = 0, h = g) and may
be replanned once, when the next segment is added while the path point is at theta_s: g is
then what was flown, h what is to come, and they meet with equal value and slope.

The speed assignment generalises eq. 7.13-7.15 from a constant u_d to u_d g(theta): the point
moves at u_d on straight parts and slower where the curvature would ask the hull for more yaw
rate, yaw acceleration or surge deceleration than it has (``autovoyage.pathgen.speed_profile``
plans g per segment). g = 1 everywhere is the thesis' assignment; g and g' continuous across
a joint keep v_s and v_s^s continuous there (|p^theta| = lambda on both sides).
"""

from __future__ import annotations

from fractions import Fraction
from math import comb

import casadi as ca
import numpy as np

__all__ = [
    "GEOMETRY_SIZE",
    "ORDER",
    "PROFILE_DEGREE",
    "SEGMENT_SIZE",
    "THETA_S",
    "FLOWN",
    "AHEAD",
    "boundary_inverse",
    "boundary_matrix",
    "gradient_update",
    "guidance",
    "heading",
    "path_point",
    "reference",
    "segment",
    "speed",
    "speed_ratio",
    "window_reference",
]

ORDER = 7
GEOMETRY_SIZE = 2 * (ORDER + 1) + 1  # a (8), b (8), psi0
PROFILE_DEGREE = 11  # Bernstein degree of the speed profile g(theta)
THETA_S = GEOMETRY_SIZE  # index of theta_s, where the replanned profile starts
FLOWN = slice(THETA_S + 1, THETA_S + 1 + PROFILE_DEGREE + 1)  # g: the profile before theta_s
AHEAD = slice(FLOWN.stop, FLOWN.stop + PROFILE_DEGREE + 1)  # h: the profile from theta_s on
SEGMENT_SIZE = AHEAD.stop  # geometry (17), theta_s, g (12), h (12)


def boundary_matrix() -> np.ndarray:
    """Return the conditions 7.3-7.7 as a matrix acting on a segment's coefficients.

    Returns
    -------
    numpy.ndarray (8, 8)
        Rows d^j/dtheta^j of [1, theta, ..., theta^7] at theta = 0 and 1, j = 0..3, in the
        order p(0), p(1), p'(0), p'(1), p''(0), p''(1), p'''(0), p'''(1).
    """
    k = np.arange(ORDER + 1)
    rows = []
    for j in range(4):
        falling = np.array([np.prod(np.arange(kk - j + 1, kk + 1)) if kk >= j else 0 for kk in k])
        at0 = np.where(k == j, falling, 0.0)
        at1 = falling.astype(float)
        rows += [at0, at1]
    return np.array(rows, dtype=float)


def boundary_inverse() -> np.ndarray:
    """Return the exact inverse of :func:`boundary_matrix` (Gauss-Jordan in fractions).

    Returns
    -------
    numpy.ndarray (8, 8)
        Its entries are small rationals, exact in binary floating point, so the solved
        conditions hold to rounding (a floating-point inverse would carry the matrix's
        condition, 5e4).
    """
    n = ORDER + 1
    rows = [[Fraction(int(v)) for v in r] + [Fraction(int(i == j)) for j in range(n)]
            for i, r in enumerate(boundary_matrix())]  # fmt: skip
    for col in range(n):
        pivot = next(r for r in range(col, n) if rows[r][col] != 0)
        rows[col], rows[pivot] = rows[pivot], rows[col]
        rows[col] = [v / rows[col][col] for v in rows[col]]
        for r in range(n):
            if r != col and rows[r][col] != 0:
                factor = rows[r][col]
                rows[r] = [a - factor * b for a, b in zip(rows[r], rows[col], strict=True)]
    return np.array([[float(v) for v in r[n:]] for r in rows])


def segment(*, sym: type = ca.SX) -> ca.Function:
    """Coefficients of one segment from its boundary conditions, eq. 7.3-7.7.

    Parameters
    ----------
    sym : {casadi.SX, casadi.MX}
        Symbol type of the chord, slopes and lambda.

    Returns
    -------
    casadi.Function ``path_segment``
        Inputs ``q0`` (2) start waypoint, ``qt`` (2) end waypoint (m, NED), ``slope0`` (2)
        start slope p^theta(0) (lambda T_0 in eq. 7.5; the unit chord for the first segment,
        eq. 7.4), ``lam`` (1) lambda, ``psi0`` (1) unwrapped heading of ``slope0`` (rad).
        Output ``c`` (42): [a; b; psi0; theta_s; g; h], with end slope lambda times the unit
        chord and the constant speed profile (theta_s = 0, g = h = 1).
    """
    q0, qt, slope0 = sym.sym("q0", 2), sym.sym("qt", 2), sym.sym("slope0", 2)
    lam, psi0 = sym.sym("lam"), sym.sym("psi0")
    chord = qt - q0
    slope1 = lam * chord / ca.norm_2(chord)  # eq. 7.5, end slope
    inverse = ca.DM(boundary_inverse())  # the 8 x 8 conditions, solved once
    zeros = ca.DM.zeros(4)
    coeffs = []
    for d in range(2):
        # eq. 7.3 (positions), 7.4-7.5 (slopes), 7.6-7.7 (2nd, 3rd derivatives zero), solved
        # relative to q0 so that the chord, not the absolute position, sets the rounding.
        rhs = ca.vertcat(0, chord[d], slope0[d], slope1[d], zeros)
        coeffs.append(inverse @ rhs + ca.vertcat(q0[d], ca.DM.zeros(ORDER)))
    # The profile starts as the thesis' constant speed, g = 1; a planner may replace it.
    ones = ca.DM.ones(PROFILE_DEGREE + 1)
    c = ca.vertcat(coeffs[0], coeffs[1], psi0, 0.0, ones, ones)
    return ca.Function(
        "path_segment", [q0, qt, slope0, lam, psi0], [c],
        ["q0", "qt", "slope0", "lam", "psi0"], ["c"],
    )  # fmt: skip


def _derivatives(c: ca.SX, theta: ca.SX) -> list[ca.SX]:
    """[p, p^theta, p^theta2, p^theta3] of the segment, each (2,), eq. 7.8-7.9."""
    out = []
    for j in range(4):
        basis = []
        for k in range(ORDER + 1):
            factor = float(np.prod(np.arange(k - j + 1, k + 1))) if k >= j else 0.0
            basis.append(factor * theta ** max(k - j, 0) if k >= j else 0.0)
        row = ca.horzcat(*basis)
        out.append(ca.vertcat(row @ c[0 : ORDER + 1], row @ c[ORDER + 1 : 2 * ORDER + 2]))
    return out


def path_point(*, sym: type = ca.SX) -> ca.Function:
    """Desired position and its theta-derivatives up to order 3, eq. 7.8-7.9.

    Parameters
    ----------
    sym : {casadi.SX, casadi.MX}
        Symbol type of c and theta.

    Returns
    -------
    casadi.Function ``path_point``
        Inputs ``c`` (42), ``theta`` (1). Outputs ``p``, ``p_t``, ``p_tt``, ``p_ttt`` (2 each).
    """
    c, theta = sym.sym("c", SEGMENT_SIZE), sym.sym("theta")
    p, p1, p2, p3 = _derivatives(c, theta)
    return ca.Function(
        "path_point", [c, theta], [p, p1, p2, p3], ["c", "theta"], ["p", "p_t", "p_tt", "p_ttt"]
    )


def _heading(c: ca.SX, p1: ca.SX, p2: ca.SX, p3: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
    """psi_d, psi_d^theta, psi_d^theta2: eq. 7.10-7.12 with their typos corrected.

    Eq. 7.10 with a four-quadrant angle measured from the segment's start tangent t0 =
    (a_1, b_1) and added to its unwrapped heading psi0, so psi_d is continuous inside the
    segment (the tangent turns less than pi in a segment without a cusp) and across joints.
    Eq. 7.12's denominators are (x')^2 + (y')^2, squared in the second term.
    """
    x1, y1, x2, y2, x3, y3 = p1[0], p1[1], p2[0], p2[1], p3[0], p3[1]
    t0x, t0y, psi0 = c[1], c[ORDER + 2], c[2 * ORDER + 2]
    psi = psi0 + ca.atan2(t0x * y1 - t0y * x1, t0x * x1 + t0y * y1)  # eq. 7.10
    speed2 = x1**2 + y1**2
    cross = x1 * y2 - x2 * y1
    psi_t = cross / speed2  # eq. 7.11
    psi_tt = (x1 * y3 - x3 * y1) / speed2 - 2 * cross * (x1 * x2 + y1 * y2) / speed2**2  # 7.12
    return psi, psi_t, psi_tt


def heading(*, sym: type = ca.SX) -> ca.Function:
    """Desired heading along the path and its theta-derivatives (eq. 7.10-7.12, corrected).

    Parameters
    ----------
    sym : type
        ``casadi.SX`` (default; fastest C) or ``casadi.MX``.

    Returns
    -------
    casadi.Function ``path_heading``
        Inputs ``c`` (42), ``theta``. Outputs ``psi`` (rad), ``psi_t``, ``psi_tt``.
    """
    c, theta = sym.sym("c", SEGMENT_SIZE), sym.sym("theta")
    _, p1, p2, p3 = _derivatives(c, theta)
    psi, psi_t, psi_tt = _heading(c, p1, p2, p3)
    return ca.Function(
        "path_heading", [c, theta], [psi, psi_t, psi_tt], ["c", "theta"],
        ["psi", "psi_t", "psi_tt"],
    )  # fmt: skip


def _bernstein(g: ca.SX, theta: ca.SX) -> tuple[ca.SX, ca.SX]:
    """g(theta) and g'(theta) of Bernstein coefficients g (n + 1).

    Summed over the basis C(n, k) theta^k (1 - theta)^(n - k) from the powers of theta and of
    1 - theta, which the value and the derivative (degree n - 1, coefficients
    n (g_k+1 - g_k)) share: about 150 operations for both at n = 11, where de Casteljau's
    steps take 360. On [0, 1] every basis term is non-negative, so the sum is as accurate as
    de Casteljau's to a few units of rounding.
    """
    n = g.numel() - 1
    u = 1 - theta
    t_pow, u_pow = [1.0], [1.0]
    for _ in range(n):
        t_pow.append(t_pow[-1] * theta)
        u_pow.append(u_pow[-1] * u)

    def value(b: list, m: int) -> ca.SX:
        return sum(float(comb(m, k)) * b[k] * (t_pow[k] * u_pow[m - k]) for k in range(m + 1))

    coeffs = [g[k] for k in range(n + 1)]
    diffs = [n * (coeffs[k + 1] - coeffs[k]) for k in range(n)]
    return value(coeffs, n), value(diffs, n - 1)


def _ratio(c: ca.SX, theta: ca.SX) -> tuple[ca.SX, ca.SX]:
    """u / u_d and its theta-derivative: g before theta_s, h (in tau) from theta_s on."""
    theta_s = c[THETA_S]
    span = 1 - theta_s
    g, g_t = _bernstein(c[FLOWN], theta)
    h, h_tau = _bernstein(c[AHEAD], (theta - theta_s) / span)  # used from theta_s on
    ahead = theta >= theta_s
    return ca.if_else(ahead, h, g), ca.if_else(ahead, h_tau / span, g_t)


def _speed(c: ca.SX, theta: ca.SX, p1: ca.SX, p2: ca.SX, u_d: ca.SX, u_d_dot: ca.SX
           ) -> tuple[ca.SX, ca.SX, ca.SX]:  # fmt: skip
    """Eq. 7.13-7.15 with the speed u_d g(theta) in place of u_d."""
    g, g_t = _ratio(c, theta)
    norm = ca.norm_2(p1)
    v_s = u_d * g / norm  # eq. 7.13
    v_s_t = u_d_dot * g / norm  # eq. 7.14
    v_s_theta = u_d * (g_t / norm - g * ca.dot(p1, p2) / norm**3)  # eq. 7.15, with g'
    return v_s, v_s_t, v_s_theta


def speed_ratio(*, sym: type = ca.SX) -> ca.Function:
    """The segment's speed profile g(theta) = u / u_d and its theta-derivative.

    Parameters
    ----------
    sym : {casadi.SX, casadi.MX}
        Symbol type of c and theta.

    Returns
    -------
    casadi.Function ``path_speed_ratio``
        Inputs ``c`` (42), ``theta``. Outputs ``g`` = u / u_d (1) and ``g_t`` = its
        theta-derivative (1): the Bernstein polynomial of c[18:30] before theta_s = c[17],
        that of c[30:42] in tau = (theta - theta_s) / (1 - theta_s) from theta_s on.
    """
    c, theta = sym.sym("c", SEGMENT_SIZE), sym.sym("theta")
    g, g_t = _ratio(c, theta)
    return ca.Function("path_speed_ratio", [c, theta], [g, g_t], ["c", "theta"], ["g", "g_t"])


def speed(*, sym: type = ca.SX) -> ca.Function:
    """Speed assignment of eq. 7.13-7.15: the path speed that moves the point at u_d g(theta).

    Parameters
    ----------
    sym : {casadi.SX, casadi.MX}
        Symbol type of the tangents and u_d.

    Returns
    -------
    casadi.Function ``path_speed``
        Inputs ``c`` (42), ``theta``, ``u_d`` (m/s), ``u_d_dot`` (m/s^2).
        Outputs ``v_s`` (1/s), ``v_s_t`` (1/s^2), ``v_s_theta`` (1/s).
    """
    c, theta = sym.sym("c", SEGMENT_SIZE), sym.sym("theta")
    u_d, u_d_dot = sym.sym("u_d"), sym.sym("u_d_dot")
    _, p1, p2, _ = _derivatives(c, theta)
    out = _speed(c, theta, p1, p2, u_d, u_d_dot)
    return ca.Function(
        "path_speed", [c, theta, u_d, u_d_dot], list(out), ["c", "theta", "u_d", "u_d_dot"],
        ["v_s", "v_s_t", "v_s_theta"],
    )  # fmt: skip


def reference(*, sym: type = ca.SX) -> ca.Function:
    """Everything the controller needs at one s, eq. 8.41-8.45.

    Parameters
    ----------
    sym : {casadi.SX, casadi.MX}
        Symbol type of c, theta and the speed.

    Returns
    -------
    casadi.Function ``path_reference``
        Inputs ``c`` (42) the active segment, ``theta``, ``u_d``, ``u_d_dot``. Outputs
        ``eta_d``, ``eta_d_s``, ``eta_d_ss`` (3 each: [p; psi] and s-derivatives; with the
        hybrid parametrisation d/ds = d/dtheta), ``v_s``, ``v_s_t``, ``v_s_s``.
    """
    c, theta = sym.sym("c", SEGMENT_SIZE), sym.sym("theta")
    u_d, u_d_dot = sym.sym("u_d"), sym.sym("u_d_dot")
    p, p1, p2, p3 = _derivatives(c, theta)
    psi, psi_t, psi_tt = _heading(c, p1, p2, p3)
    v_s, v_s_t, v_s_s = _speed(c, theta, p1, p2, u_d, u_d_dot)
    return ca.Function(
        "path_reference", [c, theta, u_d, u_d_dot],
        [ca.vertcat(p, psi), ca.vertcat(p1, psi_t), ca.vertcat(p2, psi_tt), v_s, v_s_t, v_s_s],
        ["c", "theta", "u_d", "u_d_dot"],
        ["eta_d", "eta_d_s", "eta_d_ss", "v_s", "v_s_t", "v_s_s"],
    )  # fmt: skip


def window_reference(C: ca.MX, i0: ca.MX | float, s: ca.MX, s_end: ca.MX | float,
                     u_d: ca.MX) -> tuple:  # fmt: skip
    """Evaluate the path at s from a window of segments, for closed loops in CasADi.

    ``C`` (42, K) holds segments i0 .. i0 + K - 1 (0-based); the active one (eq. 8.41) is
    chosen by floor(s), clamped to the window and to the segments that exist (s_end is their
    number), so columns that pad a short path are never used. At the end of the known path
    the path point stops (v_s = v_s^t = v_s^s = 0), so a vessel converges onto it instead of
    settling where -K1 z1 balances a path speed that goes nowhere.

    Parameters
    ----------
    C : MX (42, K)
        Coefficients of segments i0 .. i0 + K - 1 (0-based), one per column.
    i0 : MX or float
        Index of the window's first segment.
    s : MX
        Path parameter (segment index + theta).
    s_end : MX or float
        End of the known path: its number of segments.
    u_d : MX
        Desired speed along the path [m/s].

    Returns
    -------
    tuple
        eta_d, eta_d_s, eta_d_ss, v_s, v_s_t, v_s_s, and ``moving`` (s < s_end).
    """
    # Columns past the last real segment (the window is padded while the path is short)
    # are never selected: at s = s_end the last real segment is taken at theta = 1.
    k_max = C.size2() - 1
    idx = ca.fmin(ca.fmax(ca.floor(s) - i0, 0), ca.fmin(k_max, s_end - i0 - 1))
    c = C[:, k_max]
    for k in range(k_max - 1, -1, -1):
        c = ca.if_else(idx == k, C[:, k], c)
    theta = ca.fmin(ca.fmax(s - (i0 + idx), 0.0), 1.0)
    eta_d, eta_d_s, eta_d_ss, v_s, v_s_t, v_s_s = reference()(c, theta, u_d, 0.0)
    moving = s < s_end
    v_s, v_s_t, v_s_s = (ca.if_else(moving, v, 0.0) for v in (v_s, v_s_t, v_s_s))
    return eta_d, eta_d_s, eta_d_ss, v_s, v_s_t, v_s_s, moving


def gradient_update(eta: ca.SX, eta_d: ca.SX, eta_d_s: ca.SX, mu: ca.SX) -> ca.SX:
    """Return the unit-tangent gradient update omega = mu (eta_d^s)' (eta - eta_d) / |eta_d^s|.

    The one definition of the guidance law's feedback term: eq. 8.40 adds it to v_s, and the
    backstepping design's eq. 8.19 is the same term, since R(psi) z1 = eta - eta_d.

    Parameters
    ----------
    eta, eta_d, eta_d_s : expression (3)
        Pose, path point and its s-derivative [m, m, rad].
    mu : expression
        Update gain (mu >= 0).

    Returns
    -------
    expression
        omega [1/s].
    """
    return mu * ca.dot(eta_d_s, eta - eta_d) / ca.norm_2(eta_d_s)


def guidance(*, sym: type = ca.SX) -> ca.Function:
    """Path-parameter dynamics with the unit-tangent gradient update, eq. 8.40.

    s' = v_s + mu (eta_d^s)' (eta - eta_d) / |eta_d^s|, mu >= 0.

    Parameters
    ----------
    sym : {casadi.SX, casadi.MX}
        Symbol type of the pose and the path.

    Returns
    -------
    casadi.Function ``guidance_s_dot``
        Inputs ``eta`` (3), ``eta_d`` (3), ``eta_d_s`` (3), ``v_s`` (1), ``mu`` (1).
        Output ``s_dot`` (1/s).
    """
    eta, eta_d, eta_d_s = sym.sym("eta", 3), sym.sym("eta_d", 3), sym.sym("eta_d_s", 3)
    v_s, mu = sym.sym("v_s"), sym.sym("mu")
    s_dot = v_s + gradient_update(eta, eta_d, eta_d_s, mu)  # eq. 8.40
    return ca.Function(
        "guidance_s_dot", [eta, eta_d, eta_d_s, v_s, mu], [s_dot],
        ["eta", "eta_d", "eta_d_s", "v_s", "mu"], ["s_dot"],
    )  # fmt: skip
