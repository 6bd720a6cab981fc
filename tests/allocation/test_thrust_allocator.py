"""Thrust allocation: exact where attainable, within limits and direction-keeping where not."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from autovoyage import InputError
from autovoyage.allocation import AllocationWeights, ThrustAllocator
from autovoyage.errors import InfeasibleAllocationError
from autovoyage.symbolic.allocation import azimuth_command, safe_projection
from autovoyage.vessel import Azimuths

THR = Azimuths()
F_MAX = THR.thrust_max
R = AllocationWeights().polygon_radius
SOLVERS = ["c", "osqp", "daqp", "quadprog"]


@pytest.fixture(scope="module", params=SOLVERS)
def allocator(request):
    return ThrustAllocator(solver=request.param)


def _attainable_tau(seed, fill=0.9):
    """tau = T(alpha) thrust for thrusters strictly inside their polygons."""
    rng = np.random.default_rng(seed)
    alpha = rng.uniform(-np.pi, np.pi, 6)
    thrust = rng.uniform(0.0, fill * R * F_MAX, 6)
    return THR.configuration(alpha) @ thrust


def _scaled(tau, alloc):
    return np.asarray(tau) / alloc.qp.scale


@given(seed=st.integers(0, 2**32 - 1))
def test_attainable_demand_is_produced_exactly(allocator, seed):
    tau = _attainable_tau(seed)
    a = allocator.allocate(tau)
    capacity = 9.0  # N: six thrusters at 1.5 N
    assert np.max(np.abs(a.tau - tau)) <= 1e-6 * capacity, (a.tau, tau, a.status)
    assert not a.saturated and a.unmet <= 1e-9
    assert np.all(a.thrust <= F_MAX) and np.all(a.thrust >= 0.0)


@given(seed=st.integers(0, 2**32 - 1), factor=st.floats(1.5, 20.0))
def test_unattainable_demand_saturates_within_limits_keeping_its_direction(allocator, seed, factor):
    # Scaled coordinates [X/f_max, Y/f_max, N/(f_max L_ref)]: the produced force is the demand
    # times (1 - unmet), so its direction is kept exactly and its size is what is attainable.
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=3)
    tau = factor * 9.0 * direction / np.linalg.norm(direction) * allocator.qp.scale / F_MAX
    a = allocator.allocate(tau)
    assert a.saturated and 0.0 < a.unmet < 1.0
    assert np.all(a.thrust <= F_MAX)
    expected = (1.0 - a.unmet) * _scaled(tau, allocator)
    np.testing.assert_allclose(_scaled(a.tau, allocator), expected, atol=1e-6)


def test_saturated_allocation_uses_the_capacity():
    # Pure surge far beyond capacity: all six push ahead at the polygon's limit.
    a = ThrustAllocator().allocate([100.0, 0.0, 0.0])
    assert a.tau[0] == pytest.approx(9.0 * R, rel=1e-6)
    np.testing.assert_allclose(a.thrust, R * F_MAX, rtol=1e-6)


@given(seed=st.integers(0, 2**32 - 1))
def test_azimuth_angle_changes_respect_the_rate_limit(seed):
    dt = 0.02
    alloc = ThrustAllocator(solver="c", dt=dt)
    rng = np.random.default_rng(seed)
    previous = np.zeros(6)
    for _ in range(40):
        a = alloc.allocate(rng.normal(size=3) * 4.0)  # jumps: the limit must bite
        step = np.angle(np.exp(1j * (a.angle - previous)))
        assert np.all(np.abs(step) <= THR.azimuth_rate_max * dt + 1e-12)
        assert np.all(a.thrust <= F_MAX)
        previous = a.angle
    assert alloc.stats.rate_limited > 0


@pytest.mark.parametrize("solver", SOLVERS)
def test_failed_thruster_gets_zero_force_and_load_is_redistributed(solver):
    alloc = ThrustAllocator(solver=solver)
    intact = alloc.capacity()
    capacity = alloc.fail(3)  # stern centre
    assert capacity.X_max < intact.X_max and np.all(capacity.fraction < 1.0)
    tau = np.array([2.0, 1.0, 0.3])
    a = alloc.allocate(tau)
    assert a.thrust[3] == 0.0
    np.testing.assert_allclose(a.tau, tau, atol=1e-6)
    alloc.restore(3)
    assert alloc.capacity().X_max == pytest.approx(intact.X_max)


def test_capacity_of_intact_csad():
    cap = ThrustAllocator().capacity()
    assert cap.X_max == pytest.approx(9.0 * R, rel=1e-9)  # all six ahead at the facet
    assert cap.Y_max > 8.0 and cap.N_max > 8.0
    np.testing.assert_allclose(cap.fraction, 1.0)


@pytest.mark.parametrize("solver", ["osqp", "daqp"])
def test_solver_failure_falls_back_to_safe_projection_and_is_counted(solver, monkeypatch):
    alloc = ThrustAllocator(solver=solver)
    monkeypatch.setattr(alloc.solver, "solve", lambda step: (None, "maximum iterations reached"))
    tau = np.array([20.0, -5.0, 3.0])
    a = alloc.allocate(tau)
    assert a.fallback and alloc.stats.fallbacks == 1
    assert a.status == "maximum iterations reached"
    assert np.all(a.thrust <= F_MAX)
    expected = (1.0 - a.unmet) * _scaled(tau, alloc)
    np.testing.assert_allclose(_scaled(a.tau, alloc), expected, atol=1e-9)


def test_solver_result_past_the_limit_is_rejected(monkeypatch):
    alloc = ThrustAllocator(solver="osqp")
    bad = np.zeros(13)
    bad[0] = 1.5  # thruster 1 at 150 % of its limit
    monkeypatch.setattr(alloc.solver, "solve", lambda step: (bad, "solved"))
    a = alloc.allocate([1.0, 0.0, 0.0])
    assert a.fallback and np.all(a.thrust <= F_MAX)
    assert alloc.stats.max_limit_excess == pytest.approx(0.75)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda a: a.allocate([1.0, np.nan, 0.0]), r"`tau` must be 3 finite numbers"),
        (lambda a: a.allocate([1.0, 0.0]), r"`tau` must be 3 finite numbers"),
        (lambda a: a.fail(6), r"thruster `index` must be in 0..5, got 6"),
    ],
)
def test_bad_input_raises_input_error(call, match):
    with pytest.raises(InputError, match=match):
        call(ThrustAllocator())


def test_generated_solver_only_for_default_geometry():
    with pytest.raises(InputError, match="solver `c` is the generated allocation"):
        ThrustAllocator(Azimuths(thrust_max=2.0), solver="c")
    with pytest.raises(InputError, match="QP solver `nonexistent` is not installed"):
        ThrustAllocator(solver="nonexistent")


def test_losing_the_last_thruster_is_an_infeasible_allocation():
    alloc = ThrustAllocator()
    for k in range(5):
        alloc.fail(k)
    with pytest.raises(InfeasibleAllocationError, match=r"thruster 5 was the last in service"):
        alloc.fail(5)
    assert not alloc.in_service.any()  # out of service all the same
    a = alloc.allocate([1.0, 0.5, 0.1])
    assert np.all(a.thrust == 0.0) and a.unmet == pytest.approx(1.0) and a.saturated
    assert alloc.restore(0).X_max > 0.0  # the bow centre thruster, on the centre line


def test_generated_fallback_result_is_used_and_counted(monkeypatch):
    # When the generated code answers with its tier 2 (its safe projection), the allocator
    # takes that answer instead of recomputing it, and counts a fallback. The generated call
    # is replaced by the symbolic functions' own evaluation with tier 2: reaching tier 2 in
    # the C takes demands at which DAQP's set-up can fail on uninitialised stack memory.
    alloc = ThrustAllocator(solver="c")
    generated = alloc.solver._f
    projection, azimuths = safe_projection(), azimuth_command()

    class Tier2:
        inputs, outputs = generated.inputs, generated.outputs

        def trigger(self):
            tau, _, alpha_prev, in_service, dt = (i[:, 0] for i in self.inputs)
            f, sigma = projection(tau, in_service)
            thrust, alpha, tau_prod, held = azimuths(f, alpha_prev, in_service, dt)
            thrust, alpha = np.asarray(thrust).ravel(), np.asarray(alpha).ravel()
            f_applied = np.ravel(np.column_stack([np.cos(alpha), np.sin(alpha)]) * thrust[:, None])
            for out, value in zip(self.outputs, (thrust, alpha, tau_prod, f_applied, sigma, 2.0,
                                                 held), strict=True):  # fmt: skip
                out[:, 0] = np.asarray(value, float).ravel()

    monkeypatch.setattr(alloc.solver, "_f", Tier2())
    monkeypatch.setattr(alloc, "_safe_projection", lambda demand: pytest.fail("recomputed"))
    tau = np.array([30.0, -10.0, 5.0])
    a = alloc.allocate(tau)
    assert alloc.solver.tiers.tolist() == [0, 0, 1]
    assert a.fallback and a.status == "fallback" and alloc.stats.fallbacks == 1
    f, sigma = (np.asarray(o, float).ravel() for o in projection(tau, np.ones(6)))
    np.testing.assert_allclose(a.thrust, np.hypot(f[0::2], f[1::2]), atol=1e-12)
    assert a.unmet == pytest.approx(sigma[0], abs=1e-12) and 0.0 < a.unmet < 1.0
    expected = (1.0 - a.unmet) * _scaled(tau, alloc)
    np.testing.assert_allclose(_scaled(a.tau, alloc), expected, atol=1e-9)


@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(-3.0, 12.0))
def test_safe_projection_is_the_least_norm_force_scaled_into_the_polygons(seed, scale):
    # The one definition of the fallback, against pinv: any subset of thrusters in service
    # (one alone spans two degrees of freedom only), any demand size.
    rng = np.random.default_rng(seed)
    in_service = rng.uniform(size=6) < 0.5
    tau = rng.normal(size=3) * 10.0**scale
    f, sigma = (np.asarray(o, float).ravel() for o in safe_projection()(tau, in_service))
    qp = ThrustAllocator(solver="osqp").qp
    tau_s, cols = tau / qp.scale, np.repeat(in_service, 2)
    least_norm = np.zeros(12)
    if cols.any():
        least_norm[cols] = np.linalg.pinv(qp.B[:, cols]) @ tau_s
    peak = np.max(np.hypot(least_norm[0::2], least_norm[1::2]))
    gamma = min(1.0, R / peak) if peak > 0 else 1.0
    np.testing.assert_allclose(f / F_MAX, gamma * least_norm, rtol=0, atol=1e-12)
    attained = np.dot(qp.B @ (gamma * least_norm), tau_s) / np.dot(tau_s, tau_s)
    assert float(sigma[0]) == pytest.approx(1.0 - min(max(attained, 0.0), 1.0), abs=1e-12)
