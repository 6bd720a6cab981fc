"""The fused C step of the BINN runs the numpy step's Euler scheme: same landscape to rounding."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from autovoyage import InputError
from autovoyage.planning.binn import BINNParameters
from autovoyage.planning.binn.dynamics import ShuntingNetwork


def _pair(shape, cell, obstacle, target, params=None):
    nets = [ShuntingNetwork(shape, cell, params, backend=b) for b in ("numpy", "c")]
    for net in nets:
        net.set_inputs(target, obstacle)
    return nets


def _assert_same(a, b, rtol=1e-12):
    fa, fb = np.isfinite(a.z), np.isfinite(b.z)
    assert np.array_equal(fa, fb)  # activity has reached exactly the same cells
    scale = np.maximum(1.0, np.abs(a.z[fa]))
    assert np.all(np.abs(a.z[fa] - b.z[fa]) <= rtol * scale)
    np.testing.assert_allclose(b.x_obstacle, a.x_obstacle, rtol=0, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), steps=st.integers(1, 250))
def test_c_step_equals_the_numpy_step_on_random_landscapes(seed, steps):
    rng = np.random.default_rng(seed)
    n, m = (int(v) for v in rng.integers(2, 30, size=2))
    cell = (float(rng.uniform(0.3, 4.0)), float(rng.uniform(0.3, 2.0)))
    obstacle = rng.uniform(size=(n, m)) < rng.uniform(0.0, 0.45)
    target = np.zeros((n, m), bool)
    t = (int(rng.integers(n)), int(rng.integers(m)))
    target[t], obstacle[t] = True, False
    a, b = _pair((n, m), cell, obstacle, target)
    first = int(rng.integers(0, steps + 1))
    for net in (a, b):  # two calls: the kernel restarts from z each time
        net.step(first)
        net.step(steps - first)
    _assert_same(a, b)


@pytest.mark.parametrize("case", ["narrow_leg", "wall", "serpentine"])
def test_c_step_equals_the_numpy_step_where_activity_is_far_below_float64(case):
    # Log activities below -700 (linear x underflows) along a leg, behind a wall in the same
    # column (the kernel's per-column scaling must fall back to the exact sum) and in a maze.
    if case == "narrow_leg":
        shape, cell, steps = (5, 300), (4.0, 1.0), 420
        obstacle = np.zeros(shape, bool)
        target = np.zeros(shape, bool)
        target[2, 299] = True
    elif case == "wall":
        shape, cell, steps = (300, 40), (1.0, 1.0), 700
        obstacle = np.zeros(shape, bool)
        obstacle[150, :36] = True
        target = np.zeros(shape, bool)
        target[0, 0] = True
    else:
        shape, cell, steps = (60, 60), (0.5, 0.5), 1500
        obstacle = np.zeros(shape, bool)
        for r in range(4, 60, 8):
            obstacle[r, (0 if (r // 8) % 2 else 3) : (57 if (r // 8) % 2 else 60)] = True
        target = np.zeros(shape, bool)
        target[0, 0] = True
    a, b = _pair(shape, cell, obstacle, target)
    a.step(steps)
    b.step(steps)
    assert np.nanmin(np.where(np.isfinite(a.z), a.z, np.nan)) < -700
    _assert_same(a, b, rtol=1e-12)


def test_c_step_keeps_the_activity_within_its_bounds_at_the_positivity_bound():
    rng = np.random.default_rng(3)
    obstacle = rng.uniform(size=(20, 25)) < 0.3
    target = np.zeros((20, 25), bool)
    target[10, 24], obstacle[10, 24] = True, False
    net = ShuntingNetwork((20, 25), (1.0, 1.0), backend="c")
    net.set_inputs(target, obstacle)
    net.step(300)
    x, p = net.activity(), net.params
    assert np.all(x >= -p.D) and np.all(x <= p.B)
    assert np.all(x[obstacle] <= 0) and np.all(x[~obstacle] >= 0)


def test_both_backends_refuse_the_same_steps():
    net = ShuntingNetwork((4, 4), (1.0, 1.0))
    for backend in ("c", "numpy"):
        with pytest.raises(InputError, match="stability bound"):
            ShuntingNetwork((4, 4), (1.0, 1.0), BINNParameters(dt=1.01 * net.dt_stability),
                            backend=backend)  # fmt: skip
    with pytest.raises(InputError, match=r"BINN `backend` must be"):
        ShuntingNetwork((4, 4), (1.0, 1.0), backend="fortran")


def test_a_settled_landscape_takes_no_steps_until_its_inputs_change():
    shape = (10, 30)
    target, obstacle = np.zeros(shape, bool), np.zeros(shape, bool)
    target[5, 29] = True
    net = ShuntingNetwork(shape, (1.0, 1.0))
    net.set_inputs(target, obstacle)
    net.step(80)
    assert net.settle(2000) < 2000 and net.settled
    assert net.settle(100) == 0  # settled: nothing to do
    net.set_inputs(target, obstacle)  # the same inputs: still settled
    assert net.settle(100) == 0
    obstacle[3:7, 15] = True
    net.set_inputs(target, obstacle)
    assert not net.settled and net.settle(100) > 0


def test_shifted_window_keeps_the_landscape_and_starts_new_columns_empty():
    shape = (6, 20)
    target, obstacle = np.zeros(shape, bool), np.zeros(shape, bool)
    target[3, 19] = True
    net = ShuntingNetwork(shape, (1.0, 1.0))
    net.set_inputs(target, obstacle)
    net.step(60)
    before = net.z.copy()
    net.shift(5, target, obstacle)
    np.testing.assert_array_equal(net.z[:, :15], before[:, 5:])
    assert np.all(net.z[:, 15:] == -np.inf) and not net.settled
    with pytest.raises(InputError, match="`columns` must be in"):
        net.shift(20, target, obstacle)
