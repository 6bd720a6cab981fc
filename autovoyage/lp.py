"""Small dense linear programs through HiGHS, called directly (highspy).

The speed profile of every BINN decision (:mod:`autovoyage.pathgen.speed_profile`) and the
thrust capacity of a thruster set (:mod:`autovoyage.allocation.azimuth_qp`) are LPs of a few
hundred variables. Through :func:`scipy.optimize.linprog` each cost about 10 ms, of which the
dual simplex itself took 1.5 ms: the rest was linprog's input checks, its sparse matrix and
the import of :mod:`scipy.optimize` (0.4 s of every command's start). Here the same HiGHS
solves the same LP from a column-wise (CSC) matrix, with presolve off (it only slows
these small, already reduced programs), on one solver object per thread.

The problem is

    minimise c^T x  subject to  A_ub x <= b_ub,  A_eq x = b_eq,  lower <= x <= upper.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import highspy
import numpy as np
from scipy import sparse

from autovoyage.errors import InputError
from autovoyage.types import FloatArray

__all__ = ["LPSolution", "solve_lp"]

_INF = highspy.kHighsInf
_COLWISE = int(highspy.MatrixFormat.kColwise)
_MINIMISE = int(highspy.ObjSense.kMinimize)
_local = threading.local()


@dataclass(frozen=True)
class LPSolution:
    """The outcome of :func:`solve_lp`.

    Parameters
    ----------
    x : ndarray
        The solution (empty unless ``optimal``).
    fun : float
        The objective c^T x (nan unless ``optimal``).
    optimal : bool
        Whether HiGHS found an optimum.
    status : str
        HiGHS's model status, for example ``"Optimal"`` or ``"Infeasible"``.
    """

    x: FloatArray
    fun: float
    optimal: bool
    status: str


def _solver() -> object:
    """This thread's HiGHS object, silent from the start (``highspy.Highs()`` prints its
    banner before an option can be set, so the core class is used where it exists)."""
    solver = getattr(_local, "solver", None)
    if solver is None:
        core = getattr(getattr(highspy, "_core", None), "_Highs", highspy.Highs)
        solver = core()
        solver.setOptionValue("output_flag", False)
        solver.setOptionValue("presolve", "off")
        solver.setOptionValue("threads", 1)  # the dual simplex is serial: no worker threads
        _local.solver = solver
    return solver


def _bounds(value: object, n: int) -> FloatArray:
    return np.clip(np.broadcast_to(np.asarray(value, dtype=float), (n,)), -_INF, _INF)


def solve_lp(c: FloatArray, A_ub: FloatArray | None = None, b_ub: FloatArray | None = None,
             A_eq: FloatArray | None = None, b_eq: FloatArray | None = None, *,
             lower: float | FloatArray = 0.0, upper: float | FloatArray = np.inf
             ) -> LPSolution:  # fmt: skip
    """Solve a small dense LP with HiGHS' dual simplex.

    Parameters
    ----------
    c : ndarray, shape (n,)
        Objective coefficients (minimised).
    A_ub, b_ub : ndarray or scipy.sparse array, shape (m_ub, n); ndarray (m_ub,); optional
        Inequalities A_ub x <= b_ub.
    A_eq, b_eq : ndarray or scipy.sparse array, shape (m_eq, n); ndarray (m_eq,); optional
        Equalities A_eq x = b_eq.
    lower, upper : float or ndarray, shape (n,)
        Bounds on x (scipy's defaults: 0 and +inf; -inf and inf for a free variable).

    Returns
    -------
    LPSolution

    Raises
    ------
    InputError
        A non-finite objective or matrix, a NaN right-hand side or bound, or a matrix whose
        shape does not match ``c`` and its right-hand side.
    """
    c = np.asarray(c, dtype=float).reshape(-1)
    n = c.size
    if not np.all(np.isfinite(c)):
        raise InputError("LP: the objective `c` must be finite")
    blocks, lo, up = [], [], []
    for A, b, equal, name in ((A_ub, b_ub, False, "A_ub"), (A_eq, b_eq, True, "A_eq")):
        if A is None:
            continue
        b = np.asarray(b, dtype=float).reshape(-1)
        A = sparse.csc_array(A if sparse.issparse(A) else np.asarray(A, dtype=float))
        if A.shape != (b.size, n):
            raise InputError(f"LP: `{name}` must have shape ({b.size}, {n}), got {A.shape}")
        if not np.all(np.isfinite(A.data)) or np.any(np.isnan(b)):
            raise InputError(f"LP: `{name}` must be finite and its right-hand side not NaN")
        blocks.append(A)
        lo.append(b if equal else np.full(b.size, -_INF))
        up.append(b)
    lower, upper = _bounds(lower, n), _bounds(upper, n)
    if np.any(np.isnan(lower)) or np.any(np.isnan(upper)):
        raise InputError("LP: the bounds must not be NaN")
    A = sparse.vstack(blocks, format="csc") if blocks else sparse.csc_array((0, n))
    m = A.shape[0]
    row_lower = np.concatenate(lo) if lo else np.zeros(0)
    row_upper = np.concatenate(up) if up else np.zeros(0)
    solver = _solver()
    status = solver.passModel(n, m, A.nnz, _COLWISE, _MINIMISE, 0.0, c, lower, upper,
                              row_lower, row_upper,
                              A.indptr.astype(np.int32), A.indices.astype(np.int32),
                              A.data.astype(float), np.zeros(n, dtype=np.int32))  # continuous
    if status == highspy.HighsStatus.kError:
        return LPSolution(np.zeros(0), float("nan"), False, "model refused by HiGHS")
    if solver.run() == highspy.HighsStatus.kError:
        return LPSolution(np.zeros(0), float("nan"), False, "HiGHS failed")
    status = solver.getModelStatus()
    name = solver.modelStatusToString(status)
    if status != highspy.HighsModelStatus.kOptimal:
        return LPSolution(np.zeros(0), float("nan"), False, name)
    x = np.array(solver.getSolution().col_value)
    return LPSolution(x, float(c @ x), True, name)
