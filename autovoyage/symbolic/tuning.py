"""The tuning cost, and a differentiable closed-loop rollout for gradient-based tuning.

Cost of a voyage over [0, T] (the integrand is :func:`cost_rate`):

    J = int w_pos |p - p_d(s)|^2 + w_psi wrap(psi - psi_d)^2 + w_tau |tau / tau_ref|^2 dt

The rollout is the voyage's closed-loop step (:func:`autovoyage.symbolic.closed_loop.step`)
on a fixed path (no planner events) in its smooth variant, ``actuators="smooth"``: the one
part that is not differentiable, thrust allocation (a QP with saturation), becomes ideal
actuators whose force keeps the demand's direction and is cut smoothly to an ellipsoid of
capacity (the azimuth-rate limit is not modelled). The effort term uses the commanded tau, as
the voyage's cost does. The tuned gains (``layout.TUNED_GAINS``) enter as their logarithms, so
any step of an optimiser keeps them positive definite; every other gain (kappa1, the
observer's) is an input and stays as given. CasADi differentiates J through every step.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from autovoyage.symbolic import closed_loop
from autovoyage.symbolic.layout import GAINS, LOG, STATE, TUNED_GAINS

__all__ = ["TAU_REF", "cost_rate", "gains_to_theta", "n_theta", "rollout_cost", "theta_to_gains"]

TAU_REF = (9.0, 9.0, 9.0)  # N, N, N m: about the capacity of the six azimuths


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
    """Return the number of tuned log-gains.

    Parameters
    ----------
    law : {"backstepping", "pid"}
        The law whose ``TUNED_GAINS`` are counted.

    Returns
    -------
    int
        7 for backstepping (K1, K2, mu), 9 for PID (Kp, Ki, Kd).
    """
    return sum(GAINS.slice(k).stop - GAINS.slice(k).start for k in TUNED_GAINS[law])


def gains_to_theta(gains: np.ndarray, law: str) -> np.ndarray:
    """Log of the law's tuned gains, the inverse of :func:`theta_to_gains`.

    Parameters
    ----------
    gains : (30,)
        A gain vector (layout ``GAINS``).
    law : {"backstepping", "pid"}

    Returns
    -------
    numpy.ndarray (n_theta(law),)
        Log-gains, in the order of ``TUNED_GAINS[law]``.
    """
    return np.log(np.concatenate([np.atleast_1d(GAINS.get(gains, k)) for k in TUNED_GAINS[law]]))


def theta_to_gains(theta: ca.MX | np.ndarray, gains: ca.MX | np.ndarray, law: str
                   ) -> ca.MX | np.ndarray:  # fmt: skip
    """Return the gain vector with the law's tuned gains replaced by exp(theta).

    Parameters
    ----------
    theta : MX or array (n_theta(law),)
        Log-gains, in the order of ``TUNED_GAINS[law]``.
    gains : MX or array (30,)
        The full gain vector (layout ``GAINS``) the others are taken from.
    law : {"backstepping", "pid"}

    Returns
    -------
    MX (symbolic inputs) or numpy.ndarray (30,)
    """
    exp = ca.exp if isinstance(theta, ca.SX | ca.MX) else np.exp
    values, k = {}, 0
    for f in GAINS.fields:
        if f.name in TUNED_GAINS[law]:
            values[f.name] = exp(theta[k : k + f.size])
            k += f.size
        else:
            values[f.name] = GAINS.get(gains, f.name)
    return GAINS.pack(**values)


def rollout_cost(law: str, steps: int, n_segments: int) -> ca.Function:
    """J and dJ/dtheta over ``steps`` steps on a path of ``n_segments`` segments.

    Parameters
    ----------
    law : {"backstepping", "pid"}
    steps : int
        Steps of the horizon.
    n_segments : int
        Segments of the path (all visible to every step).

    Returns
    -------
    casadi.Function ``tuning_rollout_<law>``
        Inputs ``theta`` (log-gains), ``X0`` (51) the closed-loop state (layout ``STATE``),
        ``C`` (30, n_segments), ``u_d`` [m/s], ``v_c`` (2) [m/s], ``dt`` [s], ``gains`` (30)
        the gains that theta does not replace, ``w`` (3) cost weights. Outputs ``J`` and
        ``dJ`` (gradient w.r.t. theta).
    """
    nt = n_theta(law)
    f = closed_loop.step(closed_loop.LoopOptions(law, actuators="smooth", segments=n_segments))
    theta, X, J = ca.MX.sym("theta", nt), ca.MX.sym("X", STATE.size), ca.MX.sym("J")
    C, u_d = ca.MX.sym("C", f.sparsity_in("C")), ca.MX.sym("u_d")
    v_c, dt, w = ca.MX.sym("v_c", 2), ca.MX.sym("dt"), ca.MX.sym("w", 3)
    g0 = ca.MX.sym("gains", GAINS.size)
    no_event = [ca.DM(closed_loop.NO_TARGET), 0.0]  # q_target, R: no event on the horizon
    X_next, log = f(X, ca.DM.zeros(3), 1.0, ca.DM.ones(6), C, 0.0, float(n_segments), *no_event,
                    u_d, v_c, ca.DM.zeros(3), dt, theta_to_gains(theta, g0, law),
                    ca.DM(closed_loop.EVERYWHERE))  # fmt: skip
    rate = cost_rate()(STATE.get(X, "eta"), LOG.get(log, "eta_d"),
                       LOG.get(log, "tau_commanded"), w)  # effort on the commanded tau  # fmt: skip
    step = ca.Function("tuning_step", [ca.vertcat(X, J), theta, C, u_d, v_c, dt, g0, w],
                       [ca.vertcat(X_next, J + dt * rate)])  # fmt: skip
    acc = step.mapaccum("tuning_acc", steps)
    X0 = ca.MX.sym("X0", STATE.size)
    consts = [C, u_d, v_c, dt, g0, w]
    Xs = acc(ca.vertcat(X0, 0.0), *[ca.repmat(v, 1, steps) for v in (theta, *consts)])
    J_total = Xs[STATE.size, steps - 1]
    return ca.Function(
        f"tuning_rollout_{law}", [theta, X0, *consts], [J_total, ca.gradient(J_total, theta)],
        ["theta", "X0", "C", "u_d", "v_c", "dt", "gains", "w"], ["J", "dJ"],
    )  # fmt: skip
