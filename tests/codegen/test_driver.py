"""The C loop around the voyage's generated step (autovoyage.codegen.driver)."""

import numpy as np
import pytest

from autovoyage.codegen import load_generated
from autovoyage.codegen.driver import RUN_SUFFIX, is_loop_step
from autovoyage.codegen.generate import default_generated_dir
from autovoyage.codegen.load import GeneratedLoop
from autovoyage.codegen.targets import TARGETS

pytestmark = pytest.mark.needs_cc

STEPS = sorted(t for t in TARGETS if t.startswith("voyage_step"))


def test_only_closed_loop_steps_get_a_driver():
    gen = default_generated_dir()
    for name in TARGETS:
        has = f"{name}{RUN_SUFFIX}(" in (gen / f"{name}.c").read_text()
        assert has == (name in STEPS) == is_loop_step(TARGETS[name]()), name
        if has:  # declared in the header too
            assert f"{name}{RUN_SUFFIX}(" in (gen / f"{name}.h").read_text()


@pytest.mark.parametrize("name", STEPS)
def test_driver_steps_equal_the_generated_step_called_in_turn(name):
    from autovoyage.control.gains import pack_gains
    from autovoyage.pathgen import StepwisePath
    from autovoyage.symbolic.closed_loop import NO_TARGET
    from autovoyage.symbolic.layout import STATE

    path = StepwisePath([0.0, 0.0], lam=0.5, heading=0.0)
    for q in ([2.0, 0.5], [4.0, 2.0], [5.0, 4.0]):
        path.extend(q)
    n = 30
    rng = np.random.default_rng(0)
    X0 = STATE.pack(eta=[0.1, 0.0, 0.1], eta_hat=[0.1, 0.0, 0.1], conf=1.0)
    noise, valid = rng.normal(0, 1e-3, (3, n)), (rng.uniform(size=(1, n)) > 0.2).astype(float)
    in_service = np.ones((6, n))
    consts = [path.window(0, 3), 0.0, path.s_max, np.array(NO_TARGET), 0.0, 0.2,
              np.array([0.0, 0.01]), np.zeros(3), 0.05, pack_gains(), np.array([-1e12, 1e12,
              -1e12, 1e12])]  # fmt: skip
    loop = GeneratedLoop(name)
    X, log = np.empty((STATE.size, n), order="F"), np.empty((33, n), order="F")
    assert loop.run(n, X0, (noise, valid, in_service), consts, X, log) == n  # no event
    step = load_generated(name)
    x = X0
    for k in range(n):
        x_next, lg = step(x, noise[:, k], valid[:, k], in_service[:, k], *consts)
        np.testing.assert_array_equal(X[:, k], x_next.ravel())
        np.testing.assert_array_equal(log[:, k], lg.ravel())
        x = x_next.ravel()
