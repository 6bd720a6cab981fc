"""The tuning cost, and a differentiable closed-loop rollout for gradient-based tuning.

Cost of a voyage over [0, T] (the integrand is :func:`cost_rate`):

    J = int w_pos |p - p_d(s)|^2 + w_psi wrap(psi - psi_d)^2 + w_tau |tau / tau_ref|^2 dt

The rollout is the voyage's closed loop on a fixed path (no planner events) with the one part
that is not differentiable replaced by a smooth substitute: thrust allocation (a QP with
saturation) becomes ideal actuators whose force keeps the demand's direction and is cut
smoothly to an ellipsoid of capacity (the azimuth-rate limit is not modelled). The effort term
uses the commanded tau, as the voyage's cost does. Gains enter as their logarithms, so any step
of an optimiser keeps them positive definite. CasADi differentiates J through every step.
"""

from __future__ import annotations

import casadi as ca

from autovoyage.symbolic import backstepping, csad, observer, pathgen, pid

__all__ = ["TAU_REF", "cost_rate", "n_theta", "rollout_cost", "theta_to_gains"]

TAU_REF = (9.0, 9.0, 9.0)  # N, N, N m: about the capacity of the six azimuths
CAPACITY = (8.83, 8.72, 9.11)  # N, N, N m: ThrustAllocator().capacity(), pure X, Y, N


def cost_rate() -> ca.Function:
    """Integrand of the tuning cost.

    Returns
    -------
    casadi.Function ``tuning_cost_rate``
        Inputs ``eta`` (3), ``eta_d`` (3), ``tau`` (3), ``w`` (3) = [w_pos (1/m^2), w_psi
        (1/rad^2), w_tau]. Output ``rate`` (1/s).
    """
    eta, eta_d, tau, w = (ca.SX.sym(n, 3) for n in ("eta", "eta_d", "tau", "w"))
    e = eta - eta_d
    e_psi = ca.atan2(ca.sin(e[2]), ca.cos(e[2]))
    rate = w[0] * (e[0] ** 2 + e[1] ** 2) + w[1] * e_psi**2 + w[2] * ca.sumsqr(tau / ca.DM(TAU_REF))
    return ca.Function("tuning_cost_rate", [eta, eta_d, tau, w], [rate],
                       ["eta", "eta_d", "tau", "w"], ["rate"])  # fmt: skip


def n_theta(law: str) -> int:
    """Return the number of tuned log-gains: backstepping K1, K2, mu (7); PID Kp, Ki, Kd (9)."""
    return 7 if law == "backstepping" else 9


def theta_to_gains(theta: ca.MX, law: str) -> list:
    """Gains from log-gains, in the law's input order (kappa1 = 0 for backstepping)."""
    g = ca.exp(theta)
    if law == "backstepping":
        return [g[0:3], g[3:6], 0.0, g[6]]
    return [g[0:3], g[3:6], g[6:9]]


def rollout_cost(law: str, steps: int, n_segments: int) -> ca.Function:
    """J and dJ/dtheta over ``steps`` steps on a path of ``n_segments`` segments.

    Returns
    -------
    casadi.Function ``tuning_rollout_<law>``
        Inputs ``theta`` (log-gains), ``X0`` (20) [x (6), x_hat (10), s, xi (3)], ``C`` (17,
        n_segments), ``u_d``, ``v_c`` (2), ``dt``, ``obs`` (13) observer gains [K2, K3, K4, T,
        t_resume], ``w`` (3). Outputs ``J`` and ``dJ`` (gradient w.r.t. theta).
    """
    nt = n_theta(law)
    theta, X = ca.MX.sym("theta", nt), ca.MX.sym("X", 21)
    C, u_d = ca.MX.sym("C", pathgen.SEGMENT_SIZE, n_segments), ca.MX.sym("u_d")
    v_c, dt, obs, w = ca.MX.sym("v_c", 2), ca.MX.sym("dt"), ca.MX.sym("obs", 13), ca.MX.sym("w", 3)
    x, x_hat, s, xi, J = X[0:6], X[6:16], X[16], X[17:20], X[20]
    s_end = float(n_segments)
    eta_d, eta_d_s, eta_d_ss, v_s, v_s_t, v_s_s, moving = pathgen.window_reference(
        C, 0.0, s, s_end, u_d
    )
    gains = theta_to_gains(theta, law)
    eta_hat, nu_hat, b_hat = x_hat[0:3], x_hat[3:6], x_hat[6:9]
    if law == "backstepping":
        tau, s_dot, _, _ = backstepping.backstepping_law()(
            eta_hat, nu_hat, eta_d, eta_d_s, eta_d_ss, v_s, v_s_t, v_s_s, b_hat, *gains
        )
        xi_dot = ca.MX.zeros(3)
    else:
        tau, xi_dot, s_dot = pid.pid_law()(eta_hat, nu_hat, xi, eta_d, eta_d_s, v_s, *gains)
    s_dot = ca.if_else(moving, s_dot, 0.0)
    # Smooth substitute for allocation and saturation: the allocation keeps the direction of
    # the demand and cuts its size to the capacity; here the capacity is an ellipsoid with the
    # pure-axis extremes of the six azimuths as semi-axes, and the cut a smooth maximum.
    ratio = ca.norm_2(tau / ca.DM(CAPACITY))
    tau_sat = tau / (1 + ratio**8) ** (1 / 8)
    x_next = csad.rk4_step_tau()(x, tau_sat, v_c, dt)
    x_hat_next, _ = observer.observer_step()(
        x_hat, x[0:3], 1.0, tau_sat, obs[0:3], obs[3:6], obs[6:9], obs[9:12], obs[12], dt
    )
    rate = cost_rate()(x[0:3], eta_d, tau, w)  # effort on the commanded tau, as the voyage
    X_next = ca.vertcat(x_next, x_hat_next, ca.fmin(s + dt * s_dot, s_end), xi + dt * xi_dot,
                        J + dt * rate)  # fmt: skip
    step = ca.Function("tuning_step", [X, theta, C, u_d, v_c, dt, obs, w], [X_next])
    acc = step.mapaccum("tuning_acc", steps)
    X0 = ca.MX.sym("X0", 20)
    consts = [C, u_d, v_c, dt, obs, w]
    Xs = acc(ca.vertcat(X0, 0.0), *[ca.repmat(v, 1, steps) for v in (theta, *consts)])
    J_total = Xs[20, steps - 1]
    return ca.Function(
        f"tuning_rollout_{law}", [theta, X0, *consts], [J_total, ca.gradient(J_total, theta)],
        ["theta", "X0", "C", "u_d", "v_c", "dt", "obs", "w"], ["J", "dJ"],
    )  # fmt: skip
