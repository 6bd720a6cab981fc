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
[Cla83]  D. Clarke, P. Gedling, G. Hine (1983), "The application of manoeuvring criteria in hull
         design using linear theory", Trans. RINA 125, pp. 45-68: regression formulas for the
         linear sway-yaw derivatives from L, B, T and C_B (rotating-arm data), as transcribed in
         MSS (cybergalactic/MSS, ``VESSELS/clarke83.m``).
[MSS]    Marine Systems Simulator (cybergalactic/MSS): ``GNC/rbody.m`` (radii of gyration are
         about the CG; M_RB at the origin is H(r_g)^T M_RB,CG H(r_g)) and ``VESSELS/clarke83.m``
         (``Iz = m * R66^2 + m * xg^2``, "moment of inertia about the CO").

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
        Yaw moment of inertia about the centre of gravity, m k66^2 [kg m^2]. 61.769 [MCSim]:
        ``vessel_json.json`` holds ``main.k66`` = 0.696 m and a diagonal ``MRB`` whose yaw
        entry is m k66^2 = 61.768936 with no m x_g coupling, the CG form of [MSS]
        ``GNC/rbody.m`` (radii of gyration "with respect to CG"). :meth:`CSADParameters.M_RB`
        moves it to the body origin.
    x_g : float
        Longitudinal centre of gravity from the body origin at Lpp/2 [m], forward positive.
        0.0433 [MCSim] (``main.CG``; ``vesselABC_json.json`` ``r_g`` = [0.043288, 0, 0]).
    block_coefficient : float
        C_B = displaced volume / (Lpp B T) [-]. 0.817 [MCSim] (``main.C_B``); used by
        :meth:`Damping.clarke_1983`.
    """

    length_pp: float = 2.578
    beam: float = 0.444
    draught: float = 0.133
    mass: float = 127.512
    I_z: float = 61.769
    x_g: float = 0.0433
    block_coefficient: float = 0.817

    def __post_init__(self) -> None:
        for name in ("length_pp", "beam", "draught", "mass", "I_z", "block_coefficient"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"Hull `{name}` must be positive and finite, got {value!r}")
        if self.block_coefficient > 1:
            raise InputError(
                f"Hull `block_coefficient` must be at most 1, got {self.block_coefficient!r}"
            )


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

    [Brørby]'s linear yaw term N_r = -0.0168 N m s is implausibly small for a 2.58 m hull:
    m33/d33 = 74.6 / 0.0168 = 4441 s, i.e. 172 L/U at 0.1 m/s, where ships have about one
    L/U; d33 balances a 0.5 N m moment only at r = 5.5 rad/s (the manoeuvring model settles at
    4.4 rad/s after about 500 s). :meth:`clarke_1983` replaces the linear sway-yaw terms by the
    regression of [Cla83] (m33/d33 = 14.5 s at 0.1 m/s) and keeps the nonlinear ones; the
    default stays [Brørby]'s until the plant is re-tuned.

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
        """Return the full set of [Brørby], with the five CyberShip II terms (not dissipative).

        Returns
        -------
        Damping
            The default with Y_r -7.25, Y_rr -3.45, Y_rv -0.805, Y_vr -0.845 and N_vr 0.08.
        """
        return cls(Y_r=-7.25, Y_rr=-3.45, Y_rv=-0.805, Y_vr=-0.845, N_vr=0.08)

    @classmethod
    def clarke_1983(
        cls,
        hull: Hull | None = None,
        U: float = 0.1,
        *,
        added_mass: AddedMass | None = None,
        rho: float = 1000.0,
    ) -> Damping:
        """Return the default with linear sway-yaw terms from the regression of [Cla83].

        Clarke et al. give the linear hydrodynamic derivatives Y_v, Y_r, N_v, N_r of a hull
        from L, B, T and C_B. Measured on a rotating arm, they are the whole hydrodynamic
        force, so they include the inviscid added-mass terms that the manoeuvring model
        already carries in C_A(nu_r) nu_r (the Munk moment). Those terms, linearised at
        nu = (U, 0, 0), are removed here, so that the plant's hydrodynamic derivatives at that
        point are Clarke's. X_u and every nonlinear term stay the default's (Clarke gives no
        surge term; the default's nonlinear set is dissipative).

        The derivatives are proportional to U (lift on the hull: force ~ U v, so Y_v, Y_r,
        N_v, N_r ~ 1/2 rho U L^2, L^3, L^3, L^4). They are evaluated at the reference speed
        ``U`` and then held constant: the plant is damped at every speed as it would be at U,
        too much below it and too little above. The transit speed u_d = 0.1 m/s of the thesis
        is the natural point; in DP (U -> 0) Clarke's terms vanish and only [Brørby]'s
        nonlinear terms remain, so keep :class:`Damping` or a small ``U`` for DP studies.

        For CSAD (the default hull, ``U`` = 0.1 m/s, ``rho`` = 1000 kg/m^3):

        ===========  ===================  ==================  ========================
        derivative   [Cla83], total       this damping set    [Brørby] default
        ===========  ===================  ==================  ========================
        Y_v          -5.810 N s/m         -5.810              -4.67
        Y_r          +2.781 N s           +3.150              0 (-7.25 CyberShip II)
        N_v          -4.469 N s           -1.926              0
        N_r          -5.240 N m s         -5.152              -0.0168
        ===========  ===================  ==================  ========================

        With M of :meth:`CSADParameters.M`: m22/d22 = 27.0 s and m33/d33 = 14.5 s
        (0.56 L/U), against 33.5 s and 4441 s for the default. In the manoeuvring model a
        0.5 N m yaw moment from rest turns the hull at 0.094 rad/s (63 % after 14 s), against
        4.4 rad/s (63 % after about 500 s) for the default.

        Parameters
        ----------
        hull : Hull, optional
            Main dimensions Lpp, B, T [m] and C_B [-] (default: CSAD's :class:`Hull`).
        U : float
            Reference forward speed [m/s], positive; every linear term scales with it.
        added_mass : AddedMass, optional
            The added mass whose C_A terms are removed (default: CSAD's :class:`AddedMass`,
            the one :class:`CSADParameters` uses). ``AddedMass(0, 0, 0, 0, 0)`` returns
            Clarke's derivatives unchanged.
        rho : float
            Water density [kg/m^3]; 1000 for the fresh-water basin of MC-Lab.

        Returns
        -------
        Damping
            The default with Y_v, Y_r, N_v, N_r replaced [N s/m, N s, N s, N m s].

        Raises
        ------
        InputError
            If ``U`` or ``rho`` is not positive and finite.

        Examples
        --------
        >>> d = Damping.clarke_1983()
        >>> round(d.N_r, 3), round(d.Y_v, 3)
        (-5.152, -5.81)
        >>> half = Damping.clarke_1983(U=0.05)   # linear in U
        >>> round(half.N_r / d.N_r, 12)
        0.5
        >>> Damping.clarke_1983(U=0.0)
        Traceback (most recent call last):
        ...
        autovoyage.errors.InputError: `U` must be positive and finite, got 0.0; Clarke's ...
        """
        if not (np.isfinite(U) and U > 0):
            raise InputError(
                f"`U` must be positive and finite, got {U!r}; Clarke's derivatives vanish at"
                " U = 0: take the transit speed (0.1 m/s) or use Damping() for DP"
            )
        if not (np.isfinite(rho) and rho > 0):
            raise InputError(f"`rho` must be positive and finite (kg/m^3), got {rho!r}")
        h = hull or Hull()
        L, B, T, C_B = h.length_pp, h.beam, h.draught, h.block_coefficient
        # [Cla83] regression (as in MSS VESSELS/clarke83.m), prime system of Fossen (2021),
        # app. D: v' = v/U, r' = r L/U, force' = Y/(1/2 rho U^2 L^2), moment' = N/(... L^3).
        s = np.pi * (T / L) ** 2
        Y_v = -s * (1.0 + 0.4 * C_B * B / T)
        Y_r = -s * (-0.5 + 2.2 * B / L - 0.08 * B / T)
        N_v = -s * (0.5 + 2.4 * T / L)
        N_r = -s * (0.25 + 0.039 * B / T - 0.56 * B / L)
        q = 0.5 * rho * U  # dimensional: Y_v q L^2, Y_r and N_v q L^3, N_r q L^4
        # C_A(nu) nu of the manoeuvring model (Fossen 2011, eq. 6.50 in 3 DOF), linearised at
        # (U, 0, 0): sway a11 U r; yaw (a22 - a11) U v + a23 U r. Its negative is part of
        # Clarke's derivatives, so the damping keeps the rest.
        a = (added_mass or AddedMass()).matrix()
        return cls(
            Y_v=float(q * L**2 * Y_v),
            Y_r=float(q * L**3 * Y_r + a[0, 0] * U),
            N_v=float(q * L**3 * N_v + (a[1, 1] - a[0, 0]) * U),
            N_r=float(q * L**4 * N_r + a[1, 2] * U),
        )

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
        """Return the rigid-body inertia matrix about the origin at Lpp/2 (Fossen 2011, eq. 6.7).

        ``hull.I_z`` is about the CG (see :class:`Hull`), so the yaw entry about the origin
        is I_z + m x_g^2 by the parallel-axes theorem, as in [MSS] ``GNC/rbody.m``
        (H(r_g)^T M_RB,CG H(r_g)) and ``VESSELS/clarke83.m`` (``Iz = m * R66^2 + m * xg^2``).
        For CSAD m x_g^2 = 0.239 kg m^2: I_z 61.769 -> 62.008 kg m^2 (+0.39 %). MCSimPython's
        own ``CSADMan3DOF`` (``MCSimPython/simulator/csad.py`` line 59, 0.1.6) uses the
        diagonal CG-form ``MRB`` of ``vessel_json.json`` as it is, i.e. it drops x_g entirely.

        Returns
        -------
        ndarray, shape (3, 3)
            [[m, 0, 0], [0, m, m x_g], [0, m x_g, I_z + m x_g^2]] of ``hull``
            [kg, kg m, kg m^2].
        """
        m, xg, iz = self.hull.mass, self.hull.x_g, self.hull.I_z
        return np.array([[m, 0.0, 0.0], [0.0, m, m * xg], [0.0, m * xg, iz + m * xg**2]])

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
