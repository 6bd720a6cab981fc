"""PID tracking controller of the thesis, eq. 8.46-8.48 (Lindegaard and Fossen 2003)."""

from __future__ import annotations

import casadi as ca

from autovoyage.symbolic.csad import rotation
from autovoyage.vessel import CSADParameters

__all__ = ["pid_law"]


def pid_law(params: CSADParameters | None = None, *, sym: type = ca.SX) -> ca.Function:
    """Build tau = -M (K_i R' xi + K_p R' eta_e + K_d nu_e) + D nu_d, xi' = eta_e, s' = v_s.

    The desired velocity is the path's, nu_d = R(psi)' eta_d^s v_s (eq. 8.48: omega = 0).

    Parameters
    ----------
    params : CSADParameters, optional
        Vessel whose M scales the gains and whose D feeds forward the path velocity.
    sym : {casadi.SX, casadi.MX}
        Symbol type of the Function's inputs.

    Returns
    -------
    casadi.Function ``pid_tau``
        Inputs ``eta`` (3), ``nu`` (3), ``xi`` (3) integral state [m s, m s, rad s], ``eta_d``
        (3), ``eta_d_s`` (3), ``v_s`` (1), gain diagonals ``Kp`` (3) [1/s^2], ``Ki`` (3)
        [1/s^3], ``Kd`` (3) [1/s]. Outputs ``tau`` (3) body, ``xi_dot`` (3), ``s_dot`` (1).
    """
    p = params or CSADParameters()
    M, D = ca.DM(p.M()), ca.DM(p.D())
    eta, nu, xi = sym.sym("eta", 3), sym.sym("nu", 3), sym.sym("xi", 3)
    eta_d, eta_d_s, v_s = sym.sym("eta_d", 3), sym.sym("eta_d_s", 3), sym.sym("v_s")
    kp, ki, kd = sym.sym("Kp", 3), sym.sym("Ki", 3), sym.sym("Kd", 3)
    R = rotation(eta[2])
    eta_e = eta - eta_d
    nu_d = R.T @ eta_d_s * v_s  # velocity of the path point, body frame
    nu_e = nu - nu_d
    tau = -M @ (ki * (R.T @ xi) + kp * (R.T @ eta_e) + kd * nu_e) + D @ nu_d  # eq. 8.47
    return ca.Function(
        "pid_tau", [eta, nu, xi, eta_d, eta_d_s, v_s, kp, ki, kd], [tau, eta_e, v_s],
        ["eta", "nu", "xi", "eta_d", "eta_d_s", "v_s", "Kp", "Ki", "Kd"],
        ["tau", "xi_dot", "s_dot"],
    )  # fmt: skip
