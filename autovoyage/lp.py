"""Small dense linear programs through HiGHS, called directly (highspy).

The speed profile of every BINN decision (:mod:`autovoyage.pathgen.speed_profile`) and the
thrust capacity of a thruster set (:mod:`autovoyage.allocation.azimuth_qp`) are LPs of a few
hundred variables. Through :func:`scipy.optimize.linprog` each cost about 10 ms, of which the
dual simplex itself took 1.5 ms: the rest was linprog's input checks, its sparse matrix and
the import of :mod:`scipy.optimize` (0.4 s of every command's start). Here the same HiGHS
solves the same LP from a column-wise matrix assembled with numpy (scipy.sparse alone takes
0.15 s to import), with presolve off (it only slows these small, already reduced programs),
on one single-threaded solver object per thread.

The problem is

    minimise c^T x  subject to  A_ub x <= b_ub,  A_eq x = b_eq,  lower <= x <= upper.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import highspy
import numpy as np

from autovoyage.errors import InputError
from autovoyage.types import FloatArray

__all__ = ["Entries", "LPSolution", "solve_lp"]

_INF = highspy.kHighsInf
_COLWISE = int(highspy.MatrixFormat.kColwise)
_MINIMISE = int(highspy.ObjSense.kMinimize)
_local = threading.local()


@dataclass(frozen=True)
class Entries:
    """A sparse matrix by its entries (coordinate form), built without scipy.sparse.

    Parameters
    ----------
    rows, cols : ndarray of int, shape (k,)
        Row and column of each entry.
    values : ndarray, shape (k,)
        The entries (no two at one place).
    shape : (int, int)
        Rows and columns of the matrix.
    """

    rows: np.ndarray
    cols: np.ndarray
    values: FloatArray
    shape: tuple[int, int]


def _entries(A: object, rows: int, n: int, name: str) -> Entries:
    """``A`` (dense, :class:`Entries` or a scipy.sparse matrix) as Entries, checked."""
    if isinstance(A, Entries):
        e = A
    elif hasattr(A, "tocoo"):  # scipy.sparse, without importing it here
        coo = A.tocoo()
        e = Entries(np.asarray(coo.row), np.asarray(coo.col), np.asarray(coo.data, float),
                    tuple(coo.shape))  # fmt: skip
    else:
        dense = np.asarray(A, dtype=float)
        if dense.ndim != 2:
            raise InputError(f"LP: `{name}` must be a matrix, got {dense.ndim} dimensions")
        r, c = np.nonzero(dense)
        e = Entries(r, c, dense[r, c], dense.shape)
    if tuple(e.shape) != (rows, n):
        raise InputError(f"LP: `{name}` must have shape ({rows}, {n}), got {tuple(e.shape)}")
    if not np.all(np.isfinite(e.values)):
        raise InputError(f"LP: `{name}` must be finite")
    return e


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
    A_ub, b_ub : ndarray, Entries or scipy.sparse matrix, shape (m_ub, n); ndarray (m_ub,)
        Inequalities A_ub x <= b_ub (optional).
    A_eq, b_eq : ndarray, Entries or scipy.sparse matrix, shape (m_eq, n); ndarray (m_eq,)
        Equalities A_eq x = b_eq (optional).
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
    rows, cols, values, lo, up = [], [], [], [], []
    m = 0
    for A, b, equal, name in ((A_ub, b_ub, False, "A_ub"), (A_eq, b_eq, True, "A_eq")):
        if A is None:
            continue
        b = np.asarray(b, dtype=float).reshape(-1)
        if np.any(np.isnan(b)):
            raise InputError(f"LP: the right-hand side of `{name}` must not be NaN")
        e = _entries(A, b.size, n, name)
        rows.append(np.asarray(e.rows, dtype=np.int64) + m)  # stacked below the blocks before
        cols.append(np.asarray(e.cols, dtype=np.int64))
        values.append(np.asarray(e.values, dtype=float))
        lo.append(b if equal else np.full(b.size, -_INF))
        up.append(b)
        m += b.size
    lower, upper = _bounds(lower, n), _bounds(upper, n)
    if np.any(np.isnan(lower)) or np.any(np.isnan(upper)):
        raise InputError("LP: the bounds must not be NaN")
    row, col, value = (np.concatenate(v) if v else np.zeros(0, dt)
                       for v, dt in ((rows, np.int64), (cols, np.int64), (values, float)))
    order = np.lexsort((row, col))  # column by column, rows ascending: HiGHS' column-wise form
    start = np.concatenate([[0], np.cumsum(np.bincount(col, minlength=n))]).astype(np.int32)
    row_lower = np.concatenate(lo) if lo else np.zeros(0)
    row_upper = np.concatenate(up) if up else np.zeros(0)
    solver = _solver()
    # the last array: every variable continuous
    status = solver.passModel(n, m, int(order.size), _COLWISE, _MINIMISE, 0.0, c, lower,
                              upper, row_lower, row_upper, start,
                              row[order].astype(np.int32), value[order],
                              np.zeros(n, dtype=np.int32))  # fmt: skip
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
