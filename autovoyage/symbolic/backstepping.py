"""Backstepping maneuvering control (thesis ch. 8.2), written and checked symbolically.

Notation of the thesis: z1 = R(psi)' (eta - eta_d(s)), z2 = nu - alpha1, omega = s' - v_s,
K~1 = K1 + kappa1 I. The path enters through its values at the current s (eta_d, eta_d^s,
eta_d^s2) and the speed assignment (v_s, v_s^t, v_s^s); the bias through its estimate b_hat.
Gains are inputs, so tuning never needs regenerated C: K1 and K2 as their diagonals.

The time derivative of alpha1 is derived here by CasADi's chain rule
(:func:`alpha1_derivative`) and compared with the closed forms sigma1 (eq. 8.28) and
alpha1^s (eq. 8.29) in the tests and in ``notebooks/02_backstepping.py``: they agree, with
alpha1 carrying the minus sign of eq. 8.15 (eq. 8.21 drops it).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from autovoyage.symbolic.csad import rotation
from autovoyage.symbolic.pathgen import gradient_update
from autovoyage.vessel import CSADParameters

__all__ = [
    "S",
    "alpha1_derivative",
    "backstepping_law",
    "closed_loop_check",
    "lyapunov",
]

S = ca.DM([[0, -1, 0], [1, 0, 0], [0, 0, 0]])  # eq. 8.7


class _Symbols:
    """The symbols every function of this module shares."""

    def __init__(self, sym: type = ca.SX) -> None:
        self.eta, self.nu = sym.sym("eta", 3), sym.sym("nu", 3)
        self.eta_d, self.eta_d_s = sym.sym("eta_d", 3), sym.sym("eta_d_s", 3)
        self.eta_d_ss = sym.sym("eta_d_ss", 3)
        self.v_s, self.v_s_t, self.v_s_s = sym.sym("v_s"), sym.sym("v_s_t"), sym.sym("v_s_s")
        self.b_hat = sym.sym("b_hat", 3)
        self.k1, self.k2 = sym.sym("K1", 3), sym.sym("K2", 3)
        self.kappa1, self.mu = sym.sym("kappa1"), sym.sym("mu")

    @property
    def path(self) -> list[ca.SX]:
        return [self.eta_d, self.eta_d_s, self.eta_d_ss, self.v_s, self.v_s_t, self.v_s_s]

    @property
    def gains(self) -> list[ca.SX]:
        return [self.k1, self.k2, self.kappa1, self.mu]


_PATH_NAMES = ["eta_d", "eta_d_s", "eta_d_ss", "v_s", "v_s_t", "v_s_s"]
_GAIN_NAMES = ["K1", "K2", "kappa1", "mu"]


def _law(p: CSADParameters, x: _Symbols) -> dict[str, ca.SX]:
    """Every intermediate quantity of the law, in the thesis' order."""
    R = rotation(x.eta[2])
    r = x.nu[2]
    K1t = ca.diag(x.k1) + x.kappa1 * ca.DM.eye(3)  # K~1
    K2 = ca.diag(x.k2)
    M, D = ca.DM(p.M()), ca.DM(p.D())
    z1 = R.T @ (x.eta - x.eta_d)  # eq. 8.5
    alpha1 = -K1t @ z1 + R.T @ x.eta_d_s * x.v_s  # eq. 8.15 (with its minus sign)
    z2 = x.nu - alpha1  # eq. 8.5
    omega = gradient_update(x.eta, x.eta_d, x.eta_d_s, x.mu)  # eq. 8.19 (R z1 = eta - eta_d)
    s_dot = x.v_s + omega  # eq. 8.20 / 8.36
    sigma1 = (
        r * K1t @ S @ z1 - K1t @ x.nu - r * S @ R.T @ x.eta_d_s * x.v_s + R.T @ x.eta_d_s * x.v_s_t
    )  # eq. 8.28
    alpha1_s = K1t @ R.T @ x.eta_d_s + R.T @ x.eta_d_ss * x.v_s + R.T @ x.eta_d_s * x.v_s_s  # 8.29
    tau = -K2 @ z2 + D @ alpha1 - R.T @ x.b_hat + M @ (sigma1 + alpha1_s * s_dot)  # eq. 8.37
    return {
        "R": R, "z1": z1, "z2": z2, "alpha1": alpha1, "omega": omega, "s_dot": s_dot,
        "sigma1": sigma1, "alpha1_s": alpha1_s, "tau": tau, "K1t": K1t, "K2": K2,
    }  # fmt: skip


def backstepping_law(params: CSADParameters | None = None, *, sym: type = ca.SX) -> ca.Function:
    """Build the maneuvering control law, eq. 8.5-8.37, with the update law 8.19-8.20.

    Parameters
    ----------
    params : CSADParameters, optional
        Vessel whose design-model M and D the law feeds forward.
    sym : {casadi.SX, casadi.MX}
        Symbol type of the Function's inputs.

    Returns
    -------
    casadi.Function ``backstepping_tau``
        Inputs ``eta`` (3) [m, m, rad] NED, ``nu`` (3) body, the path at s (``eta_d``,
        ``eta_d_s``, ``eta_d_ss`` (3 each), ``v_s``, ``v_s_t``, ``v_s_s``), ``b_hat`` (3) bias
        estimate [N, N, N m] NED, gains ``K1`` (3) and ``K2`` (3) diagonals, ``kappa1``, ``mu``.
        Outputs ``tau`` (3) [N, N, N m] body, ``s_dot`` (1/s), ``z1`` (3), ``z2`` (3).
    """
    p = params or CSADParameters()
    x = _Symbols(sym)
    law = _law(p, x)
    return ca.Function(
        "backstepping_tau", [x.eta, x.nu, *x.path, x.b_hat, *x.gains],
        [law["tau"], law["s_dot"], law["z1"], law["z2"]],
        ["eta", "nu", *_PATH_NAMES, "b_hat", *_GAIN_NAMES], ["tau", "s_dot", "z1", "z2"],
    )  # fmt: skip


def alpha1_derivative(params: CSADParameters | None = None) -> ca.Function:
    """sigma1 and alpha1^s derived by the chain rule, beside the closed forms 8.28-8.29.

    alpha1 depends on t and s only through eta_d(s), eta_d^s(s) and v_s(t, s), so
    d alpha1/dt = (d alpha1/d eta) R nu + (d alpha1/d eta_d) eta_d^s s'
    + (d alpha1/d eta_d^s) eta_d^s2 s' + (d alpha1/d v_s) (v_s^t + v_s^s s').
    The terms without s' are sigma1, the coefficient of s' is alpha1^s (eq. 8.25).

    Parameters
    ----------
    params : CSADParameters, optional
        Vessel data (alpha1 itself does not depend on it; the law's other terms do).

    Returns
    -------
    casadi.Function ``backstepping_alpha1_dot``
        Inputs as :func:`backstepping_law` less ``b_hat`` and ``K2``. Outputs
        ``sigma1_derived``, ``alpha1_s_derived``, ``sigma1`` (eq. 8.28), ``alpha1_s`` (8.29).
    """
    p = params or CSADParameters()
    x = _Symbols()
    law = _law(p, x)
    a1 = law["alpha1"]
    R = law["R"]
    sigma1 = ca.jacobian(a1, x.eta) @ (R @ x.nu) + ca.jacobian(a1, x.v_s) * x.v_s_t
    alpha1_s = (
        ca.jacobian(a1, x.eta_d) @ x.eta_d_s
        + ca.jacobian(a1, x.eta_d_s) @ x.eta_d_ss
        + ca.jacobian(a1, x.v_s) * x.v_s_s
    )
    inputs = [x.eta, x.nu, *x.path, x.k1, x.kappa1, x.mu]
    names = ["eta", "nu", *_PATH_NAMES, "K1", "kappa1", "mu"]
    return ca.Function(
        "backstepping_alpha1_dot", inputs, [sigma1, alpha1_s, law["sigma1"], law["alpha1_s"]],
        names, ["sigma1_derived", "alpha1_s_derived", "sigma1", "alpha1_s"],
    )  # fmt: skip


def lyapunov(params: CSADParameters | None = None) -> ca.Function:
    """V1 = z1' z1 / 2 (eq. 8.8) and V2 = V1 + z2' M z2 / 2 (eq. 8.31).

    Parameters
    ----------
    params : CSADParameters, optional
        Vessel whose inertia M weighs z2 in V2.

    Returns
    -------
    casadi.Function ``backstepping_lyapunov``
        Inputs ``z1`` (3), ``z2`` (3). Outputs ``V1``, ``V2``.
    """
    M = ca.DM((params or CSADParameters()).M())
    z1, z2 = ca.SX.sym("z1", 3), ca.SX.sym("z2", 3)
    V1 = 0.5 * ca.dot(z1, z1)
    V2 = V1 + 0.5 * ca.dot(z2, M @ z2)
    return ca.Function("backstepping_lyapunov", [z1, z2], [V1, V2], ["z1", "z2"], ["V1", "V2"])


def closed_loop_check(params: CSADParameters | None = None) -> ca.Function:
    """Build the closed loop of the law, the design model (eq. 3.6-3.7) and the exact bias.

    Parameters
    ----------
    params : CSADParameters, optional
        Vessel of the design model the law is closed around.

    Returns
    -------
    casadi.Function ``backstepping_closed_loop``
        Inputs as :func:`backstepping_law`, with ``b_hat`` the true bias b. Outputs
        ``residual_8_39`` = M z2' + (D + K2) z2 (zero identically), ``V2_dot``,
        ``bound_8_35`` = -z1' K1 z1 - z2' (K2 - I / (4 kappa1)) z2 (for kappa1 > 0), and
        ``bound_kappa0`` = -[z1; z2]' Q [z1; z2] with Q = [[K1, -I/2], [-I/2, (D + D')/2 + K2]],
        the bound that holds for every kappa1 >= 0 (no Young's inequality).
    """
    p = params or CSADParameters()
    x = _Symbols()
    law = _law(p, x)
    M, D = ca.DM(p.M()), ca.DM(p.D())
    R, z1, z2 = law["R"], law["z1"], law["z2"]
    nu_dot = ca.solve(M, law["tau"] + R.T @ x.b_hat - D @ x.nu)  # design model, eq. 3.7
    s_dot = law["s_dot"]
    alpha1_dot = law["sigma1"] + law["alpha1_s"] * s_dot  # eq. 8.25
    z2_dot = nu_dot - alpha1_dot
    r = x.nu[2]
    z1_dot = -r * S @ z1 + x.nu - R.T @ x.eta_d_s * s_dot  # eq. 8.6 (with eta' = R nu)
    V2_dot = ca.dot(z1, z1_dot) + ca.dot(z2, M @ z2_dot)
    residual = M @ z2_dot + (D + law["K2"]) @ z2  # eq. 8.39
    K1, K2 = ca.diag(x.k1), law["K2"]
    bound = -ca.dot(z1, K1 @ z1) - ca.dot(z2, (K2 - ca.DM.eye(3) / (4 * x.kappa1)) @ z2)  # 8.35
    Q = ca.blockcat([[K1, -0.5 * ca.DM.eye(3)], [-0.5 * ca.DM.eye(3), 0.5 * (D + D.T) + K2]])
    z = ca.vertcat(z1, z2)
    bound0 = -ca.dot(z, Q @ z)
    return ca.Function(
        "backstepping_closed_loop", [x.eta, x.nu, *x.path, x.b_hat, *x.gains],
        [residual, V2_dot, bound, bound0],
        ["eta", "nu", *_PATH_NAMES, "b", *_GAIN_NAMES],
        ["residual_8_39", "V2_dot", "bound_8_35", "bound_kappa0"],
    )  # fmt: skip


def kappa0_margin(k1: np.ndarray, k2: np.ndarray, params: CSADParameters | None = None) -> float:
    """Smallest eigenvalue of Q (see :func:`closed_loop_check`): V2 decreases if positive."""
    p = params or CSADParameters()
    D = p.D()
    Q = np.block(
        [[np.diag(k1), -0.5 * np.eye(3)], [-0.5 * np.eye(3), 0.5 * (D + D.T) + np.diag(k2)]]
    )
    return float(np.min(np.linalg.eigvalsh(Q)))
