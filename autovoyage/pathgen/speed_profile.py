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
- g_min <= g <= 1,  g(0) = g(1) = 1,  g'(0) = g'(1) = 0 (u_d at both joints, C^1 across them).

The last three are linear in the Bernstein coefficients once u <= u_d is used to bound the
products (u |u_l| <= u_d |u_l|), so the program is an LP (HiGHS through scipy). The curvature
vanishes at every joint (p'' = p''' = 0 there, eq. 7.6-7.7), so u_d at the joints is always
allowed by the first two limits; a segment whose turn starts too close to its start to slow
down within a_max gets the profile that breaks the limits least, and its ``slack`` (the
largest excess of g over what the limits allow) says by how much.

:meth:`SpeedLimits.for_vessel` derives the limits from CSAD's thrust capacity with a margin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as npoly
from scipy.optimize import linprog
from scipy.special import comb

from autovoyage.errors import InputError
from autovoyage.symbolic.pathgen import GEOMETRY_SIZE, ORDER, PROFILE_DEGREE
from autovoyage.types import FloatArray

__all__ = ["ProfilePlan", "SpeedLimits", "curvature", "plan_profile"]

_SAMPLES = 120  # theta grid of the LP's constraints
_SLACK_WEIGHT = 1e3  # per unit excess of g, against the mean of g (the time's proxy)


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
    g_min: float = 0.1
    beta: float = 0.5

    def __post_init__(self) -> None:
        for name in ("u_d", "r_max", "r_dot_max", "a_max"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"SpeedLimits `{name}` must be positive and finite, got "
                                 f"{value!r}")  # fmt: skip
        for name in ("g_min", "beta"):
            value = getattr(self, name)
            if not (np.isfinite(value) and 0 < value < 1):
                raise InputError(f"SpeedLimits `{name}` must be in (0, 1), got {value!r}")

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
        from autovoyage.allocation import ThrustAllocator  # late: allocation builds C
        from autovoyage.vessel import CSADParameters

        if not (np.isfinite(margin) and 0 < margin <= 1):
            raise InputError(f"`margin` must be in (0, 1], got {margin!r}")
        if not (np.isfinite(u_d) and u_d > 0):
            raise InputError(f"`u_d` must be positive, got {u_d!r}")
        p = params if params is not None else CSADParameters()
        cap = ThrustAllocator(p.thrusters).capacity()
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
        Largest excess of g over what the limits allow on the grid (0: every limit holds, to
        1e-9).
    """

    g: FloatArray
    slack: float


def _tangents(c: FloatArray, theta: FloatArray) -> list[tuple[FloatArray, FloatArray]]:
    a, b = c[: ORDER + 1], c[ORDER + 1 : 2 * ORDER + 2]
    return [(npoly.polyval(theta, npoly.polyder(a, j)), npoly.polyval(theta, npoly.polyder(b, j)))
            for j in (1, 2, 3)]  # fmt: skip


def curvature(c: FloatArray, theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """|p_d^theta|, the curvature kappa and its arc-length derivative kappa_l along a segment.

    Parameters
    ----------
    c : ndarray, shape (29,)
        Segment coefficients (only the geometry, c[:17], is read).
    theta : ndarray
        Points of the segment, in [0, 1].

    Returns
    -------
    speed : ndarray
        |p_d^theta| [m].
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
    return comb(n, k) * theta[:, None] ** k * (1 - theta[:, None]) ** (n - k)


def plan_profile(c: FloatArray, limits: SpeedLimits, *, samples: int = _SAMPLES) -> ProfilePlan:
    """Plan the speed profile g(theta) of one segment (see the module docstring).

    Parameters
    ----------
    c : ndarray, shape (29,)
        The segment (its geometry, c[:17], is read).
    limits : SpeedLimits
        What the hull can do.
    samples : int
        Points of the theta grid the limits are imposed on.

    Returns
    -------
    ProfilePlan
        The Bernstein coefficients of g and the slack.
    """
    n = PROFILE_DEGREE
    theta = np.linspace(0.0, 1.0, samples)
    speed, kappa, kappa_l = curvature(np.asarray(c, float)[:GEOMETRY_SIZE], theta)
    u_d, tiny = limits.u_d, 1e-300
    g_max = np.minimum.reduce([
        np.ones(samples),
        limits.r_max / (np.abs(kappa) * u_d + tiny),
        np.sqrt(limits.beta * limits.r_dot_max / (np.abs(kappa_l) * u_d**2 + tiny)),
    ])  # fmt: skip
    # |g'| bound: u |u_l| = u_d^2 g |g'| / |p'| <= u_d^2 |g'| / |p'|
    dg_max = np.minimum(limits.a_max * speed / u_d**2,
                        (1 - limits.beta) * limits.r_dot_max * speed
                        / (np.abs(kappa) * u_d**2 + tiny))  # fmt: skip
    B = _bernstein_rows(theta, n)
    diff = np.zeros((n, n + 1))
    diff[np.arange(n), np.arange(n)], diff[np.arange(n), np.arange(n) + 1] = -n, n
    dB = _bernstein_rows(theta, n - 1) @ diff
    # variables: g (n + 1), slack per sample (samples)
    eye, zero = np.eye(samples), np.zeros((samples, samples))
    A_ub = np.vstack([np.hstack([B, -eye]), np.hstack([dB, zero]), np.hstack([-dB, zero])])
    b_ub = np.concatenate([g_max, dg_max, dg_max])
    A_eq = np.zeros((4, n + 1 + samples))
    for row, col in enumerate((0, 1, n - 1, n)):  # g(0) = g(1) = 1, g'(0) = g'(1) = 0
        A_eq[row, col] = 1.0
    weights = speed / np.sum(speed)
    cost = np.concatenate([-(weights @ B), np.full(samples, _SLACK_WEIGHT / samples)])
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=np.ones(4),
                  bounds=[(limits.g_min, 1.0)] * (n + 1) + [(0.0, None)] * samples,
                  method="highs")  # fmt: skip
    if res.status != 0:  # g = 1 with slack is always feasible; this is a solver failure
        raise RuntimeError(f"speed profile LP failed: {res.message}")
    g = np.clip(res.x[: n + 1], limits.g_min, 1.0)
    g[[0, 1, n - 1, n]] = 1.0
    excess = float(np.max(B @ g - g_max))
    return ProfilePlan(g, excess if excess > 1e-9 else 0.0)  # below 1e-9: rounding
