"""Issue 20: the allocation is exact at every magnitude and within 0.5 % of the round limits.

Checked against the independent references of :mod:`allocation_references` (LPs on fine polygons for the
capacity along a direction, SLSQP on the true circles for the least thrust), never against
the allocator's own numbers.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from autovoyage.allocation import ThrustAllocator
from allocation_references import F_MAX, circle_capacity, least_thrust

# OSQP is not among them: on these problems its ADMM often stops at max_iter (measured in
# benchmarks/bench_allocation.py); test_osqp_is_exact_or_says_it_fell_back checks it.
SOLVERS = ["c", "daqp", "quadprog"]
CAPACITY_TOL = 0.005  # produced size along the demand within 0.5 % of the circles' capacity


@pytest.fixture(scope="module", params=SOLVERS)
def allocator(request):
    return ThrustAllocator(solver=request.param)


def _fresh(alloc):
    """A static allocation: no previous forces to be smooth with (f_prev = 0)."""
    alloc._f_prev[:] = 0.0
    return alloc


def _direction(seed):
    d = np.random.default_rng(seed).normal(size=3)
    return d / np.linalg.norm(d)


def _size_along(produced, d):
    return float(produced @ d / (d @ d))


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), exponent=st.floats(np.log10(1.01), 12.0))
def test_unattainable_demand_of_any_size_gets_the_capacity_along_it(allocator, seed, exponent):
    d = _direction(seed)
    lower, upper = circle_capacity(d)
    tau = upper * 10.0**exponent * d
    a = _fresh(allocator).allocate(tau)
    assert a.saturated and 0.0 < a.unmet <= 1.0
    assert np.all(a.thrust <= F_MAX) and np.all(a.thrust >= 0.0)
    produced = _size_along(a.tau, d)
    # direction kept: what is produced is parallel to the demand
    np.testing.assert_allclose(a.tau, produced * d, atol=1e-6)
    assert produced >= (1.0 - CAPACITY_TOL) * upper, (produced, lower, upper, a.status)
    assert produced <= upper * (1 + 1e-9)


@pytest.mark.parametrize("tau", [[1e308, 1e308, 1e308], [-1e300, 0.0, 0.0],
                                 [1e12, -1e12, 1e12], [0.0, 1e4, 1e4]])  # fmt: skip
def test_extreme_demands_are_saturated_truthfully_at_the_capacity(allocator, tau):
    d = np.asarray(tau) / np.max(np.abs(tau))
    d /= np.linalg.norm(d)
    _, upper = circle_capacity(d)
    a = _fresh(allocator).allocate(tau)
    assert a.saturated and np.isfinite(a.unmet) and 0.0 < a.unmet <= 1.0
    assert _size_along(a.tau, d) >= (1.0 - CAPACITY_TOL) * upper, (a.tau, upper, a.status)
    assert np.all(a.thrust <= F_MAX)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), fill=st.floats(0.95, 0.998))
def test_attainable_demand_near_capacity_is_produced_exactly(allocator, seed, fill):
    # 0.998 of the circles' capacity lies inside the 128-gons' (>= cos(pi/128) = 0.9997 of it)
    d = _direction(seed)
    lower, _ = circle_capacity(d)
    tau = fill * lower * d
    a = _fresh(allocator).allocate(tau)
    assert not a.saturated and not a.fallback, (a.status, a.unmet)
    assert np.max(np.abs(a.tau - tau)) <= 1e-9, (a.tau - tau, a.status)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), fill=st.floats(0.9, 0.998))
def test_thrust_is_within_one_percent_of_the_round_limits_optimum_where_limits_bind(seed, fill):
    alloc = ThrustAllocator()
    d = _direction(seed)
    tau = fill * circle_capacity(d)[0] * d
    a = _fresh(alloc).allocate(tau)
    best = least_thrust(tau)
    cost = float(np.sum(a.thrust**2))
    assert best - 1e-9 <= cost <= 1.01 * best, (cost, best)


def test_capacity_is_within_half_a_percent_of_the_round_limits():
    cap = ThrustAllocator().capacity()
    for value, axis in zip((cap.X_max, cap.Y_max, cap.N_max), np.eye(3), strict=True):
        lower, upper = circle_capacity(axis)
        assert (1.0 - CAPACITY_TOL) * upper <= value <= upper, (value, lower, upper)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), exponent=st.floats(-0.03, 3.0))
def test_osqp_is_exact_or_says_it_fell_back(seed, exponent):
    # Near and beyond capacity: an answer that is not flagged as a fallback is exact (as the
    # active-set solvers'); a fallback is flagged, within the limits and along the demand.
    alloc = ThrustAllocator(solver="osqp")
    d = _direction(seed)
    lower, upper = circle_capacity(d)
    tau = lower * 0.998 * 10.0**exponent * d
    a = _fresh(alloc).allocate(tau)
    reference = _fresh(ThrustAllocator(solver="daqp")).allocate(tau)
    assert np.all(a.thrust <= F_MAX)
    np.testing.assert_allclose(a.tau, _size_along(a.tau, d) * d, atol=1e-6)
    if not a.fallback:
        assert np.max(np.abs(a.tau - reference.tau)) <= 1e-6, (a.status, a.tau, reference.tau)
        assert a.saturated == reference.saturated
    else:
        assert a.status != "solved" and alloc.stats.fallbacks == 1
