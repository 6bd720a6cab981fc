"""Curvature-aware speed profiles: how fast the path point may move along each segment.

The thesis' speed assignment (eq. 7.13-7.15) moves the path point at a constant u_d. Through a
turn of curvature kappa that asks for a yaw rate r_d = kappa u and a yaw acceleration
r_d' = (kappa_l u + kappa u_l) u (kappa_l = d kappa / d l, l the arc length), which at a
BINN waypoint reach 2.5 rad/s and 7 rad/s^2 while CSAD's thrusters give about 0.12 rad/s^2.
Here each segment gets a speed u(theta) = u_d g(theta), with g a Bernstein polynomial
(degree ``PROFILE_DEGREE`` of :mod:`autovoyage.symbolic.pathgen`), chosen by a linear
program to be as fast as it may be while, at every sampled theta,

- |kappa| u <= r_max                                   (yaw rate),
- |kappa_l| u^2 <= beta r_dot_max                       (yaw acceleration, curvature change),
- |kappa| u |u_l| <= (1 - beta) r_dot_max                (yaw acceleration, speed change),
- |u u_l| <= a_max                                      (surge acceleration along the path),
- g_min <= g <= 1, g and g' continuous across joints (v_s and v_s^s continuous), starting
  from u_d on a path's first segment; :func:`plan_profiles` replans the segment being flown
  from where the path point is, together with the next one.

The last three are linear in the Bernstein coefficients once u <= u_d is used to bound the
products (u |u_l| <= u_d |u_l|), so the program is an LP (HiGHS, :mod:`autovoyage.lp`). The
curvature vanishes at every joint (p'' = p''' = 0 there, eq. 7.6-7.7), so u_d at the joints is
always allowed by the first two limits; a segment whose turn starts too close to its start to
slow down within a_max gets the profile that breaks the limits least, and its ``slack`` (the
largest relative excess of g over what the limits allow, g / g_allowed - 1) says by how much:
0.5 means 50 % faster than the hull can turn there, and a near-cusp, whose curvature no speed
above g_min u_d can fly, has a large slack.

:meth:`SpeedLimits.for_vessel` derives the limits from CSAD's thrust capacity with a margin.
"""

from __future__ import annotations

import functools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from autovoyage.errors import InputError
from autovoyage.lp import Entries, solve_lp
from autovoyage.symbolic.pathgen import GEOMETRY_SIZE, ORDER, PROFILE_DEGREE
from autovoyage.types import FloatArray

__all__ = ["ProfilePlan", "SpeedLimits", "curvature", "plan_profile", "plan_profiles"]

_SAMPLES = 120  # theta grid of the LP's constraints
_SLACK_WEIGHT = 1e3  # per unit relative excess of g, against the mean of g (the time's proxy)
_G_FLOOR = 1e-6  # smallest allowed g the relative slack is measured against


def _is_real(value: object) -> bool:
    """A real number (numpy's too), not a bool, a string or a complex number."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


@dataclass(frozen=True)
class SpeedLimits:
    """What the hull can do, for the speed profile of a path.

    Parameters
    ----------
    u_d : float
        Desired speed on straight parts [m/s].
    r_max : float
        Largest yaw rate [rad/s].
    r_dot_max : float
        Largest yaw acceleration [rad/s^2].
    a_max : float
        Largest acceleration or deceleration along the path [m/s^2].
    g_min : float
        Slowest speed as a fraction of u_d (the path point never stops inside a segment).
    beta : float
        Share of r_dot_max given to the curvature's change; the rest to the speed's change.
    """

    u_d: float
    r_max: float
    r_dot_max: float
    a_max: float
    g_min: float = 0.02
    beta: float = 0.5

    def __post_init__(self) -> None:
        for name in ("u_d", "r_max", "r_dot_max", "a_max"):
            value = getattr(self, name)
            if not (_is_real(value) and np.isfinite(value) and value > 0):
                raise InputError(f"SpeedLimits `{name}` must be positive and finite, got "
                                 f"{value!r}")  # fmt: skip
            object.__setattr__(self, name, float(value))
        for name in ("g_min", "beta"):
            value = getattr(self, name)
            if not (_is_real(value) and np.isfinite(value) and 0 < value < 1):
                raise InputError(f"SpeedLimits `{name}` must be in (0, 1), got {value!r}")
            object.__setattr__(self, name, float(value))

    @classmethod
    def for_vessel(cls, u_d: float, *, margin: float = 1 / 3, params: object = None
                   ) -> SpeedLimits:  # fmt: skip
        """Limits from the vessel's thrust capacity, each a ``margin`` of what it could do.

        With the pure-axis capacities X_max, Y_max, N_max of the thrust allocation and the
        inertia M = M_RB + M_A:

        - a_max = margin X_max / m11 (surge acceleration);
        - r_dot_max = margin N_max / m33 (yaw acceleration);
        - r_max = margin Y_max / (m11 u_d): the sway force of a steady turn at u_d is about
          m11 u r (Coriolis and added-mass Munk terms), which the thrusters must balance.

        The rest of the capacity (1 - margin) stays with the feedback that corrects errors.
        For CSAD at u_d = 0.1 m/s and margin 1/3: a_max = 0.022 m/s^2, r_dot_max =
        0.041 rad/s^2, r_max = 0.22 rad/s.

        Parameters
        ----------
        u_d : float
            Desired speed [m/s].
        margin : float
            Fraction of the capacity the path may ask for, in (0, 1].
        params : CSADParameters, optional
            Vessel data; default CSAD's.

        Returns
        -------
        SpeedLimits
        """
        from autovoyage.allocation.capacity import thrust_capacity  # late: builds C
        from autovoyage.vessel import CSADParameters

        if not (_is_real(margin) and np.isfinite(margin) and 0 < margin <= 1):
            raise InputError(f"`margin` must be in (0, 1], got {margin!r}")
        if not (_is_real(u_d) and np.isfinite(u_d) and u_d > 0):
            raise InputError(f"`u_d` must be positive, got {u_d!r}")
        p = params if params is not None else CSADParameters()
        cap = thrust_capacity(p.thrusters)  # six LPs, once per thruster set and process
        m11, m33 = float(p.M()[0, 0]), float(p.M()[2, 2])
        return cls(u_d=float(u_d), r_max=margin * cap.Y_max / (m11 * u_d),
                   r_dot_max=margin * cap.N_max / m33, a_max=margin * cap.X_max / m11)


@dataclass(frozen=True)
class ProfilePlan:
    """A segment's planned speed profile.

    Parameters
    ----------
    g : ndarray, shape (PROFILE_DEGREE + 1,)
        Bernstein coefficients of g(theta) = u / u_d.
    slack : float
        Largest relative excess of g over what the limits allow on the grid, g / g_allowed - 1
        (0: every limit holds, to 1e-9).
    """

    g: FloatArray
    slack: float


def _tangents(c: FloatArray, theta: FloatArray) -> list[tuple[FloatArray, FloatArray]]:
    """(x, y) of the segment's first three theta derivatives at ``theta``.

    The arithmetic of numpy's ``polyder`` (``j * c[j]``, order by order) and ``polyval``
    (Horner from the top), on x and y at once without their per-call overhead: bit for bit
    the same numbers.
    """
    d = np.stack([c[: ORDER + 1], c[ORDER + 1 : 2 * ORDER + 2]])  # (2, ORDER + 1): x, y
    theta = np.asarray(theta, float)
    out = []
    for _ in (1, 2, 3):
        d = d[:, 1:] * np.arange(1, d.shape[1])
        value = d[:, -1][:, None] + theta * 0
        for i in range(2, d.shape[1] + 1):
            value = d[:, -i][:, None] + value * theta
        out.append((value[0], value[1]))
    return out


def curvature(c: FloatArray, theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The speed ``|p_d^theta|``, the curvature kappa and its arc-length derivative kappa_l along a segment.

    Parameters
    ----------
    c : ndarray, shape (42,)
        Segment coefficients (only the geometry, c[:17], is read).
    theta : ndarray
        Points of the segment, in [0, 1].

    Returns
    -------
    speed : ndarray
        ``|p_d^theta|`` [m].
    kappa : ndarray
        Signed curvature (x' y'' - x'' y') / |p'|^3 [1/m].
    kappa_l : ndarray
        d kappa / d l = (d kappa / d theta) / |p'| [1/m^2].
    """
    (x1, y1), (x2, y2), (x3, y3) = _tangents(np.asarray(c, float), np.asarray(theta, float))
    speed = np.hypot(x1, y1)
    cross = x1 * y2 - x2 * y1
    kappa = cross / speed**3
    kappa_t = (x1 * y3 - x3 * y1) / speed**3 - 3 * cross * (x1 * x2 + y1 * y2) / speed**5
    return speed, kappa, kappa_t / speed


def _bernstein_rows(theta: FloatArray, n: int) -> FloatArray:
    k = np.arange(n + 1)
    binomial = np.array([math.comb(n, j) for j in k], dtype=float)
    return binomial * theta[:, None] ** k * (1 - theta[:, None]) ** (n - k)


def plan_profile(c: FloatArray, limits: SpeedLimits, *, start: tuple[float, float] = (1.0, 0.0),
                 samples: int = _SAMPLES) -> ProfilePlan:  # fmt: skip
    """Plan the speed profile g(theta) of one segment on [0, 1] (see the module docstring).

    Parameters
    ----------
    c : ndarray, shape (42,)
        The segment (its geometry, c[:17], is read).
    limits : SpeedLimits
        What the hull can do.
    start : (2,)
        g and dg/dtheta at theta = 0: the previous segment's at its end (u_d, 0 for a
        path's first segment).
    samples : int
        Points of the theta grid the limits are imposed on.

    Returns
    -------
    ProfilePlan
        The Bernstein coefficients of g and the slack.
    """
    return plan_profiles([(c, 0.0)], limits, start=start, samples=samples)[0]


def _rows(theta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Bernstein rows of g and of g' at ``theta``, each (len(theta), n + 1)."""
    n = PROFILE_DEGREE
    diff = np.zeros((n, n + 1))
    diff[np.arange(n), np.arange(n)], diff[np.arange(n), np.arange(n) + 1] = -n, n
    return _bernstein_rows(theta, n), _bernstein_rows(theta, n - 1) @ diff


@functools.lru_cache(maxsize=8)
def _limit_rows(m: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The nonzero entries (rows, columns, values) of the rows g, g' and -g' at ``m`` grid
    points over a piece's n + 1 coefficients: the part of the LP that never changes."""
    B, dB = _rows(np.linspace(0.0, 1.0, m))
    dense = np.vstack([B, dB, -dB])
    rows, cols = np.nonzero(dense)
    return rows, cols, dense[rows, cols]


def plan_profiles(pieces: list[tuple[FloatArray, float]], limits: SpeedLimits, *,
                  start: tuple[float, float] = (1.0, 0.0), samples: int = _SAMPLES
                  ) -> list[ProfilePlan]:  # fmt: skip
    """Plan the speed profiles of consecutive segments together, from a point of the first.

    Each piece is a segment and the theta_s its profile starts at: the first piece's profile
    is replanned from where the path point is, matching there the value and slope ``start``
    it has now, so the speed assignment stays C^1 in time (bumpless); the others start at
    theta = 0. A profile lives on [theta_s, 1] (:func:`autovoyage.symbolic.pathgen.
    speed_ratio`). Consecutive pieces share g and dg/dtheta at their joint (there |p^theta|
    is lambda on both sides, so v_s and v_s^s stay continuous). The last piece ends level
    (g' = 0) but may end below u_d: near a joint of a hard turn the curvature is still high,
    and the next decision replans that end together with the segment that follows. Planning the segment being flown
    together with the next one lets the vessel slow down before a hard turn that starts just
    after a waypoint.

    Parameters
    ----------
    pieces : list of (c, theta_s)
        Segments (42 coefficients; the geometry is read) and the theta each profile
        starts at (in [0, 0.95]; 0 for all but the first).
    limits : SpeedLimits
        What the hull can do.
    start : (2,)
        g and dg/dtheta at the first piece's theta_s.
    samples : int
        Points of each piece's grid the limits are imposed on.

    Returns
    -------
    list of ProfilePlan
        One per piece: the Bernstein coefficients of g on [theta_s, 1] and the slack.
    """
    n = PROFILE_DEGREE
    m, u_d, tiny = samples, limits.u_d, 1e-300
    k = len(pieces)
    width = n + 1 + m  # per piece: coefficients, then a slack per sample
    tau = np.linspace(0.0, 1.0, m)
    B, dB = _rows(tau)  # d/dtau; d/dtheta = d/dtau / (1 - theta_s)
    A_ub, b_ub, grids, eq_rows, eq_rhs = [], [], [], [], []
    c_vec = np.zeros(k * width)

    def row(piece: int, coeffs: FloatArray) -> FloatArray:
        r = np.zeros(k * width)
        r[piece * width : piece * width + n + 1] = coeffs
        return r

    spans = []
    for p, (c, theta_s) in enumerate(pieces):
        span = 1.0 - float(theta_s)
        spans.append(span)
        theta = float(theta_s) + span * tau
        speed, kappa, kappa_l = curvature(np.asarray(c, float)[:GEOMETRY_SIZE], theta)
        g_max = np.minimum.reduce([
            np.ones(m),
            limits.r_max / (np.abs(kappa) * u_d + tiny),
            np.sqrt(limits.beta * limits.r_dot_max / (np.abs(kappa_l) * u_d**2 + tiny)),
        ])  # fmt: skip
        # |dg/dtheta| bound: u |u_l| = u_d^2 g |g'| / |p'| <= u_d^2 |g'| / |p'|
        dg_max = span * np.minimum(limits.a_max * speed / u_d**2,
                                   (1 - limits.beta) * limits.r_dot_max * speed
                                   / (np.abs(kappa) * u_d**2 + tiny))  # fmt: skip
        # rows g <= g_max (1 + slack), dg <= dg_max, -dg <= dg_max over (coefficients,
        # slacks); the slack is relative, so a near-cusp counts for what it is
        rows, cols, values = _limit_rows(m)
        A_ub.append((np.r_[rows, np.arange(m)] + 3 * m * p,  # piece p's block on the diagonal
                     np.r_[cols, n + 1 + np.arange(m)] + width * p,
                     np.r_[values, -np.maximum(g_max, _G_FLOOR)]))  # fmt: skip
        cols = slice(p * width, p * width + n + 1)
        b_ub += [g_max, dg_max, dg_max]
        grids.append(g_max)
        weight = speed * span  # arc length per grid step, the time's proxy
        c_vec[cols] = -(weight @ B)
        c_vec[p * width + n + 1 : (p + 1) * width] = _SLACK_WEIGHT / m
    total = -np.sum(c_vec[c_vec < 0])  # normalise the speed term to 1
    c_vec[c_vec < 0] /= total
    B0, dB0 = _rows(np.array([0.0]))
    B1, dB1 = _rows(np.array([1.0]))
    eq_rows += [row(0, B0[0]), row(0, dB0[0])]  # the start, where the path point is
    eq_rhs += [start[0], start[1] * spans[0]]
    for p in range(k - 1):  # the joints: g and dg/dtheta shared
        eq_rows += [row(p, B1[0]) - row(p + 1, B0[0]),
                    row(p, dB1[0]) / spans[p] - row(p + 1, dB0[0]) / spans[p + 1]]
        eq_rhs += [0.0, 0.0]
    eq_rows.append(row(k - 1, dB1[0]))  # the last piece ends level: g' = 0, so the next
    eq_rhs.append(0.0)  # segment can start anywhere in [g_min, 1] (its b_1 = b_0)
    lower = np.tile(np.r_[np.full(n + 1, limits.g_min), np.zeros(m)], k)
    upper = np.tile(np.r_[np.ones(n + 1), np.full(m, np.inf)], k)
    blocks = Entries(*(np.concatenate(part) for part in zip(*A_ub, strict=True)),
                     shape=(3 * m * k, k * width))  # fmt: skip
    res = solve_lp(c_vec, blocks, np.concatenate(b_ub), np.array(eq_rows),
                   np.array(eq_rhs), lower=lower, upper=upper)  # fmt: skip
    if not res.optimal:  # infeasible only from a start outside the limits
        raise RuntimeError(f"speed profile LP failed: {res.status}")
    plans = []
    for p, g_max in enumerate(grids):
        g = np.clip(res.x[p * width : p * width + n + 1], limits.g_min, 1.0)
        excess = float(np.max((B @ g - g_max) / np.maximum(g_max, _G_FLOOR)))
        plans.append(ProfilePlan(g, excess if excess > 1e-9 else 0.0))  # below 1e-9: rounding
    return plans
