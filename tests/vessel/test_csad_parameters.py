import numpy as np
import pytest

from autovoyage import CSADParameters, InputError
from autovoyage.vessel import Azimuths, Hull


def test_inertia_matrix_symmetric_positive_definite():
    M = CSADParameters().M()
    np.testing.assert_array_equal(M, M.T)
    assert np.all(np.linalg.eigvalsh(M) > 0)


def test_inertia_matrix_has_structure_of_eq_3_9():
    p = CSADParameters()
    M = p.M()
    m, xg = p.hull.mass, p.hull.x_g
    assert M[0, 0] == pytest.approx(m + 3.6975)
    assert M[1, 1] == pytest.approx(m + 29.1179)
    assert M[2, 2] == pytest.approx(p.hull.I_z + 12.6085)
    # symmetrised MA26 / MA62 of MCSimPython
    assert M[1, 2] == pytest.approx(m * xg + (1.1559 + 0.5922) / 2)
    assert M[0, 1] == M[0, 2] == 0.0


def test_linear_damping_is_negated_linear_derivatives():
    p = CSADParameters()
    D = p.D()
    d = p.damping
    np.testing.assert_array_equal(np.diag(D), [-d.X_u, -d.Y_v, -d.N_r])
    assert D[1, 2] == -d.Y_r and D[2, 1] == -d.N_v


def test_configuration_matrix_column_is_force_and_moment_of_each_thruster():
    thr = Azimuths()
    rng = np.random.default_rng(1)
    alpha = rng.uniform(-np.pi, np.pi, thr.count)
    T = thr.configuration(alpha)
    for i, (lx, ly) in enumerate(thr.positions):
        f = np.array([np.cos(alpha[i]), np.sin(alpha[i])])
        np.testing.assert_allclose(T[:, i], [f[0], f[1], lx * f[1] - ly * f[0]], atol=1e-15)


def test_six_thrusters_with_documented_limits():
    thr = Azimuths()
    assert thr.count == 6
    assert thr.thrust_max == 1.5 and thr.azimuth_rate_max == 2.0
    assert thr.positions[0].tolist() == [1.0678, 0.0]


def test_parameters_are_immutable():
    thr = Azimuths()
    with pytest.raises(ValueError):
        thr.positions[0, 0] = 3.0


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Hull(mass=-1.0), r"Hull `mass` must be positive"),
        (lambda: Azimuths(thrust_max=0.0), r"`thrust_max` must be positive"),
        (lambda: Azimuths(positions=np.zeros((6, 3))), r"`positions` must have shape"),
        (lambda: Azimuths(positions=np.full((6, 2), np.nan)), r"`positions` must be finite"),
    ],
)
def test_bad_parameters_raise_input_error(make, match):
    with pytest.raises(InputError, match=match):
        make()
