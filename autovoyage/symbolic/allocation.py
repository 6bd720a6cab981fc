"""Thrust allocation as a CasADi Function, for code generation and the generated-C simulator.

The QP is that of :mod:`autovoyage.allocation.qp` (scaled extended formulation, demand-aligned
slack). The function solves it in three tiers, chosen per call by a ``conditional`` so that
only one tier runs:

0. closed form: the equality-constrained optimum f = f0 + W B'(B W B')^-1 (tau - B f0), which
   is the QP's optimum whenever it lies inside every polygon and the shortfall's multiplier
   condition w_s + lambda' tau >= 0 holds (KKT of the full QP);
1. otherwise the full QP with DAQP (``casadi.conic('daqp')``, linked from CasADi's wheel);
2. if DAQP's answer fails the check (residual, limits, failed thrusters), a safe projection:
   the least-norm forces scaled down uniformly into the polygons (:func:`safe_projection`,
   which :class:`~autovoyage.allocation.ThrustAllocator` also evaluates when another solver
   fails: one definition).

Output forces are clipped radially to the thrust limit, so no tier can exceed it.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from autovoyage.allocation.qp import AllocationWeights, build_qp
from autovoyage.vessel import Azimuths

__all__ = ["allocation_qp", "azimuth_command", "safe_projection"]

_TOL = 1e-6  # scaled units: tolerance of the checks on a QP result
_DET_MIN = 1e-9  # det(B W B') at or below this: the thrusters in service span less than 3 DOF


def _scipy_to_sparsity(M) -> ca.Sparsity:  # noqa: ANN001 - scipy.sparse matrix
    M = M.tocsc()
    return ca.Sparsity(M.shape[0], M.shape[1], M.indptr.tolist(), M.indices.tolist())


def allocation_qp(
    thrusters: Azimuths | None = None, weights: AllocationWeights | None = None, *,
    plugin: str = "daqp",
) -> ca.Function:  # fmt: skip
    """Build the allocation Function ``allocation_qp``.

    Parameters
    ----------
    thrusters, weights : optional
        CSAD's azimuths and the default weights unless given.
    plugin : str, optional
        CasADi conic plugin of tier 1. DAQP is the one that code-generates and links from
        CasADi's wheel; others (``"qrqp"``, ``"osqp"``) serve for comparison.

    Returns
    -------
    casadi.Function ``allocation_qp``
        Inputs ``tau`` (3) demand [X (N), Y (N), N (N m)] body, ``f_prev`` (2n) previous
        Cartesian forces [fx_1, fy_1, ...] (N), ``in_service`` (n) 1 or 0 per thruster.
        Outputs ``f`` (2n) Cartesian forces (N), ``sigma`` (1) unmet fraction of the demand,
        ``tier`` (1) 0 closed form, 1 DAQP, 2 safe projection.
    """
    thr = thrusters or Azimuths()
    w = weights or AllocationWeights()
    qp = build_qp(thr, w)
    n, m, r = thr.count, qp.n_poly, w.polygon_radius
    f_max = thr.thrust_max
    B = ca.DM(qp.B)
    facet = ca.DM(qp.A[3 : 3 + m, :2].toarray())  # the m outward normals, same for all

    tau = ca.MX.sym("tau", 3)
    f_prev = ca.MX.sym("f_prev", 2 * n)
    in_service = ca.MX.sym("in_service", n)
    tau_s = tau / ca.DM(qp.scale)
    W = ca.repmat(in_service.T, 2, 1)
    W = ca.reshape(W, 2 * n, 1)  # [s_1, s_1, s_2, s_2, ...]

    # Tier 0: closed form of the equality-constrained problem with sigma = 0.
    f0 = w.smoothing / (1.0 + w.smoothing) * W * f_prev / f_max
    G = B @ ca.diag(W) @ B.T
    det_G = _det3(G)
    G_inv = ca.inv(G + 1e-12 * ca.DM.eye(3))
    mult = G_inv @ (tau_s - B @ f0)
    f_cf = f0 + W * (B.T @ mult)
    lam = -2.0 * (1.0 + w.smoothing) * mult
    cf_ok = ca.logic_and(
        ca.logic_and(det_G > _DET_MIN, w.shortfall + ca.dot(lam, tau_s) >= 0),
        _inside(f_cf, facet, n, r, 0.0),
    )

    # Tier 1: the QP with DAQP. First with only the 3 facets of each polygon nearest the
    # closed-form force's direction (22 rows instead of 100: DAQP's set-up cost, which
    # CasADi's interface pays on every call, scales with them); the answer is the QP's
    # optimum when it also meets every other facet, else the full QP is solved.
    opts = {"error_on_fail": False}
    if plugin == "qrqp":
        opts.update(print_iter=False, print_header=False, print_info=False)
    big = 1e20
    h = ca.DM(_scipy_to_sparsity(qp.P), qp.P.data)
    free = {"lbx": -big * ca.DM.ones(2 * n + 1), "ubx": big * ca.DM.ones(2 * n + 1)}
    args = [tau, f_prev, in_service]
    g = ca.vertcat(-2.0 * w.smoothing * W * f_prev / f_max, w.shortfall)

    def check(x: ca.MX) -> ca.MX:
        f_x, sigma_x = x[: 2 * n], x[2 * n]
        residual = ca.mmax(ca.fabs(B @ f_x + sigma_x * tau_s - tau_s))
        failed_force = ca.mmax(ca.fabs((1 - W) * f_x))
        return ca.logic_and(
            ca.logic_and(residual <= _TOL, failed_force <= _TOL),
            ca.logic_and(ca.logic_and(sigma_x >= -_TOL, sigma_x <= 1 + _TOL),
                         _inside(f_x, facet, n, r, _TOL)),
        )  # fmt: skip

    near = 3
    rows = [ca.horzcat(B, tau_s)]
    F_cf = ca.reshape(f_cf, 2, n)
    for i in range(n):
        k_i = ca.floor(ca.atan2(F_cf[1, i], F_cf[0, i]) / (2 * ca.pi / m) + 0.5)
        for d in (-1, 0, 1):
            phi = (k_i + d) * 2 * ca.pi / m
            rows.append(ca.horzcat(ca.MX.zeros(1, 2 * i), ca.cos(phi), ca.sin(phi),
                                   ca.MX.zeros(1, 2 * n + 1 - 2 * i - 2)))  # fmt: skip
    rows.append(ca.horzcat(ca.MX.zeros(1, 2 * n), 1.0))
    a_near = ca.densify(ca.vertcat(*rows))
    near_qp = ca.conic("allocation_qpsol_near", plugin,
                       {"h": h.sparsity(), "a": a_near.sparsity()}, opts)  # fmt: skip
    x_near = near_qp(
        h=h, g=g, a=a_near, lba=ca.vertcat(tau_s, -big * ca.DM.ones(n * near), 0.0),
        uba=ca.vertcat(tau_s, ca.kron(in_service, ca.DM.ones(near, 1)) * r, 1.0), **free,
    )["x"]  # fmt: skip

    sp_a = _scipy_to_sparsity(qp.A)
    full_qp = ca.conic("allocation_qpsol", plugin, {"h": h.sparsity(), "a": sp_a}, opts)
    a_nz = ca.MX(ca.DM(qp.A.data))
    a_nz[qp.tau_col.tolist()] = tau_s
    x_full = full_qp(
        h=h, g=g, a=ca.MX(sp_a, a_nz), lba=ca.vertcat(tau_s, -big * ca.DM.ones(n * m), 0.0),
        uba=ca.vertcat(tau_s, ca.kron(in_service, ca.DM.ones(m, 1)) * r, 1.0), **free,
    )["x"]  # fmt: skip
    # Explicit conditionals, so that each QP is solved at most once and only when needed
    # (an if_else(..., True) per output would solve the same QP once per output).
    x_in = ca.MX.sym("x_near", 2 * n + 1)
    solve_full = ca.Function("allocation_full_qp", [*args, x_in], [x_full])
    keep = ca.Function("allocation_keep_near", [*args, x_in], [x_in])
    pick = ca.Function.conditional("allocation_near_or_full", [solve_full], keep)
    x_qp = pick(check(x_near), *args, x_near)  # case 0: near answer fails -> full QP

    # Tier 2: least-norm forces, scaled uniformly into the polygons (keeps the direction).
    f_sp, sigma_sp = _projection(qp.B, r, in_service, W, G, det_G, tau_s)
    qp_ok = check(x_qp)
    tier12 = ca.if_else(
        qp_ok,
        ca.vertcat(x_qp[: 2 * n], ca.fmin(1.0, ca.fmax(0.0, x_qp[2 * n])), 1.0),
        ca.vertcat(f_sp, sigma_sp, 2.0),
    )  # cheap values: no short circuit needed
    solve12 = ca.Function("allocation_tier12", args, [tier12])
    closed = ca.Function("allocation_closed_form", args, [ca.vertcat(f_cf, 0.0, 0.0)])
    select = ca.Function.conditional("allocation_select", [solve12], closed)
    out = select(cf_ok, *args)  # case 0: the closed form is not optimal -> QP tiers
    f_out, sigma_out, tier = out[: 2 * n], out[2 * n], out[2 * n + 1]
    # Radial clip of solver tolerance, and exact zero for thrusters out of service.
    norms = _norms(f_out, n)
    shrink = ca.fmin(1.0, 1.0 / ca.fmax(norms, 1e-300))
    shrink2 = ca.reshape(ca.repmat(shrink.T, 2, 1), 2 * n, 1)
    f_out = W * shrink2 * f_out * f_max
    return ca.Function(
        "allocation_qp", [tau, f_prev, in_service], [f_out, sigma_out, tier],
        ["tau", "f_prev", "in_service"], ["f", "sigma", "tier"],
    )  # fmt: skip


def _projection(
    B_np: np.ndarray, r: float, in_service: ca.MX, W: ca.MX, G: ca.MX, det_G: ca.MX, tau_s: ca.MX
) -> tuple[ca.MX, ca.MX]:
    """Least-norm forces of the thrusters in service, scaled uniformly into the polygons.

    All in scaled units: ``B_np`` the scaled configuration (3 x 2n ndarray), ``W`` the
    in-service flag per force component, ``G = B diag(W) B'`` and its determinant. Returns the
    forces f (2n) and the unmet fraction sigma of ``tau_s``.

    The least-norm forces are pinv(B diag(W)) tau: ``diag(W) B' G^-1 tau`` where G is regular
    (two or more thrusters apart); where it is not (one thruster, or all in service at one
    place) each thruster in service takes an equal share of the one-thruster least-squares
    force pinv(B_i) tau. Both are exact, so no regularisation error enters. Uniform scaling
    keeps the direction of the demand; the polygon's inradius ``r`` is the bound.
    """
    n = B_np.shape[1] // 2
    B = ca.DM(B_np)
    P = ca.DM(np.vstack([np.linalg.pinv(B_np[:, 2 * i : 2 * i + 2]) for i in range(n)]))
    regular = det_G > _DET_MIN
    f_spread = W * (B.T @ ca.solve(ca.if_else(regular, G, ca.DM.eye(3)), tau_s))
    f_shared = W * (P @ tau_s) / ca.fmax(ca.sum1(in_service), 1.0)
    f_ln = ca.if_else(regular, f_spread, f_shared)
    peak = ca.mmax(_norms(f_ln, n))
    gamma = ca.fmin(1.0, r / ca.fmax(peak, 1e-300))
    f_sp = gamma * f_ln
    produced = B @ f_sp
    attained = ca.dot(produced, tau_s) / ca.fmax(ca.dot(tau_s, tau_s), 1e-300)
    return f_sp, 1.0 - ca.fmin(1.0, ca.fmax(0.0, attained))


def safe_projection(
    thrusters: Azimuths | None = None, weights: AllocationWeights | None = None
) -> ca.Function:
    """Build tier 2 of :func:`allocation_qp` alone: the allocation's safe fallback.

    The least-norm forces of the thrusters in service, scaled down uniformly until every
    force lies in its polygon: within every thrust limit, in the direction of the demand (in
    the QP's scaled units), and attaining what that direction allows of it.

    Parameters
    ----------
    thrusters, weights : optional
        CSAD's azimuths and the default weights unless given.

    Returns
    -------
    casadi.Function ``allocation_safe_projection``
        Inputs ``tau`` (3) demand [X (N), Y (N), N (N m)] body, ``in_service`` (n) 1 or 0 per
        thruster. Outputs ``f`` (2n) Cartesian forces [fx_1, fy_1, ...] (N), ``sigma`` (1)
        unmet fraction of the demand, in [0, 1].
    """
    thr = thrusters or Azimuths()
    w = weights or AllocationWeights()
    qp = build_qp(thr, w)
    n = thr.count
    tau = ca.MX.sym("tau", 3)
    in_service = ca.MX.sym("in_service", n)
    tau_s = tau / ca.DM(qp.scale)
    W = ca.reshape(ca.repmat(in_service.T, 2, 1), 2 * n, 1)
    B = ca.DM(qp.B)
    G = B @ ca.diag(W) @ B.T
    f_sp, sigma_sp = _projection(qp.B, w.polygon_radius, in_service, W, G, _det3(G), tau_s)
    return ca.Function(
        "allocation_safe_projection", [tau, in_service], [f_sp * thr.thrust_max, sigma_sp],
        ["tau", "in_service"], ["f", "sigma"],
    )  # fmt: skip


def _det3(G: ca.MX) -> ca.MX:
    """Return the determinant of a 3 x 3 matrix by cofactors.

    Unlike ``ca.det``, whose LU fails on a singular matrix in CasADi's own evaluation, it
    gives 0 there (one thruster in service, or none).
    """
    return (
        G[0, 0] * (G[1, 1] * G[2, 2] - G[1, 2] * G[2, 1])
        - G[0, 1] * (G[1, 0] * G[2, 2] - G[1, 2] * G[2, 0])
        + G[0, 2] * (G[1, 0] * G[2, 1] - G[1, 1] * G[2, 0])
    )


def _norms(f: ca.MX, n: int) -> ca.MX:
    F = ca.reshape(f, 2, n)
    return ca.sqrt(ca.sum1(F * F)).T


def _inside(f: ca.MX, facet: ca.DM, n: int, r: float, tol: float) -> ca.MX:
    """Return whether every force vector satisfies all facets a_k' f_i <= r + tol."""
    F = ca.reshape(f, 2, n)  # column i is f_i
    return ca.mmax(facet @ F) <= r + tol


def azimuth_command(thrusters: Azimuths | None = None) -> ca.Function:
    """Thrust and azimuth angle from Cartesian forces, with the azimuth-rate rule.

    An azimuth whose force direction lies more than ``azimuth_rate_max * dt`` from its
    previous angle turns by that much towards it and gives the projection of its force on
    the new direction, clipped to [0, f_max]; ``dt <= 0`` applies no rate limit. A thruster
    with (almost) no force keeps its angle; one out of service gives no thrust.

    Parameters
    ----------
    thrusters : Azimuths, optional
        The azimuths: count, thrust limit and azimuth rate (default: CSAD's six).

    Returns
    -------
    casadi.Function ``allocation_azimuths``
        Inputs ``f`` (2n) Cartesian forces (N), ``alpha_prev`` (n) rad, ``in_service`` (n),
        ``dt`` (s). Outputs ``thrust`` (n) N, ``alpha`` (n) rad in (-pi, pi], ``tau`` (3)
        produced [N, N, N m], ``rate_limited`` (1 if any azimuth was held back).
    """
    thr = thrusters or Azimuths()
    n, f_max = thr.count, thr.thrust_max
    f, alpha_prev = ca.SX.sym("f", 2 * n), ca.SX.sym("alpha_prev", n)
    in_service, dt = ca.SX.sym("in_service", n), ca.SX.sym("dt")
    fx, fy = f[0::2], f[1::2]
    norm = ca.sqrt(fx**2 + fy**2)
    thrust = ca.fmin(norm, f_max)
    idle = norm < 1e-9 * f_max
    angle = ca.if_else(idle, alpha_prev, ca.atan2(fy, fx))
    step = ca.atan2(ca.sin(angle - alpha_prev), ca.cos(angle - alpha_prev))  # wrapped
    max_step = thr.azimuth_rate_max * dt
    held = ca.logic_and(dt > 0, ca.fabs(step) > max_step)
    angle = ca.if_else(held, alpha_prev + ca.sign(step) * max_step, angle)
    along = fx * ca.cos(angle) + fy * ca.sin(angle)
    thrust = ca.if_else(held, ca.fmin(ca.fmax(along, 0.0), f_max), thrust) * in_service
    angle = ca.atan2(ca.sin(angle), ca.cos(angle))
    lx, ly = ca.DM(thr.positions[:, 0]), ca.DM(thr.positions[:, 1])
    gx, gy = thrust * ca.cos(angle), thrust * ca.sin(angle)
    tau = ca.vertcat(ca.sum1(gx), ca.sum1(gy), ca.sum1(lx * gy - ly * gx))
    return ca.Function(
        "allocation_azimuths", [f, alpha_prev, in_service, dt],
        [thrust, angle, tau, ca.mmax(held)], ["f", "alpha_prev", "in_service", "dt"],
        ["thrust", "alpha", "tau", "rate_limited"],
    )  # fmt: skip
