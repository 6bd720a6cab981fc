"""CSAD in CasADi: the control design model, the manoeuvring model, RK4 and rollouts.

Each builder is pure: it takes the vessel parameters (and ``sym``, ``ca.SX`` or ``ca.MX``)
and returns a named ``casadi.Function`` whose name is its C symbol once generated.

State of the manoeuvring simulation model: x = [eta; nu] = [x_n, y_e, psi, u, v, r], shape (6,).
Input: u = [thrust; alpha], shape (12,): force (N) and azimuth angle (rad) of each thruster.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from autovoyage.symbolic.rk4 import rk4
from autovoyage.vessel import CSADParameters

__all__ = [
    "design_model",
    "design_rk4_step",
    "maneuvering_rhs",
    "rk4_step",
    "rk4_step_tau",
    "rollout",
    "rotation",
    "thrust_force",
    "wrap_angle",
]

N_STATE = 6
N_INPUT = 12  # six thrust forces, then six azimuth angles


def rotation(psi: ca.SX | ca.MX) -> ca.SX | ca.MX:
    """Return the rotation about z from body to NED, R(psi) of eq. 3.8.

    Parameters
    ----------
    psi : SX or MX
        Heading [rad], from north, clockwise positive.

    Returns
    -------
    SX or MX (3, 3)
    """
    c, s = ca.cos(psi), ca.sin(psi)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def wrap_angle(a: ca.SX | ca.MX) -> ca.SX | ca.MX:
    """Wrap an angle into (-pi, pi] by arithmetic: a - 2 pi ceil((a - pi) / 2 pi).

    The same as ``atan2(sin a, cos a)`` to rounding (and exactly ``a`` for a in (-pi, pi)
    away from the ends), without the three transcendental calls.

    Parameters
    ----------
    a : SX or MX
        Angle [rad], any size.

    Returns
    -------
    SX or MX
        The angle in (-pi, pi] [rad].

    Examples
    --------
    >>> [float(wrap_angle(ca.DM(v))) for v in (0.5, -np.pi, 3 * np.pi / 2)]
    [0.5, 3.141592653589793, -1.5707963267948966]
    """
    return a - 2 * np.pi * ca.ceil((a - np.pi) / (2 * np.pi))


def design_model(params: CSADParameters | None = None, *, sym: type = ca.SX) -> ca.Function:
    """Control design model, eq. 3.6-3.7: eta' = R(psi) nu, M nu' + D nu = tau + R^T b.

    Parameters
    ----------
    params : CSADParameters, optional
        Vessel whose M and D enter (default: CSAD's published set).
    sym : {casadi.SX, casadi.MX}
        Symbol type of the inputs.

    Returns
    -------
    casadi.Function ``csad_design_rhs``
        Inputs ``eta`` (3) pose [m, m, rad] NED, ``nu`` (3) body velocity [m/s, m/s, rad/s],
        ``tau`` (3) generalised force [N, N, N m] body, ``b`` (3) bias [N, N, N m] NED.
        Outputs ``eta_dot`` (3) and ``nu_dot`` (3).
    """
    p = params or CSADParameters()
    eta, nu, tau, b = sym.sym("eta", 3), sym.sym("nu", 3), sym.sym("tau", 3), sym.sym("b", 3)
    eta_dot, nu_dot = _design_rhs(p, eta, nu, tau, b)
    return ca.Function(
        "csad_design_rhs", [eta, nu, tau, b], [eta_dot, nu_dot],
        ["eta", "nu", "tau", "b"], ["eta_dot", "nu_dot"],
    )  # fmt: skip


def _design_rhs(p, eta, nu, tau, b):  # noqa: ANN001, ANN202 - symbolic helper
    R = rotation(eta[2])
    eta_dot = R @ nu  # eq. 3.6
    nu_dot = ca.solve(ca.DM(p.M()), tau + R.T @ b - ca.DM(p.D()) @ nu)  # eq. 3.7
    return eta_dot, nu_dot


def design_rk4_step(params: CSADParameters | None = None, *, sym: type = ca.SX) -> ca.Function:
    """One RK4 step of the design model (eq. 3.6-3.7), tau and the NED bias b held.

    Parameters
    ----------
    params, sym
        Vessel data and symbol type, as for :func:`design_model`.

    Returns
    -------
    casadi.Function ``csad_design_rk4``
        Inputs ``x`` (6) [eta; nu], ``tau`` (3) [N, N, N m] body, ``b`` (3) [N, N, N m] NED,
        ``dt`` [s]. Output ``x_next`` (6).
    """
    p = params or CSADParameters()
    x, tau, b, dt = sym.sym("x", 6), sym.sym("tau", 3), sym.sym("b", 3), sym.sym("dt")
    x_next = rk4(lambda z: ca.vertcat(*_design_rhs(p, z[:3], z[3:], tau, b)), x, dt)
    return ca.Function("csad_design_rk4", [x, tau, b, dt], [x_next],
                       ["x", "tau", "b", "dt"], ["x_next"])  # fmt: skip


def thrust_force(params: CSADParameters | None = None, *, sym: type = ca.SX) -> ca.Function:
    """Generalised force of the azimuths, tau = T(alpha) f.

    Parameters
    ----------
    params : CSADParameters, optional
        Vessel whose azimuth positions give the lever arms.
    sym : {casadi.SX, casadi.MX}
        Symbol type of ``thrust`` and ``alpha``.

    Returns
    -------
    casadi.Function ``csad_thrust_force``
        Inputs ``thrust`` (n) force per thruster (N), ``alpha`` (n) azimuth angle (rad, from
        the body x axis, positive towards starboard). Output ``tau`` (3) [N, N, N m] body.
    """
    p = params or CSADParameters()
    n = p.thrusters.count
    thrust, alpha = sym.sym("thrust", n), sym.sym("alpha", n)
    return ca.Function(
        "csad_thrust_force", [thrust, alpha], [_tau_thrusters(p, thrust, alpha)],
        ["thrust", "alpha"], ["tau"],
    )  # fmt: skip


def _tau_thrusters(p: CSADParameters, thrust: ca.SX, alpha: ca.SX) -> ca.SX:
    lx = ca.DM(p.thrusters.positions[:, 0])
    ly = ca.DM(p.thrusters.positions[:, 1])
    fx, fy = thrust * ca.cos(alpha), thrust * ca.sin(alpha)
    return ca.vertcat(ca.sum1(fx), ca.sum1(fy), ca.sum1(lx * fy - ly * fx))


def _damping_force(p: CSADParameters, nu_r: ca.SX) -> ca.SX:
    """D(nu_r) nu_r in the structure of Skjetne et al. (2004); see :class:`Damping`."""
    d = p.damping
    u, v, r = nu_r[0], nu_r[1], nu_r[2]
    au, av, ar = ca.fabs(u), ca.fabs(v), ca.fabs(r)
    d11 = -d.X_u - d.X_uu * au - d.X_uuu * u**2
    d22 = -d.Y_v - d.Y_vv * av - d.Y_rv * ar - d.Y_vvv * v**2
    d23 = -d.Y_r - d.Y_vr * av - d.Y_rr * ar
    d32 = -d.N_v - d.N_vv * av - d.N_rv * ar
    d33 = -d.N_r - d.N_vr * av - d.N_rr * ar - d.N_rrr * r**2
    return ca.vertcat(d11 * u, d22 * v + d23 * r, d32 * v + d33 * r)


def _coriolis_force(p: CSADParameters, nu: ca.SX, nu_r: ca.SX) -> ca.SX:
    """C_RB(nu) nu + C_A(nu_r) nu_r (Fossen 2011, eq. 6.43 and 6.50 in 3 DOF)."""
    m, xg = p.hull.mass, p.hull.x_g
    a = p.M_A()
    u, v, r = nu[0], nu[1], nu[2]
    ur, vr = nu_r[0], nu_r[1]
    c_rb = ca.vertcat(-m * (xg * r + v) * r, m * u * r, m * (xg * r + v) * u - m * u * v)
    a_side = a[1, 1] * vr + a[1, 2] * r  # sway added momentum
    c_a = ca.vertcat(-a_side * r, a[0, 0] * ur * r, a_side * ur - a[0, 0] * ur * vr)
    return c_rb + c_a


def maneuvering_rhs(params: CSADParameters | None = None, *, sym: type = ca.SX) -> ca.Function:
    """Nonlinear 3-DOF manoeuvring model of CSAD in an irrotational current.

    M_RB nu' + M_A nu_r' + C_RB(nu) nu + C_A(nu_r) nu_r + D(nu_r) nu_r = tau,
    with nu_r = nu - nu_c, nu_c = [R(psi)^T V_c; 0] for a constant NED current V_c, hence
    nu_c' = [r v_c, -r u_c, 0] (Fossen 2011, ch. 10.3). tau comes from the six azimuths.

    Parameters
    ----------
    params : CSADParameters, optional
        Hull, added mass, damping and azimuths (default: CSAD's).
    sym : {casadi.SX, casadi.MX}
        Symbol type; SX gives the fastest generated C.

    Returns
    -------
    casadi.Function ``csad_rhs``
        Inputs ``eta`` (3), ``nu`` (3), ``thrust`` (6) N, ``alpha`` (6) rad,
        ``v_c`` (2) current [north, east] (m/s) NED. Outputs ``eta_dot`` (3), ``nu_dot`` (3).
    """
    p = params or CSADParameters()
    n = p.thrusters.count
    eta, nu = sym.sym("eta", 3), sym.sym("nu", 3)
    thrust, alpha, v_c = sym.sym("thrust", n), sym.sym("alpha", n), sym.sym("v_c", 2)
    eta_dot, nu_dot = _rhs(p, eta, nu, _tau_thrusters(p, thrust, alpha), v_c)
    return ca.Function(
        "csad_rhs", [eta, nu, thrust, alpha, v_c], [eta_dot, nu_dot],
        ["eta", "nu", "thrust", "alpha", "v_c"], ["eta_dot", "nu_dot"],
    )  # fmt: skip


def _rhs(p, eta, nu, tau, v_c, b=None):  # noqa: ANN001, ANN202 - symbolic helper
    """Eta' and nu' of the manoeuvring model for a thruster force ``tau`` (and a NED force b)."""
    R = rotation(eta[2])
    if b is not None:
        tau = tau + R.T @ b
    nu_c2 = R[:2, :2].T @ v_c
    nu_c = ca.vertcat(nu_c2, 0)
    nu_r = nu - nu_c
    r = nu[2]
    nu_c_dot = ca.vertcat(r * nu_c2[1], -r * nu_c2[0], 0)
    rhs = tau - _coriolis_force(p, nu, nu_r) - _damping_force(p, nu_r) + ca.DM(p.M_A()) @ nu_c_dot
    nu_dot = ca.DM(np.linalg.inv(p.M())) @ rhs  # a constant M: invert once, not per step
    return R @ nu, nu_dot


def rk4_step(params: CSADParameters | None = None, *, sym: type = ca.SX) -> ca.Function:
    """One classical fourth-order Runge-Kutta step of :func:`maneuvering_rhs`.

    The input is held constant over the step (zero-order hold), so the thruster force is
    computed once per step rather than once per stage (it saves 48 of 56 sines and cosines).

    Parameters
    ----------
    params, sym
        As for :func:`maneuvering_rhs`.

    Returns
    -------
    casadi.Function ``csad_rk4``
        Inputs ``x`` (6) state [eta; nu], ``u`` (12) [thrust (N); alpha (rad)],
        ``v_c`` (2) NED current (m/s), ``dt`` (1) step (s). Output ``x_next`` (6).
    """
    p = params or CSADParameters()
    n = p.thrusters.count
    x, u = sym.sym("x", 3 + 3), sym.sym("u", 2 * n)
    v_c, dt = sym.sym("v_c", 2), sym.sym("dt")

    tau = _tau_thrusters(p, u[:n], u[n:])
    x_next = _rk4(p, x, tau, v_c, dt)
    return ca.Function("csad_rk4", [x, u, v_c, dt], [x_next], ["x", "u", "v_c", "dt"], ["x_next"])


def _rk4(p, x, tau, v_c, dt, b=None):  # noqa: ANN001, ANN202 - symbolic helper
    """RK4 step of the manoeuvring model for a generalised force held over the step."""
    return rk4(lambda xk: ca.vertcat(*_rhs(p, xk[:3], xk[3:], tau, v_c, b)), x, dt)


def rk4_step_tau(params: CSADParameters | None = None, *, sym: type = ca.SX) -> ca.Function:
    """RK4 step of the manoeuvring model driven by a generalised force (ideal actuators).

    Besides the current, a constant NED force ``b`` (wind, wave drift: what the observer's
    bias estimate stands for) acts on the hull, as ``R(psi)' b`` in body axes.

    Parameters
    ----------
    params, sym
        As for :func:`maneuvering_rhs`; here tau replaces the azimuths.

    Returns
    -------
    casadi.Function ``csad_rk4_tau``
        Inputs ``x`` (6), ``tau`` (3) [N, N, N m] body, ``v_c`` (2) NED current [m/s],
        ``b`` (3) [N, N, N m] NED, ``dt`` [s]. Output ``x_next`` (6).
    """
    p = params or CSADParameters()
    x, tau, v_c, dt = sym.sym("x", 6), sym.sym("tau", 3), sym.sym("v_c", 2), sym.sym("dt")
    b = sym.sym("b", 3)
    return ca.Function("csad_rk4_tau", [x, tau, v_c, b, dt], [_rk4(p, x, tau, v_c, dt, b)],
                       ["x", "tau", "v_c", "b", "dt"], ["x_next"])  # fmt: skip


def rollout(params: CSADParameters | None = None, *, steps: int = 1000) -> ca.Function:
    """Run ``steps`` RK4 steps in one call: the generated C loops over them, not Python.

    Built as a ``mapaccum`` over :func:`rk4_step` (SX inside) and wrapped in a named MX
    Function, since ``mapaccum`` nests chunks above its base and loses the name otherwise.

    Parameters
    ----------
    params : CSADParameters, optional
        Vessel data for :func:`rk4_step`.
    steps : int
        RK4 steps per call (at least 1).

    Returns
    -------
    casadi.Function ``csad_rollout``
        Inputs ``x0`` (6), ``U`` (12, steps) one input column per step, ``v_c`` (2),
        ``dt`` (1). Output ``X`` (6, steps): the state after each step.
    """
    if steps < 1:
        raise ValueError(f"`steps` must be at least 1, got {steps}")
    step = rk4_step(params)
    n_u = step.size1_in(1)
    acc = step.mapaccum("csad_rk4_acc", steps)
    x0, U = ca.MX.sym("x0", N_STATE), ca.MX.sym("U", n_u, steps)
    v_c, dt = ca.MX.sym("v_c", 2), ca.MX.sym("dt")
    X = acc(x0, U, ca.repmat(v_c, 1, steps), ca.repmat(dt, 1, steps))
    return ca.Function("csad_rollout", [x0, U, v_c, dt], [X], ["x0", "U", "v_c", "dt"], ["X"])
