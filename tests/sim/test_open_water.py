"""The three open-water backends run the same RK4 steps."""

import numpy as np
import pytest

from autovoyage import InputError, simulate_open_water
from autovoyage.sim import default_manoeuvre


@pytest.fixture(scope="module")
def manoeuvre():
    # 2345 steps: two full rollout chunks of 1000 and a padded remainder of 345.
    return default_manoeuvre(duration=46.9, dt=0.02)


def test_generated_rollout_equals_casadi_reference_to_1e_9(manoeuvre):
    x0 = np.array([1.0, -2.0, 0.4, 0.05, 0.0, 0.0])
    ref = simulate_open_water(x0, manoeuvre, v_c=[0.01, 0.01], backend="casadi")
    for backend in ("c", "c-step"):
        res = simulate_open_water(x0, manoeuvre, v_c=[0.01, 0.01], backend=backend)
        assert res.x.shape == (6, manoeuvre.shape[1] + 1)
        np.testing.assert_allclose(res.x, ref.x, rtol=0, atol=1e-9)
        assert res.backend == backend


def test_result_is_component_major_and_read_only(manoeuvre):
    res = simulate_open_water(np.zeros(6), manoeuvre)
    assert res.t.shape == (manoeuvre.shape[1] + 1,)
    assert res.t[1] == pytest.approx(0.02)
    with pytest.raises(ValueError):
        res.x[0, 0] = 1.0


def test_default_manoeuvre_crab_phase_has_no_yaw_moment():
    from autovoyage.symbolic import csad

    U = default_manoeuvre(duration=3.0, dt=1.0)
    tau = np.array(csad.thrust_force()(U[:6, 1], U[6:, 1])).ravel()
    assert tau[1] > 2.0 and abs(tau[2]) < 1e-4 and abs(tau[0]) < 1e-12


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"x0": np.zeros(5)}, r"`x0` must have shape \(6,\)"),
        ({"U": np.zeros((11, 4))}, r"`U` must have shape \(12, N >= 1\)"),
        ({"v_c": [0.0, np.nan]}, r"`v_c` contains NaN"),
        ({"dt": -0.1}, r"`dt` must be positive"),
        ({"backend": "fortran"}, r"`backend` must be one of"),
    ],
)
def test_bad_arguments_raise_input_error(kwargs, match):
    args = {"x0": np.zeros(6), "U": np.zeros((12, 4)), **kwargs}
    x0, U = args.pop("x0"), args.pop("U")
    with pytest.raises(InputError, match=match):
        simulate_open_water(x0, U, **args)
