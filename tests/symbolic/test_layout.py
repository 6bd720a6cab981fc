"""Named layouts: slices tile the vector, get/pack are inverse, labels name every element."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.control.gains import pack_gains, unpack_gains
from autovoyage.symbolic.closed_loop import step
from autovoyage.symbolic.layout import GAINS, LOG, STATE


@pytest.mark.parametrize("layout", [STATE, GAINS, LOG])
def test_fields_tile_the_vector_and_labels_are_unique(layout):
    spans = [layout.slice(f.name) for f in layout.fields]
    assert spans[0].start == 0 and spans[-1].stop == layout.size
    assert all(a.stop == b.start for a, b in zip(spans, spans[1:], strict=False))
    assert len(set(layout.labels)) == len(layout.labels) == layout.size


@pytest.mark.parametrize("layout", [STATE, GAINS, LOG])
def test_pack_then_get_returns_every_field(layout):
    rng = np.random.default_rng(0)
    values = {f.name: rng.normal(size=f.size) for f in layout.fields}
    v = layout.pack(**values)
    for name, val in values.items():
        np.testing.assert_array_equal(np.atleast_1d(layout.get(v, name)), val)
    sym = layout.pack(**{k: ca.DM(x) for k, x in values.items()})
    np.testing.assert_array_equal(np.asarray(ca.evalf(sym)).ravel(), v)


def test_groups_span_their_fields():
    assert STATE.slice("x") == slice(0, 6)
    assert STATE.slice("x_hat") == slice(STATE.slice("eta_hat").start, STATE.slice("conf").stop)
    with pytest.raises(KeyError, match="no field"):
        STATE.slice("nope")
    with pytest.raises(ValueError, match="overlaps"):
        STATE.pack(x=np.zeros(6), eta=np.zeros(3))


def test_step_function_matches_the_layouts():
    f = step()
    assert f.size1_in("X") == STATE.size and f.size1_in("gains") == GAINS.size
    assert f.size1_out("X_next") == STATE.size and f.size1_out("log") == LOG.size


@given(st.lists(st.floats(0.01, 100.0), min_size=GAINS.size, max_size=GAINS.size))
def test_gain_vector_round_trip(values):
    g = np.array(values)
    g[GAINS.index("kappa1")] = 0.0  # kappa1 may be zero; all others must be positive
    bs, pid, obs = unpack_gains(g)
    np.testing.assert_array_equal(pack_gains(bs, pid, obs), g)
    assert isinstance(bs, BacksteppingGains) and isinstance(pid, PIDGains)
    assert isinstance(obs, ObserverGains)
