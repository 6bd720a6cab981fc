from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from autovoyage import CSADParameters, InputError
from autovoyage.symbolic import csad
from autovoyage.vessel import AddedMass, Azimuths, Damping, Hull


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
    assert M[2, 2] == pytest.approx(p.hull.I_z + m * xg**2 + 12.6085)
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


def test_rigid_body_inertia_is_cg_inertia_moved_to_origin_by_parallel_axes():
    # Hull.I_z = m k66^2 is about the CG (MCSimPython's diagonal MRB); M_RB is about Lpp/2:
    # M_RB = H(r_g)^T diag(m, m, I_z) H(r_g) in 3 DOF, H = [[1, 0, 0], [0, 1, x_g], [0, 0, 1]].
    hull = Hull()
    m, xg = hull.mass, hull.x_g
    H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, xg], [0.0, 0.0, 1.0]])
    M_RB = CSADParameters(hull=hull).M_RB()
    np.testing.assert_allclose(M_RB, H.T @ np.diag([m, m, hull.I_z]) @ H, rtol=1e-15)
    np.testing.assert_array_equal(M_RB, M_RB.T)
    assert np.all(np.linalg.eigvalsh(M_RB) > 0)
    assert M_RB[2, 2] - hull.I_z == pytest.approx(0.239, abs=1e-3)  # m x_g^2 (kg m^2)


def _clarke_by_hand(L, B, T, C_B, U, rho):
    # Clarke, Gedling & Hine (1983), the linear derivatives; dimensional with 1/2 rho U L^k.
    s = np.pi * (T / L) ** 2
    q = 0.5 * rho * U
    return {
        "Y_v": -s * (1 + 0.4 * C_B * B / T) * q * L**2,
        "Y_r": -s * (-0.5 + 2.2 * B / L - 0.08 * B / T) * q * L**3,
        "N_v": -s * (0.5 + 2.4 * T / L) * q * L**3,
        "N_r": -s * (0.25 + 0.039 * B / T - 0.56 * B / L) * q * L**4,
    }


def test_clarke_derivatives_match_the_formula_for_another_hull():
    # A 4 m, C_B 0.6 hull at 0.3 m/s in sea water; no added mass, so nothing is removed.
    hull = Hull(length_pp=4.0, beam=0.6, draught=0.2, mass=300.0, block_coefficient=0.6)
    d = Damping.clarke_1983(hull, U=0.3, added_mass=AddedMass(0, 0, 0, 0, 0), rho=1025.0)
    ref = _clarke_by_hand(4.0, 0.6, 0.2, 0.6, 0.3, 1025.0)
    for name, value in ref.items():
        assert getattr(d, name) == pytest.approx(value, rel=1e-13), name
    # X_u and the nonlinear terms stay the default's.
    keep = [f for f in Damping.__dataclass_fields__ if f not in ref]
    assert all(getattr(d, f) == getattr(Damping(), f) for f in keep)


def test_clarke_derivatives_for_csad_at_transit_speed():
    d = Damping.clarke_1983()
    assert (d.Y_v, d.Y_r, d.N_v, d.N_r) == pytest.approx((-5.810, 3.150, -1.926, -5.152), abs=1e-3)


def test_clarke_linear_terms_scale_with_speed():
    d1, d2 = Damping.clarke_1983(U=0.1), Damping.clarke_1983(U=0.05)
    for name in ("Y_v", "Y_r", "N_v", "N_r"):
        assert getattr(d2, name) == pytest.approx(0.5 * getattr(d1, name), rel=1e-13)


def test_plant_hydrodynamic_derivatives_at_reference_speed_are_clarkes():
    # -(C_A(nu) nu + D(nu) nu) of the manoeuvring model, linearised at nu = (U, 0, 0), equals
    # Clarke's total derivatives: the C_A part (Munk moment) is not counted twice.
    U = 0.1
    p = replace(CSADParameters(), damping=Damping.clarke_1983(U=U))
    nu = ca.SX.sym("nu", 3)
    f = csad._coriolis_force(p, nu, nu) + csad._damping_force(p, nu)
    J = np.array(ca.Function("J", [nu], [ca.jacobian(f, nu)])([U, 0.0, 0.0]))
    m, xg = p.hull.mass, p.hull.x_g
    J_rb = np.array([[0, 0, 0], [0, 0, m * U], [0, 0, m * xg * U]])  # C_RB(nu) nu at (U, 0, 0)
    hydro = -(J - J_rb)[1:, 1:]
    h = p.hull
    ref = _clarke_by_hand(h.length_pp, h.beam, h.draught, h.block_coefficient, U, 1000.0)
    expected = [[ref["Y_v"], ref["Y_r"]], [ref["N_v"], ref["N_r"]]]
    np.testing.assert_allclose(hydro, expected, rtol=1e-12)


def test_clarke_linear_damping_has_positive_definite_symmetric_part():
    D = CSADParameters(damping=Damping.clarke_1983()).D()
    assert np.all(np.linalg.eigvalsh(D + D.T) > 0)


def test_clarke_damping_is_dissipative_on_a_grid():
    # nu^T D(nu) nu >= 0 with the nonlinear terms too, as the manoeuvring model evaluates it.
    p = CSADParameters(damping=Damping.clarke_1983())
    nu = ca.SX.sym("nu", 3)
    P = ca.Function("P", [nu], [ca.dot(nu, csad._damping_force(p, nu))])
    u, v, r = np.meshgrid(
        np.linspace(-1, 1, 11), np.linspace(-1, 1, 41), np.linspace(-5, 5, 81), indexing="ij"
    )
    grid = np.vstack([u.ravel(), v.ravel(), r.ravel()])
    power = np.array(P.map(grid.shape[1])(grid)).ravel()
    assert power.min() >= 0.0


def test_clarke_time_constants_are_of_order_length_over_speed():
    # Ships have damping time constants m/d of order L/U (Nomoto T' ~ 1); take 0.2-5 L/U.
    U = 0.1
    p = CSADParameters(damping=Damping.clarke_1983(U=U))
    M, D = p.M(), p.D()
    L_over_U = p.hull.length_pp / U
    for i in (1, 2):  # sway, yaw
        assert 0.2 * L_over_U < M[i, i] / D[i, i] < 5 * L_over_U, (i, M[i, i] / D[i, i])
    assert M[2, 2] / D[2, 2] == pytest.approx(14.48, abs=0.01)
    assert M[1, 1] / D[1, 1] == pytest.approx(26.96, abs=0.01)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"U": 0.0}, r"`U` must be positive and finite, got 0.0; .* use Damping\(\) for DP"),
        ({"U": -0.1}, r"`U` must be positive and finite, got -0.1"),
        ({"rho": float("nan")}, r"`rho` must be positive and finite \(kg/m\^3\), got nan"),
    ],
)
def test_clarke_rejects_non_positive_speed_or_density(kwargs, match):
    with pytest.raises(InputError, match=match):
        Damping.clarke_1983(**kwargs)


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Hull(mass=-1.0), r"Hull `mass` must be positive"),
        (lambda: Hull(block_coefficient=1.2), r"Hull `block_coefficient` must be at most 1"),
        (lambda: Azimuths(thrust_max=0.0), r"`thrust_max` must be positive"),
        (lambda: Azimuths(positions=np.zeros((6, 3))), r"`positions` must have shape"),
        (lambda: Azimuths(positions=np.full((6, 2), np.nan)), r"`positions` must be finite"),
    ],
)
def test_bad_parameters_raise_input_error(make, match):
    with pytest.raises(InputError, match=match):
        make()
