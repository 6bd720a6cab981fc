"""Published parameters of the C/S Arctic Drillship (CSAD), a 1:90 model.

Every number carries its source. The thesis takes its parameters from Bjørnø (2016),
which is not public; the figures here come from the public sources listed in
``shared/reference/csad.md``. Only numbers were copied, never code.

Sources
-------
[MCSim]  MCSimPython 0.1.6, ``vessel_data/CSAD/vessel_json.json`` (hull, VERES-derived) and
         ``vesselABC_json.json`` (``MA``, infinite-frequency added mass).
[Brørby] B. T. Brørby (2022), btbrorby/csad_dp, ``src/simulator/src/generateModelData_CSAD.py``:
         identified nonlinear manoeuvring damping and the thruster limits.
[Thr]    Thruster positions, identical in MCSimPython ``thruster_data.py``, the NTNU-MCS
         cybership_software_suite URDF and btbrorby/csad_dp ``params.yaml``.
[Skj04]  R. Skjetne, Ø. Smogeli, T. I. Fossen (2004), "Modeling, identification, and adaptive
         maneuvering of CyberShip II", the damping structure that [Brørby]'s names follow.

Units are SI at model scale; body frame x forward, y starboard, z down.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from autovoyage.errors import InputError
from autovoyage.types import FloatArray

__all__ = ["AddedMass", "Azimuths", "CSADParameters", "Damping", "Hull"]


def _frozen_array(value: object, shape: tuple[int, ...], name: str) -> FloatArray:
    arr = np.array(value, dtype=float)
    if arr.shape != shape:
        raise InputError(f"`{name}` must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"`{name}` must be finite, got {arr.tolist()}")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Hull:
    """Main dimensions and rigid-body inertia of CSAD.

    Parameters
    ----------
    length_pp : float
        Length between perpendiculars [m]. 2.578 [MCSim], equal to the thesis' Table 4.1.
    beam : float
        Breadth [m]. 0.444 [MCSim] (0.440 in the thesis' Table 4.1).
    draught : float
        Draught [m]. 0.133 [MCSim], equal to the thesis' Table 4.1.
    mass : float
        Mass m [kg]. 127.512 [MCSim] (127.92 in the thesis; 0.3 % apart).
    I_z : float
        Yaw moment of inertia about the body origin [kg m^2]. 61.769 [MCSim].
    x_g : float
        Longitudinal centre of gravity from the body origin at Lpp/2 [m], forward positive.
        0.0433 [MCSim].
    """

    length_pp: float = 2.578
    beam: float = 0.444
    draught: float = 0.133
    mass: float = 127.512
    I_z: float = 61.769
    x_g: float = 0.0433

    def __post_init__(self) -> None:
        for name in ("length_pp", "beam", "draught", "mass", "I_z"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"Hull `{name}` must be positive and finite, got {value!r}")


@dataclass(frozen=True)
class AddedMass:
    """Infinite-frequency added-mass derivatives (Fossen's sign: X_udot < 0).

    From [MCSim] ``MA``: MA11 3.6975, MA22 29.1179, MA66 12.6085, MA26 1.1559, MA62 0.5922.
    ``MA`` is not symmetric there; :meth:`matrix` uses the mean of MA26 and MA62 for both
    off-diagonal terms so that M = M^T > 0 as eq. 3.9 requires.

    Parameters
    ----------
    X_udot : float
        Surge force per surge acceleration [kg]; -MA11.
    Y_vdot : float
        Sway force per sway acceleration [kg]; -MA22.
    N_rdot : float
        Yaw moment per yaw acceleration [kg m^2]; -MA66.
    Y_rdot : float
        Sway-yaw coupling, sway force per yaw acceleration [kg m]; -MA26.
    N_vdot : float
        Yaw-sway coupling, yaw moment per sway acceleration [kg m]; -MA62.
    """

    X_udot: float = -3.6975
    Y_vdot: float = -29.1179
    N_rdot: float = -12.6085
    Y_rdot: float = -1.1559
    N_vdot: float = -0.5922

    def matrix(self) -> FloatArray:
        """Return the symmetrised 3-DOF added-mass matrix M_A.

        Returns
        -------
        ndarray, shape (3, 3)
            diag(-X_udot, -Y_vdot, -N_rdot) with -(Y_rdot + N_vdot) / 2 at (1, 2) and (2, 1)
            [kg, kg m, kg m^2].
        """
        a23 = -0.5 * (self.Y_rdot + self.N_vdot)
        return np.array(
            [[-self.X_udot, 0.0, 0.0], [0.0, -self.Y_vdot, a23], [0.0, a23, -self.N_rdot]]
        )


@dataclass(frozen=True)
class Damping:
    """Manoeuvring damping derivatives of CSAD [Brørby], in the structure of [Skj04].

    With relative velocity nu_r = (u, v, r) the damping matrix D(nu_r) has

    - d11 = -X_u - X_uu|u| - X_uuu u^2
    - d22 = -Y_v - Y_vv|v| - Y_rv|r| - Y_vvv v^2
    - d23 = -Y_r - Y_vr|v| - Y_rr|r|
    - d32 = -N_v - N_vv|v| - N_rv|r|
    - d33 = -N_r - N_vr|v| - N_rr|r| - N_rrr r^2

    so that a name's first index is the velocity it multiplies in absolute value
    (Y_rv: |r| v).

    The default keeps [Brørby]'s CSAD terms and sets five to zero: Y_r -7.25, Y_rr -3.45,
    Y_rv -0.805, Y_vr -0.845 and N_vr 0.08 equal CyberShip II's values in [Skj04] (a 23.8 kg,
    1.255 m model), so they were borrowed, not identified on CSAD; with CSAD's small yaw
    damping they make D(nu) indefinite (nu^T D(nu) nu = -12.8 W at v = -0.33 m/s,
    r = 3 rad/s), and the hull then spins up from rest under a 0.1 N m moment. Without them
    nu^T D(nu) nu >= 0 for every nu. :meth:`brorby_2022` gives the full published set.

    Parameters
    ----------
    X_u, X_uu, X_uuu : float
        Terms of d11 in 1, |u|, u^2 [N s/m, N s^2/m^2, N s^3/m^3].
    Y_v, Y_vv, Y_rv, Y_vvv : float
        Terms of d22 in 1, |v|, |r|, v^2 [N s/m, N s^2/m^2, N s^2/m, N s^3/m^3].
    Y_r, Y_vr, Y_rr : float
        Sway force per yaw rate in d23, in 1, |v|, |r| [N s, N s^2/m, N s^2].
    N_v, N_vv, N_rv : float
        Yaw moment per sway velocity in d32, in 1, |v|, |r| [N s, N s^2/m, N s^2].
    N_r, N_vr, N_rr, N_rrr : float
        Yaw damping d33 in 1, |v|, |r|, r^2 [N m s, N s^2, N m s^2, N m s^3].
    """

    X_u: float = -2.33
    X_uu: float = 0.0
    X_uuu: float = -8.56
    Y_v: float = -4.67
    Y_vv: float = 0.398
    Y_vvv: float = -313.0
    Y_r: float = 0.0
    Y_rr: float = 0.0
    Y_rv: float = 0.0
    Y_vr: float = 0.0
    N_v: float = 0.0
    N_vv: float = -0.209
    N_r: float = -0.0168
    N_rr: float = -0.0115
    N_rrr: float = -0.000358
    N_rv: float = 0.08
    N_vr: float = 0.0

    @classmethod
    def brorby_2022(cls) -> Damping:
        """Return the full set of [Brørby], with the five CyberShip II terms (not dissipative)."""
        return cls(Y_r=-7.25, Y_rr=-3.45, Y_rv=-0.805, Y_vr=-0.845, N_vr=0.08)

    def linear(self) -> FloatArray:
        """Return the linear damping D of the control design model, eq. 3.10.

        The linearisation at nu = 0 of D(nu) nu: the linear derivatives, negated.

        Returns
        -------
        ndarray, shape (3, 3)
            [[-X_u, 0, 0], [0, -Y_v, -Y_r], [0, -N_v, -N_r]], rows surge, sway, yaw.
        """
        return np.array(
            [[-self.X_u, 0.0, 0.0], [0.0, -self.Y_v, -self.Y_r], [0.0, -self.N_v, -self.N_r]]
        )


# [Thr] positions (lx, ly) in metres from the body origin; thrusters numbered 1-6 as there.
_THRUSTER_POSITIONS = (
    (1.0678, 0.0),  # 1 bow centre
    (0.9344, 0.11),  # 2 bow starboard
    (0.9344, -0.11),  # 3 bow port
    (-1.1644, 0.0),  # 4 stern centre
    (-0.9911, -0.1644),  # 5 stern port
    (-0.9911, 0.1644),  # 6 stern starboard
)
_THRUSTER_NAMES = (
    "bow centre",
    "bow starboard",
    "bow port",
    "stern centre",
    "stern port",
    "stern starboard",
)


@dataclass(frozen=True)
class Azimuths:
    """The six azimuth thrusters of CSAD.

    Parameters
    ----------
    positions : ndarray, shape (6, 2)
        (lx, ly) of each thruster in the body frame [m] [Thr]; any (n, 2) is accepted.
    thrust_max : float
        Largest force of one thruster [N]. 1.5 N, the ``thrust_max`` of [Brørby] and the
        value most sources quote. The thrust coefficients of 0.38-0.56 N at full command in
        the same file describe the propeller map at nominal command, not a force limit, and
        the 1.491 N / -0.85 N pair of Lyngstadaas (2018) describes a fixed-angle thruster
        that reverses; an azimuth turns instead of reversing, so one limit is enough.
    azimuth_rate_max : float
        Largest azimuth turning rate [rad/s]. 2.0 [Brørby].
    names : tuple of str
        Thruster names, in the order of ``positions``.
    """

    positions: FloatArray = field(default_factory=lambda: np.array(_THRUSTER_POSITIONS))
    thrust_max: float = 1.5
    azimuth_rate_max: float = 2.0
    names: tuple[str, ...] = _THRUSTER_NAMES

    def __post_init__(self) -> None:
        pos = np.array(self.positions, dtype=float)
        if pos.ndim != 2 or pos.shape[1] != 2 or len(pos) < 1:
            raise InputError(f"`positions` must have shape (n, 2), got {pos.shape}")
        object.__setattr__(self, "positions", _frozen_array(pos, pos.shape, "positions"))
        if len(self.names) != len(pos):
            raise InputError(f"`names` has {len(self.names)} entries for {len(pos)} thrusters")
        for name in ("thrust_max", "azimuth_rate_max"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"`{name}` must be positive and finite, got {value!r}")

    @property
    def count(self) -> int:
        """Number of thrusters."""
        return len(self.positions)

    def configuration(self, alpha: FloatArray) -> FloatArray:
        """Thrust configuration matrix T(alpha), shape (3, n): tau = T(alpha) @ thrust.

        Column i is [cos a_i, sin a_i, lx_i sin a_i - ly_i cos a_i].

        Parameters
        ----------
        alpha : ndarray, shape (n,)
            Azimuth angles [rad], measured from the body x axis towards starboard.

        Returns
        -------
        ndarray, shape (3, n)
            T(alpha): thrust [N] of each azimuth to [X, Y, N] in the body frame [N, N, N m].
        """
        alpha = np.asarray(alpha, dtype=float)
        lx, ly = self.positions[:, 0], self.positions[:, 1]
        c, s = np.cos(alpha), np.sin(alpha)
        return np.vstack([c, s, lx * s - ly * c])


@dataclass(frozen=True)
class CSADParameters:
    """All parameters of the CSAD 3-DOF model.

    Parameters
    ----------
    hull : Hull
        Main dimensions and rigid-body inertia, the source of :meth:`M_RB`.
    added_mass : AddedMass
        Infinite-frequency added mass, the source of :meth:`M_A`.
    damping : Damping
        Manoeuvring damping; :meth:`D` is its linear part.
    thrusters : Azimuths
        The azimuth thrusters' positions and limits.

    Examples
    --------
    >>> p = CSADParameters()
    >>> round(float(p.M()[0, 0]), 2)   # m - X_udot (kg)
    131.21
    >>> bool(np.all(np.linalg.eigvalsh(p.M()) > 0))
    True
    """

    hull: Hull = field(default_factory=Hull)
    added_mass: AddedMass = field(default_factory=AddedMass)
    damping: Damping = field(default_factory=Damping)
    thrusters: Azimuths = field(default_factory=Azimuths)

    def M_RB(self) -> FloatArray:
        """Return the rigid-body inertia matrix in surge, sway, yaw (Fossen 2011, eq. 6.7).

        Returns
        -------
        ndarray, shape (3, 3)
            [[m, 0, 0], [0, m, m x_g], [0, m x_g, I_z]] of ``hull`` [kg, kg m, kg m^2].
        """
        m, xg, iz = self.hull.mass, self.hull.x_g, self.hull.I_z
        return np.array([[m, 0.0, 0.0], [0.0, m, m * xg], [0.0, m * xg, iz]])

    def M_A(self) -> FloatArray:
        """Return the symmetrised added-mass matrix.

        Returns
        -------
        ndarray, shape (3, 3)
            ``added_mass.matrix()``, see :meth:`AddedMass.matrix`.
        """
        return self.added_mass.matrix()

    def M(self) -> FloatArray:
        """Return the system inertia matrix M = M_RB + M_A = M^T > 0 of eq. 3.9.

        Returns
        -------
        ndarray, shape (3, 3)
            Symmetric and positive definite [kg, kg m, kg m^2].
        """
        return self.M_RB() + self.M_A()

    def D(self) -> FloatArray:
        """Return the linear damping matrix of the design model, eq. 3.10.

        Returns
        -------
        ndarray, shape (3, 3)
            The linear part of ``damping``, :meth:`Damping.linear`.
        """
        return self.damping.linear()
