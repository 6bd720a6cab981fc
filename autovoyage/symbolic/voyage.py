"""One closed-loop step of the voyage, and stretches of steps, for the generated-C simulator.

Per step: path reference at s (a window of K segments) -> control law (backstepping or PID)
on the observer's estimates -> thrust allocation (QP, azimuth-rate rule) -> CSAD manoeuvring
model, RK4 with the current -> pose measurement (with noise and dropouts) -> observer step ->
path parameter. The step freezes once the stretch's event has happened (the estimate inside
the circle of acceptance of the target waypoint, eq. 6.5), so a stretch of N steps ends
exactly at the event and the planner takes over there.

State (39): x (6) [eta; nu], x_hat (10) observer, s, xi (3) PID integral, f_prev (12) applied
Cartesian forces, alpha_prev (6), done (1).
Gains (30): backstepping K1 (3), K2 (3), kappa1, mu; PID Kp, Ki, Kd (3 each); observer K2,
K3, K4, T (3 each), t_resume.
"""

from __future__ import annotations

import casadi as ca

from autovoyage.symbolic import allocation, backstepping, csad, observer, pathgen, pid

__all__ = ["GAIN_SIZE", "K_SEGMENTS", "LOG_NAMES", "STATE_SIZE", "stretch", "voyage_step"]

STATE_SIZE = 39
GAIN_SIZE = 30
K_SEGMENTS = 3  # path segments visible to one stretch
LOG_NAMES = (
    ["tau_X", "tau_Y", "tau_N"] + [f"thrust_{i}" for i in range(1, 7)]
    + [f"alpha_{i}" for i in range(1, 7)] + ["x_d", "y_d", "psi_d", "s_dot", "unmet", "tier",
                                             "event"]
)  # fmt: skip


def voyage_step(law: str = "backstepping") -> ca.Function:
    """One closed-loop step; ``law`` is "backstepping" or "pid".

    Returns
    -------
    casadi.Function ``voyage_step_<law>``
        Inputs ``X`` (39) state, ``noise`` (3) measurement noise [m, m, rad], ``valid`` (1),
        ``in_service`` (6), ``C`` (17, K) segment window, ``i0`` (index of its first segment),
        ``s_end``, ``q_target`` (2), ``R`` (circle of acceptance, m), ``u_d`` (m/s), ``v_c``
        (2) current, ``dt``, ``gains`` (30). Outputs ``X_next`` (39), ``log`` (22).
    """
    X, noise, valid = ca.MX.sym("X", STATE_SIZE), ca.MX.sym("noise", 3), ca.MX.sym("valid")
    in_service = ca.MX.sym("in_service", 6)
    C, i0, s_end = (
        ca.MX.sym("C", pathgen.SEGMENT_SIZE, K_SEGMENTS),
        ca.MX.sym("i0"),
        ca.MX.sym("s_end"),
    )
    q_target, R, u_d = ca.MX.sym("q_target", 2), ca.MX.sym("R"), ca.MX.sym("u_d")
    v_c, dt, g = ca.MX.sym("v_c", 2), ca.MX.sym("dt"), ca.MX.sym("gains", GAIN_SIZE)
    x, x_hat, s, xi = X[0:6], X[6:16], X[16], X[17:20]
    f_prev, alpha_prev, done = X[20:32], X[32:38], X[38]

    eta_d, eta_d_s, eta_d_ss, v_s, v_s_t, v_s_s, moving = pathgen.window_reference(
        C, i0, s, s_end, u_d
    )

    eta_hat, nu_hat, b_hat = x_hat[0:3], x_hat[3:6], x_hat[6:9]
    if law == "backstepping":
        tau, s_dot, _, _ = backstepping.backstepping_law()(
            eta_hat, nu_hat, eta_d, eta_d_s, eta_d_ss, v_s, v_s_t, v_s_s, b_hat,
            g[0:3], g[3:6], g[6], g[7],
        )  # fmt: skip
        xi_dot = ca.MX.zeros(3)
    elif law == "pid":
        tau, xi_dot, s_dot = pid.pid_law()(
            eta_hat, nu_hat, xi, eta_d, eta_d_s, v_s, g[8:11], g[11:14], g[14:17]
        )
    else:
        raise ValueError(f"`law` must be 'backstepping' or 'pid', got {law!r}")
    s_dot = ca.if_else(moving, s_dot, 0.0)

    f, unmet, tier = allocation.allocation_qp()(tau, f_prev, in_service)
    thrust, alpha, tau_prod, _ = allocation.azimuth_command()(f, alpha_prev, in_service, dt)
    f_applied = ca.reshape(
        ca.vertcat((thrust * ca.cos(alpha)).T, (thrust * ca.sin(alpha)).T), 12, 1
    )

    x_next = csad.rk4_step()(x, ca.vertcat(thrust, alpha), v_c, dt)
    y = x[0:3] + noise
    x_hat_next, _ = observer.observer_step()(
        x_hat, y, valid, tau_prod, g[17:20], g[20:23], g[23:26], g[26:29], g[29], dt
    )
    s_next = ca.fmin(s + dt * s_dot, s_end)
    event = ca.norm_2(eta_hat[0:2] - q_target) <= R  # eq. 6.5, on what the vessel knows
    X_new = ca.vertcat(x_next, x_hat_next, s_next, xi + dt * xi_dot, f_applied, alpha, 0.0)
    frozen = ca.logic_or(done > 0.5, event)
    X_next = ca.if_else(frozen, ca.vertcat(X[0:38], 1.0), X_new)
    log = ca.vertcat(tau, thrust, alpha, eta_d, s_dot, unmet, tier, frozen)
    return ca.Function(
        f"voyage_step_{law}",
        [X, noise, valid, in_service, C, i0, s_end, q_target, R, u_d, v_c, dt, g],
        [X_next, log],
        ["X", "noise", "valid", "in_service", "C", "i0", "s_end", "q_target", "R", "u_d", "v_c",
         "dt", "gains"],
        ["X_next", "log"],
    )  # fmt: skip


def stretch(law: str = "backstepping", steps: int = 250) -> ca.Function:
    """Run ``steps`` closed-loop steps in one call (``mapaccum``), per-step noise and flags.

    Returns
    -------
    casadi.Function ``voyage_stretch_<law>``
        Inputs as :func:`voyage_step`, with ``X0`` the initial state and ``noise`` (3, N),
        ``valid`` (1, N), ``in_service`` (6, N) per step. Outputs ``X`` (39, N) the state after
        each step and ``log`` (22, N).
    """
    step = voyage_step(law)
    acc = step.mapaccum(f"voyage_acc_{law}", steps)
    X0 = ca.MX.sym("X0", STATE_SIZE)
    noise, valid = ca.MX.sym("noise", 3, steps), ca.MX.sym("valid", 1, steps)
    in_service = ca.MX.sym("in_service", 6, steps)
    consts = [ca.MX.sym(step.name_in(i), step.sparsity_in(i)) for i in range(4, step.n_in())]
    rep = [ca.repmat(v, 1, steps) for v in consts]
    X, log = acc(X0, noise, valid, in_service, *rep)
    return ca.Function(
        f"voyage_stretch_{law}", [X0, noise, valid, in_service, *consts], [X, log],
        ["X0", "noise", "valid", "in_service", *[step.name_in(i) for i in range(4, step.n_in())]],
        ["X", "log"],
    )  # fmt: skip
