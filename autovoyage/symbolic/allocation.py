"""Thrust allocation as a CasADi Function, for code generation and the generated-C simulator.

The QP is that of :mod:`autovoyage.allocation.qp` (scaled extended formulation, the force
produced along the demand's unit direction). The function solves it in three tiers, chosen
per call by a ``conditional`` so that only one tier runs:

0. closed form: the equality-constrained optimum f = f0 + W B'(B W B')^-1 (tau - B f0), which
   is the QP's optimum whenever it lies inside every polygon and the multiplier of
   t <= |tau~|, w_s - |tau~| + lambda' d, is not negative (KKT of the full QP);
1. otherwise the QP: with DAQP (``casadi.conic('daqp')``, linked from CasADi's wheel) on
   windows of 3 facets per polygon, re-centred on each answer up to ``WINDOW_STAGES`` times,
   then the full QP; or with OSQP (``plugin="osqp"``) on the full QP;
2. if the answer fails the check (along the demand, limits, failed thrusters), a safe
   projection: the least-norm forces scaled down uniformly into the polygons
   (:func:`safe_projection`, which :class:`~autovoyage.allocation.ThrustAllocator` also
   evaluates when another solver fails: one definition).

Output forces are clipped radially to the thrust limit, so no tier can exceed it.
:func:`allocation_step` adds the azimuth-rate rule (:func:`azimuth_command`): one call per
allocation, for the voyage's step and the allocator alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from autovoyage.allocation.solvers import OSQP_SETTINGS
from autovoyage.allocation.qp import T_BOUND_MAX, AllocationWeights, ScaledQP, build_qp
from autovoyage.symbolic.csad import wrap_angle
from autovoyage.vessel import Azimuths

__all__ = ["AllocationParts", "allocation_parts", "allocation_qp", "allocation_step",
           "azimuth_command", "closed_form", "safe_projection"]

_TOL = 1e-6  # scaled units: tolerance of the checks on a QP result
_DET_MIN = 1e-9  # det(B W B') at or below this: the thrusters in service span less than 3 DOF
# DAQP's primal tolerance (default 1e-6) lets a windowed answer short the demand by ~1e-7 of
# its size near capacity and pass the checks; at 1e-10 the answer is the optimum to 1e-9 N.
DAQP_SETTINGS = {"primal_tol": 1e-10}



def _scipy_to_sparsity(M) -> ca.Sparsity:  # noqa: ANN001 - scipy.sparse matrix
    M = M.tocsc()
    return ca.Sparsity(M.shape[0], M.shape[1], M.indptr.tolist(), M.indices.tolist())


def _direction(tau_s: ca.SX | ca.MX) -> tuple:
    """Unit direction d and size ``|tau~|`` of a scaled demand, free of overflow.

    The same as :func:`~autovoyage.allocation.qp.demand_direction`: d is zero for a zero
    demand and the size is capped at ``T_BOUND_MAX``. SX or MX.
    """
    peak = ca.mmax(ca.fabs(tau_s))
    unit = tau_s / ca.fmax(peak, 1e-300)
    norm = ca.norm_2(unit)
    d = ca.if_else(peak > 0, unit / ca.fmax(norm, 1e-300), ca.DM.zeros(3))
    return d, ca.fmin(peak * norm, T_BOUND_MAX)


def _closed_form(
    qp: ScaledQP, w: AllocationWeights, tau_s: ca.MX, d: ca.MX, size: ca.MX, f_prev_s: ca.MX,
    W: ca.MX,
) -> tuple[ca.MX, ca.MX, ca.MX, ca.MX]:  # fmt: skip
    """Tier 0: the equality-constrained optimum with t = ``|tau~|``, and whether it is the QP's.

    f = f0 + W B'(B W B')^-1 (tau~ - B f0), f0 = w_p / (1 + w_p) W f~_prev, is the optimum of
    the QP whenever it lies inside every polygon and the multiplier of t <= ``|tau~|``, which is
    w_s - eps ``|tau~|`` + lambda' d (eps = 1, lambda = -2 (1 + w_p) (B W B')^-1 (...)), is not
    negative (the KKT conditions of the full QP). Scaled units throughout.

    Returns the forces (2n), the flag, G = B W B' and its determinant.
    """
    f_cf, kkt, G, det_G = _closed_form_kkt(qp, w, tau_s, d, size, f_prev_s, W)
    ok = ca.logic_and(kkt, _inside(f_cf, qp.n_poly, qp.n_thrusters, w.polygon_radius, 0.0))
    return f_cf, ok, G, det_G


def _closed_form_kkt(qp, w, tau_s, d, size, f_prev_s, W):  # noqa: ANN001, ANN202
    """The closed form's forces, the KKT test less the polygons, G and det(G) (SX or MX)."""
    B = ca.DM(qp.B)
    f0 = w.smoothing / (1.0 + w.smoothing) * W * f_prev_s
    G = B @ ca.diag(W) @ B.T
    det_G = _det3(G)
    mult = ca.inv(G + 1e-12 * ca.DM.eye(3)) @ (tau_s - B @ f0)
    f_cf = f0 + W * (B.T @ mult)
    lam = -2.0 * (1.0 + w.smoothing) * mult
    kkt = ca.logic_and(det_G > _DET_MIN, w.shortfall - size + ca.dot(lam, d) >= 0)
    return f_cf, kkt, G, det_G


# Tier 0's polygon test without angles: a force no longer than (1 - _BAND) r meets every
# facet, one longer than (1 + _BAND) r / cos(pi / m) (the circumradius) misses one; only the
# thin band between needs the facet test (atan2, sin, cos per thruster), and it runs lazily.
_BAND = 1e-9
# tier 0's verdict: the QP, the facet test, the closed form; or no thruster in service (then
# the QP's answer is known, f = 0, and DAQP is not called: with every force fixed at zero its
# set-up fails in the generated code)
CASE_QP, CASE_BAND, CASE_CLOSED, CASE_NONE = 0, 1, 2, 3


def _tier0_case(qp, w, f_cf, kkt, in_service):  # noqa: ANN001, ANN202
    """CASE_CLOSED where the closed form is optimal by the cheap test, CASE_BAND where the
    facet test must decide, CASE_NONE without a thruster in service, else CASE_QP."""
    n, m, r = qp.n_thrusters, qp.n_poly, w.polygon_radius
    F = ca.reshape(f_cf, 2, n)
    sq = ca.mmax(ca.sum1(F * F))
    inner = (r * (1 - _BAND)) ** 2
    outer = (r * (1 + _BAND) / np.cos(np.pi / m)) ** 2
    case = ca.if_else(kkt, ca.if_else(sq <= inner, CASE_CLOSED,
                                      ca.if_else(sq > outer, CASE_QP, CASE_BAND)), CASE_QP)
    return ca.if_else(ca.sum1(in_service) < 0.5, CASE_NONE, case)


def closed_form(
    thrusters: Azimuths | None = None, weights: AllocationWeights | None = None
) -> ca.Function:
    """Build tier 0 of :func:`allocation_qp` alone, for back-ends that solve the QP outside it.

    Parameters
    ----------
    thrusters, weights : optional
        CSAD's azimuths and the default weights unless given.

    Returns
    -------
    casadi.Function ``allocation_closed_form_tier``
        Inputs ``tau`` (3) [N, N, N m], ``f_prev`` (2n) [N], ``in_service`` (n). Outputs
        ``f`` (2n) the closed-form forces [N] and ``optimal`` (1): 1 where they are the
        QP's optimum (then t = ``|tau~|``: the demand is produced exactly), else 0.
    """
    thr = thrusters or Azimuths()
    w = weights or AllocationWeights()
    qp = build_qp(thr, w)
    n = thr.count
    tau, f_prev = ca.MX.sym("tau", 3), ca.MX.sym("f_prev", 2 * n)
    in_service = ca.MX.sym("in_service", n)
    tau_s = tau / ca.DM(qp.scale)
    d, size = _direction(tau_s)
    W = ca.reshape(ca.repmat(in_service.T, 2, 1), 2 * n, 1)
    f_cf, ok, _, _ = _closed_form(qp, w, tau_s, d, size, f_prev / thr.thrust_max, W)
    return ca.Function(
        "allocation_closed_form_tier", [tau, f_prev, in_service], [f_cf * thr.thrust_max, ok],
        ["tau", "f_prev", "in_service"], ["f", "optimal"],
    )  # fmt: skip


@dataclass(frozen=True)
class AllocationParts:
    """The allocation in three pieces, so a closed-loop step can fuse the cheap ones.

    ``tier0`` and ``finish`` are SX Functions: a caller that builds in SX inlines them into
    its own expression graph (one straight-line C function, common sub-expressions shared
    with the rest of the step). ``select`` is the one MX piece: a ``conditional`` that runs
    the QP tiers only where tier 0 is not optimal.

    Parameters
    ----------
    tier0 : casadi.Function ``allocation_tier0`` (SX)
        ``tau`` (3), ``f_prev`` (2n), ``in_service`` (n) -> ``f_cf`` (2n) the closed form in
        scaled units and ``case``: ``CASE_CLOSED`` where it is optimal (KKT, and every force
        shorter than the polygons' inradius), ``CASE_BAND`` where a force lies in the thin
        band between in- and circumradius (the facet test decides), ``CASE_NONE`` without a
        thruster in service (f = 0, tier 1), else ``CASE_QP``.
    select : casadi.Function ``allocation_select`` (MX)
        ``case``, ``tau``, ``f_prev``, ``in_service``, ``centre`` (2n: DAQP's first window
        lies around these directions, the last answer or ``f_prev``), ``f_cf`` -> ``out``
        (2n + 2): scaled forces, sigma and tier; the closed form passed through where it is
        optimal, else tiers 1-2. Only the case's branch runs.
    finish : casadi.Function ``allocation_finish`` (SX)
        ``out`` (2n + 2), ``alpha_prev`` (n), ``in_service`` (n), ``dt`` -> the outputs of
        :func:`allocation_step` (the radial clip, then the azimuth rule), then ``f`` (2n)
        the clipped forces [N] before the azimuth rule (the answer a caller may keep as the
        next ``centre``).
    clip : casadi.Function ``allocation_clip`` (SX)
        ``out`` (2n + 2), ``in_service`` (n) -> ``f`` (2n) [N], ``sigma``, ``tier``: the
        outputs of :func:`allocation_qp`.
    """

    tier0: ca.Function
    select: ca.Function
    finish: ca.Function
    clip: ca.Function


def allocation_parts(
    thrusters: Azimuths | None = None, weights: AllocationWeights | None = None, *,
    plugin: str = "daqp",
) -> AllocationParts:  # fmt: skip
    """Build the pieces of :func:`allocation_qp` and :func:`allocation_step`.

    Parameters
    ----------
    thrusters, weights : optional
        CSAD's azimuths and the default weights unless given.
    plugin : str, optional
        CasADi conic plugin of tier 1 (see :func:`allocation_qp`).

    Returns
    -------
    AllocationParts
    """
    thr = thrusters or Azimuths()
    w = weights or AllocationWeights()
    qp = build_qp(thr, w)
    n, f_max = thr.count, thr.thrust_max

    # Tier 0 in SX: closed form of the equality-constrained problem with t = |tau~|.
    tau, f_prev, in_service = ca.SX.sym("tau", 3), ca.SX.sym("f_prev", 2 * n), ca.SX.sym(
        "in_service", n)  # fmt: skip
    tau_s = tau / ca.DM(qp.scale)
    d, size = _direction(tau_s)
    W = ca.reshape(ca.repmat(in_service.T, 2, 1), 2 * n, 1)  # [s_1, s_1, s_2, s_2, ...]
    f_cf, kkt, _, _ = _closed_form_kkt(qp, w, tau_s, d, size, f_prev / f_max, W)
    tier0 = ca.Function("allocation_tier0", [tau, f_prev, in_service],
                        [f_cf, _tier0_case(qp, w, f_cf, kkt, in_service)],
                        ["tau", "f_prev", "in_service"],
                        ["f_cf", "case"], {"cse": True})  # fmt: skip

    # Tiers 1-2 in MX, behind a conditional: they run only where tier 0 is not optimal.
    args = [ca.MX.sym("tau", 3), ca.MX.sym("f_prev", 2 * n), ca.MX.sym("in_service", n),
            ca.MX.sym("centre", 2 * n)]  # fmt: skip
    x_cf, case = ca.MX.sym("f_cf", 2 * n), ca.MX.sym("case")
    solve12 = ca.Function("allocation_tier12", [*args, x_cf], [_tiers12(thr, w, qp, plugin,
                                                                          *args)])  # fmt: skip
    closed = ca.Function("allocation_closed_form", [*args, x_cf], [ca.vertcat(x_cf, 0.0, 0.0)])
    # the band: the facet test decides between the closed form and the QP tiers
    band_pick = ca.Function.conditional("allocation_band_pick", [solve12], closed)
    band = ca.Function("allocation_band", [*args, x_cf], [band_pick(
        _inside(x_cf, qp.n_poly, n, w.polygon_radius, 0.0), *args, x_cf)])  # fmt: skip
    _, size_mx = _direction(args[0] / ca.DM(qp.scale))
    none = ca.Function("allocation_none_in_service", [*args, x_cf],
                       [ca.vertcat(ca.DM.zeros(2 * n), _unmet(0.0, size_mx), 1.0)])  # fmt: skip
    cond = ca.Function.conditional("allocation_select_case", [solve12, band, closed], none)
    select = ca.Function("allocation_select", [case, *args, x_cf], [cond(case, *args, x_cf)],
                         ["case", "tau", "f_prev", "in_service", "centre", "f_cf"],
                         ["out"])  # fmt: skip

    # Radial clip of solver tolerance, exact zero for thrusters out of service; then the
    # azimuth-rate rule. SX.
    out, in_sx = ca.SX.sym("out", 2 * n + 2), ca.SX.sym("in_service", n)
    alpha_prev, dt = ca.SX.sym("alpha_prev", n), ca.SX.sym("dt")
    f_out = out[: 2 * n]
    shrink = ca.fmin(1.0, 1.0 / ca.fmax(_norms(f_out, n), 1e-300))
    Wsx = ca.reshape(ca.repmat(in_sx.T, 2, 1), 2 * n, 1)
    f_clip = Wsx * ca.reshape(ca.repmat(shrink.T, 2, 1), 2 * n, 1) * f_out * f_max
    clip = ca.Function("allocation_clip", [out, in_sx], [f_clip, out[2 * n], out[2 * n + 1]],
                       ["out", "in_service"], ["f", "sigma", "tier"])  # fmt: skip
    thrust, alpha, tau_prod, held = azimuth_command(thr)(f_clip, alpha_prev, in_sx, dt)
    f_applied = ca.reshape(ca.vertcat((thrust * ca.cos(alpha)).T, (thrust * ca.sin(alpha)).T),
                           2 * n, 1)  # fmt: skip
    finish = ca.Function(
        "allocation_finish", [out, alpha_prev, in_sx, dt],
        [thrust, alpha, tau_prod, f_applied, out[2 * n], out[2 * n + 1], held, f_clip],
        ["out", "alpha_prev", "in_service", "dt"],
        ["thrust", "alpha", "tau_produced", "f_applied", "sigma", "tier", "rate_limited", "f"],
    )  # fmt: skip
    return AllocationParts(tier0, select, finish, clip)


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
        CasADi conic plugin of tier 1: ``"daqp"`` (the default; it code-generates and links
        from CasADi's wheel) or ``"osqp"`` (likewise, set up once per memory and updated on
        each call). Others (``"qrqp"``) serve for comparison in CasADi's own evaluation.

    Returns
    -------
    casadi.Function ``allocation_qp``
        Inputs ``tau`` (3) demand [X (N), Y (N), N (N m)] body, ``f_prev`` (2n) previous
        Cartesian forces [fx_1, fy_1, ...] (N), ``in_service`` (n) 1 or 0 per thruster.
        Outputs ``f`` (2n) Cartesian forces (N), ``sigma`` (1) unmet fraction of the demand,
        ``tier`` (1) 0 closed form, 1 QP solver, 2 safe projection.
    """
    n = (thrusters or Azimuths()).count
    parts = allocation_parts(thrusters, weights, plugin=plugin)
    tau, f_prev, in_service = ca.MX.sym("tau", 3), ca.MX.sym("f_prev", 2 * n), ca.MX.sym(
        "in_service", n)  # fmt: skip
    f_cf, case = parts.tier0(tau, f_prev, in_service)
    out = parts.select(case, tau, f_prev, in_service, f_prev, f_cf)  # window 1 around f_prev
    f, sigma, tier = parts.clip(out, in_service)
    return ca.Function(
        "allocation_qp", [tau, f_prev, in_service], [f, sigma, tier],
        ["tau", "f_prev", "in_service"], ["f", "sigma", "tier"],
    )  # fmt: skip


def _tiers12(thr: Azimuths, w: AllocationWeights, qp: ScaledQP, plugin: str, tau: ca.MX,
             f_prev: ca.MX, in_service: ca.MX, centre: ca.MX) -> ca.MX:  # fmt: skip
    """Tiers 1 and 2 in scaled units: [f (2n); sigma; tier] (MX); DAQP's first window is
    centred on the directions of ``centre`` (2n; any unit)."""
    n, m, r = thr.count, qp.n_poly, w.polygon_radius
    f_max = thr.thrust_max
    B = ca.DM(qp.B)
    tau_s = tau / ca.DM(qp.scale)
    d, size = _direction(tau_s)
    W = ca.reshape(ca.repmat(in_service.T, 2, 1), 2 * n, 1)  # [s_1, s_1, s_2, s_2, ...]
    f_cf, _, G, det_G = _closed_form(qp, w, tau_s, d, size, f_prev / f_max, W)

    # Tier 1: the QP. CasADi's conic interfaces set the problem up on every call, at a cost
    # that grows with the rows, so DAQP first sees only a window of the facets of each
    # polygon, around the previous force's direction, then around that answer's; an answer
    # that also meets every other facet is the QP's optimum (a relaxation's optimum that is
    # feasible), else the full QP is solved. OSQP is set up once, so it solves the full QP.
    opts: dict = {"error_on_fail": False}
    if plugin == "daqp":
        opts["daqp"] = DAQP_SETTINGS
    if plugin == "osqp":
        # The Python back-end's settings (one set, chosen by measurement), less warm starting:
        # CasADi's generated call cold-starts each solve.
        opts["osqp"] = {k: v for k, v in OSQP_SETTINGS.items() if k != "warm_starting"}
    big = 1e20
    h = ca.DM(_scipy_to_sparsity(qp.P), qp.P.data)
    # Simple bounds: each force component within [-1, 1] (the square around the thrust
    # circle, so a relaxation that omits facets stays bounded), 0 for thrusters out of
    # service, t within [0, |tau~|].
    free = {"lbx": ca.vertcat(-W, 0.0), "ubx": ca.vertcat(W, size)}
    args = [tau, f_prev, in_service]
    g = ca.vertcat(-2.0 * w.smoothing * W * f_prev / f_max, -w.shortfall)

    def check(x: ca.MX) -> ca.MX:
        f_x, t_x = x[: 2 * n], x[2 * n]
        residual = ca.mmax(ca.fabs(B @ f_x - t_x * d))
        failed_force = ca.mmax(ca.fabs((1 - W) * f_x))
        return ca.logic_and(
            ca.logic_and(residual <= _TOL, failed_force <= _TOL),
            ca.logic_and(ca.logic_and(t_x >= -_TOL, t_x <= size + _TOL),
                         _inside(f_x, m, n, r, _TOL)),
        )  # fmt: skip

    sp_a = _scipy_to_sparsity(qp.A)
    full_qp = ca.conic("allocation_qpsol", plugin, {"h": h.sparsity(), "a": sp_a}, opts)
    a_nz = ca.MX(ca.DM(qp.A.data))
    a_nz[qp.d_col.tolist()] = -d
    x_full = full_qp(
        h=h, g=g, a=ca.MX(sp_a, a_nz),
        lba=ca.vertcat(ca.DM.zeros(3), -big * ca.DM.ones(n * m), 0.0),
        uba=ca.vertcat(ca.DM.zeros(3), ca.kron(in_service, ca.DM.ones(m, 1)) * r, size), **free,
    )["x"]  # fmt: skip
    if plugin == "daqp":
        x_qp = _windowed(w, qp, check, args, x_full, h, g, free, d, size, in_service, f_cf,
                         centre)  # fmt: skip
    else:
        x_qp = x_full

    # Tier 2: least-norm forces, scaled uniformly into the polygons (keeps the direction).
    f_sp, sigma_sp = _projection(qp.B, r, in_service, W, G, det_G, d, size)
    qp_ok = check(x_qp)
    t_qp = ca.fmin(size, ca.fmax(0.0, ca.dot(d, B @ x_qp[: 2 * n])))
    sigma_qp = _unmet(t_qp, size)
    return ca.if_else(
        qp_ok,
        ca.vertcat(x_qp[: 2 * n], sigma_qp, 1.0),
        ca.vertcat(f_sp, sigma_sp, 2.0),
    )  # cheap values: no short circuit needed


WINDOW = 3  # facets of each polygon that a windowed QP sees, centred on a force's direction
WINDOW_STAGES = 4  # windowed QPs, each centred on the last one's answer, before the full QP


def _windowed(  # noqa: ANN202
    w, qp, check, args, x_full, h, g, free, d, size, in_service, f_cf, centre,  # noqa: ANN001
):
    """DAQP on windows of facets: around the previous forces' directions, then the answer's.

    Returns the QP's answer: the first windowed answer that meets every facet (the optimum of
    a relaxation that is feasible is the optimum), else, after ``WINDOW_STAGES`` windows,
    each centred on the last answer's directions, the full QP's. Each stage is a
    ``conditional``, so a later stage runs only when needed.
    """
    n, m, r = qp.n_thrusters, qp.n_poly, w.polygon_radius
    big = 1e20
    half = WINDOW // 2
    sparsity = ca.Sparsity.dense(3 + n * WINDOW + 1, 2 * n + 1)
    solver = ca.conic("allocation_qpsol_window", "daqp", {"h": h.sparsity(), "a": sparsity},
                      {"error_on_fail": False, "daqp": DAQP_SETTINGS})  # fmt: skip

    def window_qp(centre: ca.MX) -> ca.MX:
        rows = [ca.horzcat(ca.DM(qp.B), -d)]
        F = ca.reshape(centre, 2, n)
        for i in range(n):
            k_i = ca.floor(ca.atan2(F[1, i], F[0, i]) / (2 * ca.pi / m) + 0.5)
            for j in range(-half, half + 1):
                phi = (k_i + j) * 2 * ca.pi / m
                rows.append(ca.horzcat(ca.MX.zeros(1, 2 * i), ca.cos(phi), ca.sin(phi),
                                       ca.MX.zeros(1, 2 * n + 1 - 2 * i - 2)))  # fmt: skip
        rows.append(ca.horzcat(ca.MX.zeros(1, 2 * n), 1.0))
        return solver(
            h=h, g=g, a=ca.densify(ca.vertcat(*rows)),
            lba=ca.vertcat(ca.DM.zeros(3), -big * ca.DM.ones(n * WINDOW), 0.0),
            uba=ca.vertcat(ca.DM.zeros(3), ca.kron(in_service, ca.DM.ones(WINDOW, 1)) * r, size),
            **free,
        )["x"]  # fmt: skip

    x_in = ca.MX.sym("x_window", 2 * n + 1)
    keep = ca.Function("allocation_keep_window", [*args, x_in], [x_in])
    # From the last stage back: stage k re-centres on x_in, keeps its answer if it meets every
    # facet, else hands it to stage k + 1; after the last window comes the full QP.
    later = ca.Function("allocation_full_qp", [*args, x_in], [x_full])
    for k in range(WINDOW_STAGES, 1, -1):
        x_k = window_qp(x_in[: 2 * n])
        pick = ca.Function.conditional(f"allocation_window{k}_or_more", [later], keep)
        later = ca.Function(f"allocation_window{k}", [*args, x_in],
                            [pick(check(x_k), *args, x_k)])  # fmt: skip
    # Window 1 around the directions of ``centre``: the last answer of the QP where the caller
    # keeps it (a step's answer is nearly always the last one's, moved a little; the applied
    # force lags it while the azimuths turn), else the previous force; or the closed form's
    # where the thruster was idle.
    prev = ca.reshape(centre, 2, n)
    idle = ca.repmat(ca.sum1(prev * prev) <= 1e-12, 2, 1)
    x_first = window_qp(ca.if_else(ca.reshape(idle, 2 * n, 1), f_cf, centre))
    pick = ca.Function.conditional("allocation_window1_or_more", [later], keep)
    return pick(check(x_first), *args, x_first)


def _projection(
    B_np: np.ndarray, r: float, in_service: ca.MX, W: ca.MX, G: ca.MX, det_G: ca.MX,
    d: ca.MX, size: ca.MX,
) -> tuple[ca.MX, ca.MX]:  # fmt: skip
    """Least-norm forces of the thrusters in service, scaled uniformly into the polygons.

    All in scaled units: ``B_np`` the scaled configuration (3 x 2n ndarray), ``W`` the
    in-service flag per force component, ``G = B diag(W) B'`` and its determinant, ``d`` and
    ``size`` the demand's unit direction and size (see :func:`_direction`). Returns the forces
    f (2n) and the unmet fraction sigma of the demand.

    The least-norm forces are pinv(B diag(W)) d: ``diag(W) B' G^-1 d`` where G is regular
    (two or more thrusters apart); where it is not (one thruster, or all in service at one
    place) each thruster in service takes an equal share of the one-thruster least-squares
    force pinv(B_i) d. Both are exact, so no regularisation error enters. They are scaled by
    the size of the demand or, if less, by what brings the largest force to the polygon's
    inradius ``r``: the direction of the demand is kept, and any size (up to 1e308 N) is
    handled without overflow.
    """
    n = B_np.shape[1] // 2
    B = ca.DM(B_np)
    P = ca.DM(np.vstack([np.linalg.pinv(B_np[:, 2 * i : 2 * i + 2]) for i in range(n)]))
    regular = det_G > _DET_MIN
    f_spread = W * (B.T @ ca.solve(ca.if_else(regular, G, ca.DM.eye(3)), d))
    f_shared = W * (P @ d) / ca.fmax(ca.sum1(in_service), 1.0)
    f_unit = ca.if_else(regular, f_spread, f_shared)
    peak = ca.mmax(_norms(f_unit, n))
    gamma = ca.fmin(size, r / ca.fmax(peak, 1e-300))
    f_sp = gamma * f_unit
    attained = ca.fmin(size, ca.fmax(0.0, ca.dot(B @ f_sp, d)))
    return f_sp, _unmet(attained, size)


def _unmet(t: ca.MX, size: ca.MX) -> ca.MX:
    """Unmet fraction 1 - t / ``|tau~|`` of a demand of size ``size`` (0 for a zero demand)."""
    return ca.if_else(size > 0, 1.0 - t / ca.fmax(size, 1e-300), 0.0)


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
    d, size = _direction(tau_s)
    f_sp, sigma_sp = _projection(qp.B, w.polygon_radius, in_service, W, G, _det3(G), d, size)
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


def _inside(f: ca.MX, m: int, n: int, r: float, tol: float) -> ca.MX:
    """Return whether every force vector satisfies all m facets: a_k' f_i <= r + tol.

    The facet that binds first on a vector is the one whose normal lies nearest to the
    vector's direction, k = round(angle / (2 pi / m)): one facet per thruster is checked,
    not m, and the answer is the same.
    """
    F = ca.reshape(f, 2, n)  # column i is f_i
    width = 2 * np.pi / m
    phi = ca.floor(ca.atan2(F[1, :], F[0, :]) / width + 0.5) * width
    return ca.mmax(ca.cos(phi) * F[0, :] + ca.sin(phi) * F[1, :]) <= r + tol


def allocation_step(
    thrusters: Azimuths | None = None, weights: AllocationWeights | None = None, *,
    plugin: str = "daqp",
) -> ca.Function:  # fmt: skip
    """One allocation as the simulator and the allocator run it: QP, then the azimuth rule.

    :func:`allocation_qp` followed by :func:`azimuth_command`, in one Function, so that one
    generated call does a whole allocation (the voyage's step and
    :class:`~autovoyage.allocation.ThrustAllocator` both use it).

    Parameters
    ----------
    thrusters, weights : optional
        CSAD's azimuths and the default weights unless given.
    plugin : {"daqp", "osqp"}, optional
        The QP solver of :func:`allocation_qp`.

    Returns
    -------
    casadi.Function ``allocation_step``
        Inputs ``tau`` (3) [N, N, N m], ``f_prev`` (2n) the Cartesian forces applied at the
        last step [N], ``alpha_prev`` (n) [rad], ``in_service`` (n), ``dt`` [s] (<= 0: no rate
        limit). Outputs ``thrust`` (n) [N], ``alpha`` (n) [rad], ``tau_produced`` (3),
        ``f_applied`` (2n) the Cartesian forces of thrust and alpha [N], ``sigma`` (1) the
        unmet fraction, ``tier`` (1), ``rate_limited`` (1).
    """
    n = (thrusters or Azimuths()).count
    parts = allocation_parts(thrusters, weights, plugin=plugin)
    tau, f_prev = ca.MX.sym("tau", 3), ca.MX.sym("f_prev", 2 * n)
    alpha_prev, in_service = ca.MX.sym("alpha_prev", n), ca.MX.sym("in_service", n)
    dt = ca.MX.sym("dt")
    f_cf, case = parts.tier0(tau, f_prev, in_service)
    out = parts.select(case, tau, f_prev, in_service, f_prev, f_cf)  # window 1 around f_prev
    return ca.Function(
        "allocation_step", [tau, f_prev, alpha_prev, in_service, dt],
        parts.finish(out, alpha_prev, in_service, dt)[:7],
        ["tau", "f_prev", "alpha_prev", "in_service", "dt"],
        ["thrust", "alpha", "tau_produced", "f_applied", "sigma", "tier", "rate_limited"],
    )  # fmt: skip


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
    step = wrap_angle(angle - alpha_prev)
    max_step = thr.azimuth_rate_max * dt
    held = ca.logic_and(dt > 0, ca.fabs(step) > max_step)
    angle = wrap_angle(ca.if_else(held, alpha_prev + ca.sign(step) * max_step, angle))
    # one sine and cosine per thruster: of the angle it is set to (atan2's, or the held one)
    c, s = ca.cos(angle), ca.sin(angle)
    along = fx * c + fy * s
    thrust = ca.if_else(held, ca.fmin(ca.fmax(along, 0.0), f_max), thrust) * in_service
    lx, ly = ca.DM(thr.positions[:, 0]), ca.DM(thr.positions[:, 1])
    gx, gy = thrust * c, thrust * s
    tau = ca.vertcat(ca.sum1(gx), ca.sum1(gy), ca.sum1(lx * gy - ly * gx))
    return ca.Function(
        "allocation_azimuths", [f, alpha_prev, in_service, dt],
        [thrust, angle, tau, ca.mmax(held)], ["f", "alpha_prev", "in_service", "dt"],
        ["thrust", "alpha", "tau", "rate_limited"],
    )  # fmt: skip
