"""autovoyage.lp: HiGHS called directly solves the LPs scipy's linprog solves, silently."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import sparse
from scipy.optimize import linprog

from autovoyage.errors import InputError
from autovoyage.lp import solve_lp


def _random_lp(seed: int) -> tuple:
    """A bounded, feasible LP: x0 strictly inside a box and all inequalities."""
    rng = np.random.default_rng(seed)
    n, m_ub, m_eq = rng.integers(2, 12), rng.integers(1, 20), rng.integers(0, 3)
    x0 = rng.uniform(-1, 1, n)
    A_ub = rng.normal(size=(m_ub, n)) * (rng.random((m_ub, n)) < 0.7)
    b_ub = A_ub @ x0 + rng.uniform(0.1, 1, m_ub)
    A_eq = rng.normal(size=(m_eq, n))
    return rng.normal(size=n), A_ub, b_ub, A_eq, A_eq @ x0, x0 - 2, x0 + 2


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31))
def test_optimum_agrees_with_linprog(seed: int) -> None:
    """Same objective as scipy's linprog (HiGHS too) to 1e-9, feasible to 1e-9, dense or sparse."""
    c, A_ub, b_ub, A_eq, b_eq, lo, hi = _random_lp(seed)
    eq = (A_eq, b_eq) if len(b_eq) else (None, None)
    ref = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=eq[0], b_eq=eq[1], bounds=list(zip(lo, hi)),
                  method="highs")  # fmt: skip
    assert ref.status == 0
    for A in (A_ub, sparse.csr_array(A_ub)):
        got = solve_lp(c, A, b_ub, *eq, lower=lo, upper=hi)
        assert got.optimal and got.status == "Optimal"
        assert got.fun == pytest.approx(ref.fun, abs=1e-9 * max(1.0, abs(ref.fun)))
        assert np.all(A_ub @ got.x <= b_ub + 1e-9)
        assert np.all((got.x >= lo - 1e-9) & (got.x <= hi + 1e-9))
        if eq[0] is not None:
            np.testing.assert_allclose(A_eq @ got.x, b_eq, atol=1e-9)


def test_default_bounds_are_scipys() -> None:
    """x >= 0 by default: min x0 + x1 over x0 + x1 >= 1 (as -x0 - x1 <= -1) costs 1."""
    got = solve_lp(np.array([1.0, 1.0]), -np.ones((1, 2)), np.array([-1.0]))
    assert got.optimal and got.fun == pytest.approx(1.0)
    assert np.all(got.x >= 0)


def test_infeasible_and_unbounded_are_not_optimal() -> None:
    """x <= -1 with x >= 0 is infeasible; min -x with x free and no rows is unbounded."""
    bad = solve_lp(np.array([1.0]), np.array([[1.0]]), np.array([-1.0]))
    assert not bad.optimal and "nfeasible" in bad.status and bad.x.size == 0
    free = solve_lp(np.array([-1.0]), lower=-np.inf, upper=np.inf)
    assert not free.optimal and np.isnan(free.fun)


def test_no_banner_on_stdout() -> None:
    """The first solve in a process prints nothing (highspy.Highs() prints HiGHS' banner)."""
    code = ("import numpy as np; from autovoyage.lp import solve_lp; "
            "solve_lp(np.array([1.0]), np.array([[-1.0]]), np.array([-1.0]))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == "" and "HiGHS" not in out.stderr


@pytest.mark.parametrize("case, match", [
    ({"c": [np.nan, 1.0]}, "objective"),
    ({"c": [np.inf, 1.0]}, "objective"),
    ({"A_ub": [[np.nan, 1.0]]}, "A_ub"),
    ({"b_ub": [np.nan]}, "A_ub"),
    ({"A_ub": [[1.0], [1.0]]}, "shape"),
    ({"lower": np.nan}, "bounds"),
])  # fmt: skip
def test_bad_numbers_are_refused_by_name(case, match):
    """NaN or inf where HiGHS would drop or misread it, and a matrix of the wrong shape, are
    an InputError naming the part, never an 'optimal' answer."""
    lp = {"c": [1.0, 1.0], "A_ub": [[-1.0, -1.0]], "b_ub": [-1.0], **case}
    kw = {k: lp[k] for k in ("lower",) if k in lp}
    with pytest.raises(InputError, match=match):
        solve_lp(np.array(lp["c"]), np.array(lp["A_ub"]), np.array(lp["b_ub"]), **kw)
