"""Solver back-ends of the allocation QP.

- ``"c"``: the generated C of :func:`autovoyage.symbolic.allocation.allocation_step` (closed
  form where it is optimal, else DAQP on windows of facets, else a safe projection; then the
  azimuth-rate rule), one call through its buffer;
- ``"osqp"``: the closed form where it is optimal, else OSQP's own API, set up once, updated
  and warm-started each step;
- ``"daqp"``, ``"quadprog"`` (or any other solver qpsolvers knows): dense, through qpsolvers.

The OSQP and qpsolvers back-ends' ``solve(step)`` returns ``(z, status)``: z = [f~; t]
scaled, or None when the solver did not report an optimal solution. The generated back-end's
``step(...)`` does the whole allocation; its status :data:`PROJECTED` marks the answers of its
own safe projection (:func:`autovoyage.symbolic.allocation.safe_projection`), which the
allocator takes and counts as fallbacks.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from autovoyage.allocation.qp import ScaledQP
from autovoyage.errors import InputError
from autovoyage.types import FloatArray

__all__ = ["OSQP_SETTINGS", "PROJECTED", "SOLVERS", "StepData", "make_solver"]

SOLVERS = ("c", "osqp", "daqp", "quadprog")
PROJECTED = "fallback"  # status of a result that is the back-end's own safe projection


@dataclass(frozen=True)
class StepData:
    """Per-step data of the scaled QP (see :class:`ScaledQP`).

    Parameters
    ----------
    tau : ndarray, shape (3,)
        tau~, the demand [N, N, N m] over ``ScaledQP.scale``.
    d : ndarray, shape (3,)
        Its unit direction (zero for a zero demand), from
        :func:`~autovoyage.allocation.qp.demand_direction`.
    size : float
        ``|tau~|``, the upper bound of t.
    f_prev : ndarray, shape (2n,)
        f~_prev, the Cartesian forces [N] applied at the previous step over f_max, body frame.
    in_service : ndarray of bool, shape (n,)
        True for each thruster that may produce force.
    q : ndarray, shape (2n + 1,)
        Linear cost, from :meth:`ScaledQP.linear_cost`.
    l : ndarray, shape (3 + n m + 1,)
        Lower bounds (0 on rows 0-2).
    u : ndarray, shape (3 + n m + 1,)
        Upper bounds: 0 on rows 0-2, polygons of thrusters out of service at 0, ``size`` on t.
    """

    tau: FloatArray  # tau~, shape (3,)
    d: FloatArray  # tau~ / |tau~|, shape (3,)
    size: float  # |tau~|
    f_prev: FloatArray  # f~_prev, shape (2n,)
    in_service: np.ndarray  # bool, shape (n,)
    q: FloatArray
    l: FloatArray
    u: FloatArray


class GeneratedSolver:
    """The generated C ``allocation_step``: QP and azimuth rule in one call, for CSAD's default
    thrusters and weights.

    The generated code checks its own answers (tier 2 is its safe projection) and clips to the
    limits, so :class:`~autovoyage.allocation.ThrustAllocator` takes its outputs as they are.
    """

    name = "c"

    def __init__(self) -> None:
        from autovoyage.codegen import load_generated

        self._f = load_generated("allocation_step")
        self.tiers = np.zeros(3, dtype=int)  # calls answered by closed form, DAQP, projection

    def step(
        self, tau: FloatArray, f_prev: FloatArray, alpha_prev: FloatArray,
        in_service: np.ndarray, dt: float,
    ) -> tuple[FloatArray, ...]:  # fmt: skip
        """One allocation in physical units; see ``allocation_step``'s outputs (copies)."""
        tau_in, f_prev_in, alpha_in, service_in, dt_in = self._f.inputs
        tau_in[:, 0] = tau
        f_prev_in[:, 0] = f_prev
        alpha_in[:, 0] = alpha_prev
        service_in[:, 0] = in_service
        dt_in[0, 0] = dt
        self._f.trigger()
        out = tuple(o[:, 0].copy() for o in self._f.outputs)
        self.tiers[int(out[5][0])] += 1
        return out


OSQP_SETTINGS = {
    "eps_abs": 1e-6, "eps_rel": 1e-6, "max_iter": 4000, "polishing": True,
    "polish_refine_iter": 3, "warm_starting": True, "scaling": 0, "rho": 1.0,
    "adaptive_rho": True, "check_termination": 25, "verbose": False,
}  # fmt: skip
"""OSQP's settings, from ``benchmarks/bench_allocation.py --osqp-grid``: on 1000 near-capacity
demands eps 1e-6 without scaling, rho 1 falls back on 111 (scaling 10: 390; eps 1e-4: 478-526)."""


class OSQPSolver:
    """OSQP's own API: set up once; each step updates q, the bounds and the -d column.

    Where the closed form is the QP's optimum (:func:`~autovoyage.symbolic.allocation.
    closed_form`, the generated allocation's tier 0) it is taken as is and OSQP is not
    called; elsewhere OSQP warm-starts from its previous solution, and polishing refines the
    ADMM iterate with an active-set step, which lands on the exact optimum when it guesses
    the active set. An iterate whose polish succeeded is accepted even if ADMM itself stopped
    short (the allocator then checks it against the limits and the demand's direction).
    """

    name = "osqp"

    def __init__(self, qp: ScaledQP, closed_form: object | None = None) -> None:
        import osqp  # here: with the generated allocation (the default) it is never needed

        self._solver = osqp.OSQP()
        self._solver.setup(
            P=qp.P, q=np.zeros(qp.P.shape[0]), A=qp.A, l=qp.l, u=qp.u, **OSQP_SETTINGS
        )
        self._d_idx = qp.d_col
        self._scale = qp.scale
        self._closed_form = closed_form
        self.osqp_calls = 0  # steps that needed OSQP (the closed form was not optimal)

    def solve(self, step: StepData) -> tuple[FloatArray | None, str]:
        """Take the closed form where it is optimal, else update the step's data and solve."""
        if self._closed_form is not None:
            f, optimal = self._closed_form(
                step.tau * self._scale, step.f_prev * self._scale[0], step.in_service
            )
            if float(optimal) > 0.5:
                return np.append(np.asarray(f).ravel() / self._scale[0], step.size), "closed form"
        self.osqp_calls += 1
        self._solver.update(q=step.q, l=step.l, u=step.u, Ax=-step.d, Ax_idx=self._d_idx)
        res = self._solver.solve(raise_error=False)
        status = str(res.info.status)
        polished = res.info.status_polish == 1
        return (res.x if status == "solved" or polished else None), status


class QpsolversSolver:
    """A dense solver through ``qpsolvers`` (daqp, quadprog, ...), built anew each step."""

    def __init__(self, qp: ScaledQP, name: str) -> None:
        import qpsolvers  # here: importing it costs 0.2 s (scipy.sparse.linalg), rarely needed

        if name not in qpsolvers.available_solvers:
            raise InputError(
                f"QP solver `{name}` is not installed; available: {qpsolvers.available_solvers}"
            )
        self.name = name
        # DAQP's default primal tolerance (1e-6) shorts near-capacity demands by ~5e-7 N
        self._options = {"primal_tol": 1e-10} if name == "daqp" else {}
        self._P = qp.P.toarray()
        self._A = qp.A.toarray()

    def solve(self, step: StepData) -> tuple[FloatArray | None, str]:
        """Solve with rows 0-2 as equalities and every other row as inequalities."""
        A = self._A
        A[:3, -1] = -step.d
        upper, lower = step.u[3:], step.l[3:]
        has_lower = np.isfinite(lower)
        G = np.vstack([A[3:], -A[3:][has_lower]])
        h = np.r_[upper, -lower[has_lower]]
        import qpsolvers

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # solvers warn on converting dense matrices
            z = qpsolvers.solve_qp(self._P, step.q, G, h, A[:3], step.u[:3], solver=self.name,
                                   **self._options)  # fmt: skip
        return z, ("solved" if z is not None else "failed")


def make_solver(
    name: str, qp: ScaledQP, closed_form: object | None = None
) -> GeneratedSolver | OSQPSolver | QpsolversSolver:
    """Return the back-end ``name`` for ``qp``.

    Parameters
    ----------
    name : str
        ``"c"`` (the generated allocation), ``"osqp"``, or any solver qpsolvers knows
        (``"daqp"``, ``"quadprog"``, ...).
    qp : ScaledQP
        The problem: OSQP is set up with it once, the qpsolvers back-ends copy P and A dense.
    closed_form : casadi.Function, optional
        Tier 0 (:func:`~autovoyage.symbolic.allocation.closed_form`) for OSQP to try first.

    Returns
    -------
    GeneratedSolver or OSQPSolver or QpsolversSolver
        Its ``solve(step)`` returns ``(z, status)``, as the module docstring describes.

    Raises
    ------
    InputError
        ``name`` is a qpsolvers solver that is not installed (or no solver at all).
    """
    if name == "c":
        return GeneratedSolver()
    if name == "osqp":
        return OSQPSolver(qp, closed_form)
    return QpsolversSolver(qp, name)
