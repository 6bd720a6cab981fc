"""Every generated function agrees with its CasADi SX function to 1e-12 at random inputs."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from autovoyage.codegen import load_generated
from autovoyage.codegen.targets import TARGETS

pytestmark = pytest.mark.needs_cc

# Physically meaningful ranges per input name: pose, velocities, forces, angles, current, step.
RANGES = {
    "eta": (-50.0, 50.0), "nu": (-0.5, 0.5), "tau": (-10.0, 10.0), "b": (-2.0, 2.0),
    "thrust": (-1.5, 1.5), "alpha": (-np.pi, np.pi), "v_c": (-0.1, 0.1), "dt": (0.001, 0.1),
    "f_prev": (-1.0, 1.0), "f": (-1.5, 1.5), "alpha_prev": (-np.pi, np.pi),
    "c": (-5.0, 5.0), "theta": (0.0, 1.0), "q0": (-50.0, 50.0), "qt": (-50.0, 50.0),
    "slope0": (-1.0, 1.0), "lam": (0.1, 1.0), "psi0": (-np.pi, np.pi), "u_d": (0.0, 0.3),
    "u_d_dot": (-0.01, 0.01), "eta_d": (-50.0, 50.0), "eta_d_s": (-5.0, 5.0),
    "v_s": (0.0, 1.0), "mu": (0.0, 1.0),
    "eta_d_ss": (-5.0, 5.0), "v_s_t": (-0.01, 0.01), "v_s_s": (-0.5, 0.5), "b_hat": (-2.0, 2.0),
    "K1": (0.01, 1.0), "K2": (1.0, 200.0), "kappa1": (0.0, 2.0), "xi": (-10.0, 10.0),
    "Kp": (0.01, 1.0), "Ki": (0.0, 0.1), "Kd": (0.1, 2.0), "y": (-50.0, 50.0),
    "K3": (1.0, 30.0), "K4": (10.0, 200.0), "T": (100.0, 2000.0), "t_resume": (0.5, 5.0),
}  # fmt: skip


def _inputs(f, seed):
    rng = np.random.default_rng(seed)
    args = []
    for i in range(f.n_in()):
        name, shape = f.name_in(i), (f.size1_in(i), f.size2_in(i))
        if name in ("x", "x0"):
            a = np.vstack([rng.uniform(-50, 50, (2, 1)), rng.uniform(-np.pi, np.pi, (1, 1)),
                           rng.uniform(-0.3, 0.3, (3, 1))])  # fmt: skip
        elif name == "valid":
            a = np.full(shape, float(rng.integers(0, 2)))
        elif name == "x_hat":  # estimates and the confidence in [0, 1]
            a = np.vstack([rng.uniform(-10, 10, (9, 1)), rng.uniform(0, 1, (1, 1))])
        elif name == "in_service":  # 0 or 1 per thruster, at least four in service
            a = np.ones(shape)
            a[rng.choice(shape[0], size=rng.integers(0, 3), replace=False)] = 0.0
        elif name in ("u", "U"):
            a = np.vstack([rng.uniform(-1.5, 1.5, (6, shape[1])),
                           rng.uniform(-np.pi, np.pi, (6, shape[1]))])  # fmt: skip
        else:
            lo, hi = RANGES[name]
            a = rng.uniform(lo, hi, shape)
        args.append(a)
    return args


# The voyage's closed-loop steps are compared trajectory against trajectory, C loop against
# the CasADi backend, in tests/sim/test_voyage.py and tests/sim/test_loop.py.
POINTWISE = sorted(t for t in TARGETS if not t.startswith("voyage_step"))


@pytest.mark.parametrize("name", POINTWISE)
@given(seed=st.integers(0, 2**32 - 1))
def test_generated_c_equals_symbolic_function(name, seed):
    sx = TARGETS[name]()
    c = load_generated(name)
    args = _inputs(sx, seed)
    expected = [np.array(out) for out in sx(*args)] if sx.n_out() > 1 else [np.array(sx(*args))]
    got = c(*args)
    for e, g, out_name in zip(expected, got, c.name_out, strict=True):
        assert g.shape == e.shape
        err = np.max(np.abs(g - e) / (1.0 + np.abs(e)))
        assert err <= 1e-12, f"{name}.{out_name} differs by {err:.2e}"


def test_buffer_call_reuses_bound_arrays():
    f = load_generated("csad_thrust_force")
    thrust_in, alpha_in = f.inputs
    thrust_in[:, 0] = 1.0
    alpha_in[:, 0] = np.pi / 2
    f.trigger()
    np.testing.assert_allclose(f.outputs[0][:, 0], [0.0, 6.0, -0.21], atol=1e-12)


def test_generated_call_checks_arity_and_shapes():
    f = load_generated("csad_thrust_force")
    with pytest.raises(TypeError, match="takes 2 inputs"):
        f(np.ones(6))
    with pytest.raises(ValueError, match="input `alpha` needs"):
        f(np.ones(6), np.ones(5))
