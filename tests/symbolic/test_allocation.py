"""Tier 0 of the generated allocation: the cheap polygon test agrees with the facet test."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from autovoyage.symbolic import allocation
from autovoyage.vessel import Azimuths

PARTS = allocation.allocation_parts()
EXACT = allocation.closed_form()  # tier 0 with the facet test (atan2 per thruster)


@given(seed=st.integers(0, 2**32 - 1), scale=st.sampled_from([0.5, 3.0, 8.0, 9.5, 12.0, 50.0]))
def test_tier0_case_agrees_with_the_facet_test(seed, scale):
    rng = np.random.default_rng(seed)
    tau = rng.normal(size=3) * scale
    f_prev = rng.normal(size=12) * rng.uniform(0, 1)
    in_service = np.ones(6)
    in_service[rng.choice(6, size=rng.integers(0, 3), replace=False)] = 0.0
    f_cf, case = (np.array(v).ravel() for v in PARTS.tier0(tau, f_prev, in_service))
    f_ref, optimal = (np.array(v).ravel() for v in EXACT(tau, f_prev, in_service))
    np.testing.assert_allclose(f_cf * Azimuths().thrust_max, f_ref, rtol=0, atol=1e-12)  # [N]
    if case[0] == allocation.CASE_CLOSED:
        assert optimal[0] == 1.0  # the cheap test never accepts what the facet test refuses
    elif case[0] == allocation.CASE_QP:
        assert optimal[0] == 0.0  # nor refuses what it accepts
    else:  # the thin band: the facet test decides, lazily, in the select
        assert case[0] == allocation.CASE_BAND
        out = np.array(PARTS.select(case, tau, f_prev, in_service, f_prev, f_cf)).ravel()
        assert (out[-1] == 0.0) == (optimal[0] == 1.0)


def test_band_case_is_reached_and_decided_by_the_facets():
    # scale a demand until the closed form's largest force sits in the band between the
    # polygon's inradius and circumradius: there the facet test decides
    f_prev, in_service = np.zeros(12), np.ones(6)
    direction = np.array([1.0, 0.3, 0.2])
    lo, hi = 1.0, 40.0
    r = allocation.AllocationWeights().polygon_radius
    for _ in range(200):  # bisect on the largest closed-form force against r
        mid = 0.5 * (lo + hi)
        f_cf, _ = PARTS.tier0(direction * mid, f_prev, in_service)
        peak = np.max(np.hypot(*np.array(f_cf).reshape(6, 2).T))
        lo, hi = (mid, hi) if peak < r * 1.0001 else (lo, mid)
    f_cf, case = PARTS.tier0(direction * lo, f_prev, in_service)
    assert float(case) == allocation.CASE_BAND
    _, optimal = EXACT(direction * lo, f_prev, in_service)
    out = np.array(PARTS.select(case, direction * lo, f_prev, in_service, f_prev, f_cf)).ravel()
    assert (out[-1] == 0.0) == (float(optimal) == 1.0)


@given(seed=st.integers(0, 2**32 - 1))
def test_no_thruster_in_service_gives_no_force_in_the_generated_c(seed):
    # DAQP is not called (its set-up fails in the generated code with every force fixed)
    from autovoyage.codegen import load_generated

    rng = np.random.default_rng(seed)
    tau = rng.normal(size=3) * rng.choice([0.1, 1.0, 30.0])
    f, sigma, tier = load_generated("allocation_qp")(tau, rng.normal(size=12), np.zeros(6))
    assert np.all(f == 0.0) and sigma.item() == 1.0 and tier.item() == 1.0
    f, sigma, _ = load_generated("allocation_qp")(np.zeros(3), np.zeros(12), np.zeros(6))
    assert np.all(f == 0.0) and sigma.item() == 0.0  # nothing asked, nothing unmet
