"""Independent references for the allocation tests: they share no code with the allocator.

- :func:`circle_capacity`: the largest size along a direction that six round thrust limits
  allow, bracketed by two LPs on fine polygons (inscribed: a lower bound; circumscribed: an
  upper bound), with HiGHS;
- :func:`least_thrust`: the least sum of f_i^2 producing a demand under round limits, with
  scipy's SLSQP (the true circles, not polygons).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog, minimize

from autovoyage.vessel import Azimuths

THR = Azimuths()
F_MAX = THR.thrust_max


def configuration() -> np.ndarray:
    """B (3 x 12) of Cartesian forces [fx_1, fy_1, ...] in N to [X, Y, N] (N, N, N m)."""
    lx, ly = THR.positions.T
    B = np.zeros((3, 12))
    B[0, 0::2], B[1, 1::2], B[2, 0::2], B[2, 1::2] = 1.0, 1.0, -ly, lx
    return B


def circle_capacity(direction: np.ndarray, sides: int = 1024) -> tuple[float, float]:
    """Bracket the largest s with s * direction attainable under |f_i| <= f_max.

    Returns (lower, upper) [in units of ``direction``]: the LP optimum on the inscribed and on
    the circumscribed ``sides``-gon (relative gap 1 - cos(pi / sides), 4.7e-6 at 1024).
    """
    B = configuration()
    ang = 2 * np.pi * np.arange(sides) / sides
    facet = np.column_stack([np.cos(ang), np.sin(ang)])
    A_ub = np.kron(np.eye(6), facet)
    out = []
    for radius in (F_MAX * np.cos(np.pi / sides), F_MAX):
        # variables [f (12), s]: maximise s subject to B f = s d and the facets
        A_eq = np.hstack([B, -np.asarray(direction, float)[:, None]])
        res = linprog(
            np.r_[np.zeros(12), -1.0], A_ub=np.hstack([A_ub, np.zeros((6 * sides, 1))]),
            b_ub=np.full(6 * sides, radius), A_eq=A_eq, b_eq=np.zeros(3),
            bounds=[(None, None)] * 12 + [(0, None)], method="highs",
        )  # fmt: skip
        assert res.status == 0, res.message
        out.append(-res.fun)
    return out[0], out[1]


def least_thrust(tau: np.ndarray) -> float:
    """Least sum of f_i^2 [N^2] producing ``tau`` under the round limits.

    SLSQP from the unconstrained least-norm forces pinv(B) tau, and again from them scaled
    into the limits if that stalls; the answer must meet the demand and the limits to 1e-9.
    """
    B = configuration()
    f_ln = np.linalg.pinv(B) @ tau
    cons = [
        {"type": "eq", "fun": lambda f: B @ f - tau, "jac": lambda f: B},
        {"type": "ineq", "fun": lambda f: F_MAX**2 - f[0::2] ** 2 - f[1::2] ** 2},
    ]
    peak = np.max(np.hypot(f_ln[0::2], f_ln[1::2]))
    for start in (f_ln, f_ln * min(1.0, 0.99 * F_MAX / peak)):
        res = minimize(lambda f: f @ f, start, jac=lambda f: 2 * f, constraints=cons,
                       method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})  # fmt: skip
        f = res.x
        feasible = (np.max(np.abs(B @ f - tau)) <= 1e-9
                    and np.max(np.hypot(f[0::2], f[1::2])) <= F_MAX + 1e-9)  # fmt: skip
        if feasible:
            return float(f @ f)
    raise AssertionError(f"SLSQP found no feasible optimum for {tau}: {res.message}")
