"""Nonlinear passive observer with bias estimation (thesis eq. 8.1-8.4, Fossen and Strand 1999).

Without the wave filter:

    eta_hat' = R(y_3) nu_hat + K2 y~                                   (8.1)
    b_hat'   = -T^-1 b_hat + K3 y~                                     (8.2)
    M nu_hat' = -D nu_hat + R(y_3)' b_hat + tau + R(y_3)' K4 y~        (8.3)
    y~ = y - eta_hat                                                   (8.4)

Dead reckoning: a measurement that is missing (``valid`` = 0) or not finite injects nothing,
so the observer predicts from the model, the commanded tau and the held bias; R then uses
psi_hat. A fifth state, the confidence c in [0, 1], scales the injection: it drops to 0 in a
dropout and returns to 1 with time constant ``t_resume`` once measurements are back, so the
estimate converges smoothly onto the measurement instead of jumping. The heading innovation is
wrapped to (-pi, pi], so a heading sensor that wraps does not kick the observer.
"""

from __future__ import annotations

import casadi as ca

from autovoyage.symbolic.csad import rotation, wrap_angle
from autovoyage.symbolic.layout import OBSERVER
from autovoyage.symbolic.rk4 import rk4
from autovoyage.vessel import CSADParameters

__all__ = ["N_OBSERVER", "observer_rhs", "observer_step"]

N_OBSERVER = OBSERVER.size  # eta_hat (3), nu_hat (3), b_hat (3), confidence c (1)


def _rhs(p, x_hat, y, valid, tau, k2, k3, k4, t_bias, t_resume):  # noqa: ANN001, ANN202
    M, D = ca.DM(p.M()), ca.DM(p.D())
    eta_hat, nu_hat, b_hat, conf = (OBSERVER.get(x_hat, k) for k in ("eta_hat", "nu_hat",
                                                                     "b_hat", "conf"))  # fmt: skip
    # NaN fails every comparison (y == y would be simplified away symbolically, this is not).
    finite = ca.logic_and(ca.logic_and(ca.fabs(y[0]) < 1e300, ca.fabs(y[1]) < 1e300),
                          ca.fabs(y[2]) < 1e300)  # fmt: skip
    ok = ca.logic_and(valid > 0.5, finite)
    y_err = y - eta_hat
    y_err[2] = wrap_angle(y_err[2])
    y_tilde = ca.if_else(ok, conf * y_err, ca.DM.zeros(3))  # never NaN, even if y is NaN
    psi = ca.if_else(ok, y[2], eta_hat[2])
    R = rotation(psi)
    eta_dot = R @ nu_hat + k2 * y_tilde  # eq. 8.1
    b_dot = -b_hat / t_bias + k3 * y_tilde  # eq. 8.2
    nu_dot = ca.solve(M, -D @ nu_hat + R.T @ b_hat + tau + R.T @ (k4 * y_tilde))  # eq. 8.3
    conf_dot = ca.if_else(ok, (1.0 - conf) / t_resume, 0.0)
    return ca.vertcat(eta_dot, nu_dot, b_dot, conf_dot), ok


def _symbols(sym: type) -> list:
    return [
        sym.sym("x_hat", N_OBSERVER), sym.sym("y", 3), sym.sym("valid"), sym.sym("tau", 3),
        sym.sym("K2", 3), sym.sym("K3", 3), sym.sym("K4", 3), sym.sym("T", 3),
        sym.sym("t_resume"),
    ]  # fmt: skip


_NAMES = ["x_hat", "y", "valid", "tau", "K2", "K3", "K4", "T", "t_resume"]


def observer_rhs(params: CSADParameters | None = None, *, sym: type = ca.SX) -> ca.Function:
    """Continuous-time observer, eq. 8.1-8.4, with dead reckoning.

    Parameters
    ----------
    params : CSADParameters, optional
        Vessel whose design model (M, D) the observer copies.
    sym : {casadi.SX, casadi.MX}
        Symbol type of the inputs.

    Returns
    -------
    casadi.Function ``observer_rhs``
        Inputs ``x_hat`` (10) [eta_hat; nu_hat; b_hat; c], ``y`` (3) measured pose [m, m,
        rad], ``valid`` (1: measurement present, 0: dropout), ``tau`` (3) commanded force
        [N, N, N m], gain diagonals ``K2`` [1/s], ``K3`` [N/(m s)], ``K4`` [N/m], bias time
        constants ``T`` (3) [s], ``t_resume`` [s]. Outputs ``x_hat_dot`` (10), ``dropout``.
    """
    p = params or CSADParameters()
    args = _symbols(sym)
    x_dot, ok = _rhs(p, *args)
    return ca.Function("observer_rhs", args, [x_dot, 1.0 - ok], _NAMES, ["x_hat_dot", "dropout"])


def observer_step(params: CSADParameters | None = None) -> ca.Function:
    """One RK4 step of :func:`observer_rhs`, measurement and tau held over the step.

    Parameters
    ----------
    params : CSADParameters, optional
        As for :func:`observer_rhs` (the step is built in SX).

    Returns
    -------
    casadi.Function ``observer_step``
        Inputs as ``observer_rhs`` and ``dt`` [s]. Outputs ``x_hat_next`` (10), ``dropout``.
    """
    p = params or CSADParameters()
    args = _symbols(ca.SX)
    dt = ca.SX.sym("dt")
    x_hat, rest = args[0], args[1:]

    x_next = rk4(lambda x: _rhs(p, x, *rest)[0], x_hat, dt)
    ok = _rhs(p, x_hat, *rest)[1]
    c = OBSERVER.index("conf")
    x_next[c] = ca.fmin(ca.fmax(x_next[c], 0.0), 1.0)
    x_next[c] = ca.if_else(ok, x_next[c], 0.0)  # a dropout resets the confidence
    return ca.Function(
        "observer_step", [*args, dt], [x_next, 1.0 - ok], [*_NAMES, "dt"],
        ["x_hat_next", "dropout"],
    )  # fmt: skip
