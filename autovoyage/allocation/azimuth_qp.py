"""Thrust allocation for CSAD's six azimuths: :class:`ThrustAllocator`.

Each call solves the scaled QP of :mod:`autovoyage.allocation.qp`, checks the result against
the thrust limits, falls back to a safe projection if the solver failed, converts the force
vectors to thrust and azimuth angle, and applies the azimuth-rate limit. The safe projection
has one definition, :func:`autovoyage.symbolic.allocation.safe_projection`: the generated
allocation's tier 2, and what the allocator evaluates (with CasADi) when a solver fails.

Azimuth-rate limit (a documented rule, applied after the QP when ``dt`` is given): an azimuth
whose QP angle lies more than ``azimuth_rate_max * dt`` from its previous angle turns by that
much towards it, and its thrust becomes the projection of the QP force on the new direction,
clipped to [0, f_max]. The QP's smoothing term keeps the rule rarely active; the force
actually produced is reported in ``Allocation.tau``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from autovoyage.allocation.capacity import axis_extremes
from autovoyage.allocation.qp import AllocationWeights, ScaledQP, build_qp, demand_direction
from autovoyage.allocation.solvers import PROJECTED, GeneratedSolver, StepData, make_solver
from autovoyage.errors import InfeasibleAllocationError, InputError
# A module, not names: autovoyage.symbolic.allocation imports this package's qp and solvers,
# so whichever side is imported first, the other may still be initialising here.
from autovoyage.symbolic import allocation as symbolic_allocation
from autovoyage.types import FloatArray
from autovoyage.vessel import Azimuths

__all__ = ["Allocation", "AllocationStats", "Capacity", "ThrustAllocator"]

_LIMIT_TOL = 1e-6  # scaled: a solver result past the limit by more than this is rejected
_RESIDUAL_TOL = 1e-6  # scaled: |B f - t d| above this (off the demand's direction): rejected


def _is_csad(thrusters: Azimuths) -> bool:
    d = Azimuths()
    return (
        np.array_equal(thrusters.positions, d.positions)
        and thrusters.thrust_max == d.thrust_max
        and thrusters.azimuth_rate_max == d.azimuth_rate_max
    )


@dataclass(frozen=True)
class Allocation:
    """Result of one allocation.

    Parameters
    ----------
    thrust : ndarray, shape (n,)
        Force of each azimuth [N], 0 <= thrust <= thrust_max.
    angle : ndarray, shape (n,)
        Azimuth angle of each thruster [rad], from body x towards starboard, in (-pi, pi].
    tau : ndarray, shape (3,)
        Generalised force actually produced, [X, Y, N] in the body frame [N, N, N m].
    demand : ndarray, shape (3,)
        The commanded generalised force, as given to :meth:`ThrustAllocator.allocate`.
    unmet : float
        Fraction sigma of the demand the QP left unmet, in [0, 1] (0 when attainable).
    saturated : bool
        True when the demand was not attainable (sigma > 1e-9).
    rate_limited : bool
        True when at least one azimuth was held back by its rate limit.
    status : str
        Solver status ("solved", or the solver's failure status).
    fallback : bool
        True when the solver failed and the safe projection was used instead (the generated
        solver's own, or the allocator's).
    """

    thrust: FloatArray
    angle: FloatArray
    tau: FloatArray
    demand: FloatArray
    unmet: float
    saturated: bool
    rate_limited: bool
    status: str
    fallback: bool


@dataclass
class AllocationStats:
    """Counters over the life of an allocator.

    Parameters
    ----------
    solves : int
        Calls of :meth:`ThrustAllocator.allocate`.
    saturated : int
        Of those, the calls whose :class:`Allocation` was saturated.
    rate_limited : int
        Calls in which the rate limit held back at least one azimuth.
    fallbacks : int
        Calls answered by the safe projection (the generated solver's or the allocator's).
    max_limit_excess : float
        Largest overshoot of a thrust limit by a solver's result, before clipping [N].
    statuses : dict of str to int
        Calls per solver status.
    """

    solves: int = 0
    saturated: int = 0
    rate_limited: int = 0
    fallbacks: int = 0
    max_limit_excess: float = 0.0
    statuses: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class Capacity:
    """Largest pure surge force, sway force and yaw moment the thrusters in service can give.

    Parameters
    ----------
    X_max : float
        Surge force [N], the smaller of the ahead and astern extremes with Y = N = 0.
    Y_max : float
        Sway force [N], the smaller of the port and starboard extremes with X = N = 0.
    N_max : float
        Yaw moment [N m], likewise the smaller of the two turning senses with X = Y = 0.
    fraction : ndarray, shape (3,)
        X_max, Y_max and N_max relative to those of the full set (every thruster in service).
    """

    X_max: float
    Y_max: float
    N_max: float
    fraction: FloatArray


class ThrustAllocator:
    """Allocate a generalised force to azimuth thrusters with a QP.

    Parameters
    ----------
    thrusters : Azimuths, optional
        Thruster geometry and limits; CSAD's six azimuths by default.
    weights : AllocationWeights, optional
        QP weights and polygon sides.
    solver : str, optional
        "c": the generated allocation ``allocation_step`` (closed form where optimal, else
        DAQP on windows of facets, then the azimuth rule, in one C call), CSAD's default
        thrusters and weights only; "osqp": the closed form where optimal, else OSQP's own
        API, set up once and updated; "daqp" or "quadprog": through qpsolvers. Default: "c"
        where it applies (exact, and the fastest in ``benchmarks/bench_allocation.py``),
        else "osqp".
    dt : float, optional
        Time between calls (s). When given, the azimuth-rate limit is applied; when None
        each call is a static allocation.
    initial_angle : ndarray, shape (n,), optional
        Azimuth angles before the first call (rad); zero (all ahead) by default.

    Examples
    --------
    >>> alloc = ThrustAllocator()
    >>> a = alloc.allocate([3.0, 0.0, 0.0])
    >>> a.tau.round(9).tolist(), a.saturated
    ([3.0, 0.0, 0.0], False)
    >>> bool(alloc.allocate([100.0, 0.0, 0.0]).thrust.max() <= 1.5)  # saturates within limits
    True
    """

    def __init__(
        self, thrusters: Azimuths | None = None, *, weights: AllocationWeights | None = None,
        solver: str | None = None, dt: float | None = None,
        initial_angle: FloatArray | None = None,
    ) -> None:  # fmt: skip
        self.thrusters = Azimuths() if thrusters is None else thrusters
        self.weights = AllocationWeights() if weights is None else weights
        for name, value, cls in (("thrusters", self.thrusters, Azimuths),
                                 ("weights", self.weights, AllocationWeights)):  # fmt: skip
            if not isinstance(value, cls):
                raise InputError(f"`{name}` must be {cls.__name__}, got {type(value).__name__}")
        if dt is not None and not (np.isfinite(dt) and dt > 0):
            raise InputError(f"`dt` must be positive or None, got {dt!r}")
        self.dt = dt
        n = self.thrusters.count
        self.qp: ScaledQP = build_qp(self.thrusters, self.weights)
        self.in_service = np.ones(n, dtype=bool)
        angle0 = np.zeros(n) if initial_angle is None else np.asarray(initial_angle, float)
        if angle0.shape != (n,) or not np.all(np.isfinite(angle0)):
            raise InputError(f"`initial_angle` must be {n} finite angles, got {angle0!r}")
        self._angle = angle0.copy()
        self._f_prev = np.zeros(2 * n)  # scaled Cartesian forces applied at the last call
        generated_applies = _is_csad(self.thrusters) and self.weights == AllocationWeights()
        if solver is None:
            solver = "c" if generated_applies else "osqp"
        if solver == "c" and not generated_applies:
            raise InputError(
                "solver `c` is the generated allocation for CSAD's default thrusters and "
                "weights; use solver='osqp' for others, or regenerate `allocation_qp`"
            )
        tier0 = (symbolic_allocation.closed_form(self.thrusters, self.weights)
                 if solver == "osqp" else None)  # fmt: skip
        self.solver = make_solver(solver, self.qp, tier0)
        self.stats = AllocationStats()
        self._intact = self.capacity()
        # One implementation of the azimuth-rate rule: the symbolic one (inside
        # ``allocation_step`` for solver "c"; the generated C for CSAD's other solvers,
        # CasADi's own evaluation for other geometries).
        self._azimuths: object | None = None
        if solver != "c":
            from autovoyage.codegen import load_generated

            self._azimuths = (load_generated("allocation_azimuths") if generated_applies
                              else symbolic_allocation.azimuth_command(self.thrusters))  # fmt: skip
        self._projection: ca.Function | None = None  # the safe projection, built when needed

    # -- thruster failures ---------------------------------------------------------------
    def fail(self, index: int) -> Capacity:
        """Take thruster ``index`` out of service; return the remaining capacity.

        Parameters
        ----------
        index : int
            The thruster, 0-based.

        Returns
        -------
        Capacity
            What the thrusters still in service can give (N, N, N m).

        Raises
        ------
        InputError
            ``index`` is not a thruster.
        InfeasibleAllocationError
            It was the last thruster in service: no force can be allocated any more. It is
            out of service all the same (each allocation then gives zero thrust, unmet 1)
            until :meth:`restore` returns one.
        """
        self._check_index(index)
        self.in_service[index] = False
        if not self.in_service.any():
            raise InfeasibleAllocationError(
                f"thruster {index} was the last in service: no thruster is left to produce "
                "any force; restore() one to allocate again"
            )
        return self.capacity()

    def restore(self, index: int) -> Capacity:
        """Return thruster ``index`` to service; return the capacity.

        Parameters
        ----------
        index : int
            The thruster to bring back, 0-based as in :meth:`fail`.

        Returns
        -------
        Capacity
            The capacity with ``index`` in service again (all of it once every thruster is).

        Raises
        ------
        InputError
            ``index`` is not a thruster (0 to n - 1).
        """
        self._check_index(index)
        self.in_service[index] = True
        return self.capacity()

    def _check_index(self, index: int) -> None:
        if not (isinstance(index, int | np.integer) and 0 <= index < self.thrusters.count):
            raise InputError(
                f"thruster `index` must be in 0..{self.thrusters.count - 1}, got {index!r}"
            )

    def capacity(self) -> Capacity:
        """Return the largest pure X, Y and N attainable with the thrusters in service.

        One LP each (HiGHS) over the thrust polygons, with the two other components zero.

        Returns
        -------
        Capacity
            The extremes [N, N, N m] and their fractions of the full set's.
        """
        intact = getattr(self, "_intact", None)
        if intact is not None and self.in_service.all():  # measured when it was built
            return dataclasses.replace(intact, fraction=intact.fraction.copy())  # a copy
        extremes = axis_extremes(self.thrusters, self.weights, self.in_service)
        ref = np.array(extremes) if intact is None else np.array(
            [intact.X_max, intact.Y_max, intact.N_max]
        )  # fmt: skip
        fraction = np.divide(extremes, ref, out=np.zeros(3), where=ref > 0)
        return Capacity(*extremes, fraction=fraction)

    # -- allocation ----------------------------------------------------------------------
    def allocate(self, tau: FloatArray) -> Allocation:
        """Allocate the generalised force ``tau``.

        Parameters
        ----------
        tau : ndarray, shape (3,)
            Commanded [X (N), Y (N), N (N m)] in the body frame.

        Returns
        -------
        Allocation
        """
        try:
            demand = np.asarray(tau, dtype=float).reshape(-1)
        except (TypeError, ValueError):  # strings, complex numbers, dicts, ragged lists
            demand = np.full(1, np.nan)
        if demand.shape != (3,) or not np.all(np.isfinite(demand)):
            raise InputError(f"`tau` must be 3 finite numbers [X, Y, N], got {tau!r}")
        if isinstance(self.solver, GeneratedSolver):
            return self._allocate_generated(demand)
        qp, w = self.qp, self.weights
        tau_s = demand / qp.scale
        d, size = demand_direction(tau_s)
        l, u = qp.bounds(self.in_service, size)
        step = StepData(
            tau_s, d, size, self._f_prev, self.in_service.copy(),
            qp.linear_cost(self._f_prev, w), l, u,
        )  # fmt: skip
        z, status = self.solver.solve(step)
        f, sigma, rejected = self._check(z, d, size)
        if rejected:
            f, sigma = self._safe_projection(demand)
        fallback = rejected
        thrust, angle, rate_limited = self._to_azimuths(f)
        self._angle = angle
        self._f_prev = np.ravel(np.column_stack([np.cos(angle), np.sin(angle)]) * thrust[:, None])
        self._f_prev /= self.thrusters.thrust_max
        produced = self.thrusters.configuration(angle) @ thrust
        saturated = bool(sigma > 1e-9)
        self._count(status, saturated, rate_limited, fallback)
        return Allocation(
            thrust, angle, produced, demand, float(sigma), saturated, rate_limited, status,
            fallback,
        )  # fmt: skip

    def _allocate_generated(self, demand: FloatArray) -> Allocation:
        """The whole allocation in one generated call (``allocation_step``)."""
        f_max = self.thrusters.thrust_max
        thrust, angle, produced, f_applied, sigma, tier, held = self.solver.step(
            demand, self._f_prev * f_max, self._angle, self.in_service,
            -1.0 if self.dt is None else self.dt,
        )  # fmt: skip
        self._angle, self._f_prev = angle, f_applied / f_max
        k = int(tier[0])
        self.stats.max_limit_excess = max(self.stats.max_limit_excess, float(thrust.max()) - f_max)
        saturated, rate_limited, fallback = bool(sigma[0] > 1e-9), bool(held[0] > 0.5), k == 2
        status = ("closed form", "solved", PROJECTED)[k]
        self._count(status, saturated, rate_limited, fallback)
        return Allocation(
            thrust, angle, produced, demand, float(sigma[0]), saturated, rate_limited, status,
            fallback,
        )  # fmt: skip

    def _check(
        self, z: FloatArray | None, d: FloatArray, size: float
    ) -> tuple[FloatArray, float, bool]:
        """Accept a solver result only if finite, along the demand and within the limits.

        Returns the forces (scaled, clipped radially to the limits by the solver's tolerance),
        the unmet fraction sigma = 1 - t / ``|tau~|`` with t = d' B f the size produced along the
        demand (from the forces themselves, whatever the solver reports as t), and whether the
        result was rejected.
        """
        n = self.thrusters.count
        if z is None or not np.all(np.isfinite(z)):
            return np.zeros(2 * n), 1.0, True
        f = np.asarray(z[: 2 * n], dtype=float).copy()
        norms = np.hypot(f[0::2], f[1::2])
        excess = max(
            float(np.max(norms)) - 1.0, float(np.max(norms[~self.in_service], initial=0.0))
        )
        self.stats.max_limit_excess = max(
            self.stats.max_limit_excess, excess * self.thrusters.thrust_max
        )
        produced = self.qp.B @ f
        t = float(d @ produced)
        off_direction = float(np.max(np.abs(produced - t * d)))
        if excess > _LIMIT_TOL or off_direction > _RESIDUAL_TOL or t > size + _RESIDUAL_TOL:
            return f, 1.0, True
        # Clip the solver's tolerance-sized overshoot so the result never exceeds a limit.
        shrink = np.minimum(1.0, 1.0 / np.maximum(norms, 1e-300))
        shrink[~self.in_service] = 0.0
        f[0::2] *= shrink
        f[1::2] *= shrink
        sigma = 0.0 if size == 0.0 else 1.0 - min(max(t, 0.0), size) / size
        return f, sigma, False

    def _safe_projection(self, demand: FloatArray) -> tuple[FloatArray, float]:
        """Scaled forces and unmet fraction of the safe projection of ``demand`` (N, N, N m).

        Least-norm forces of the thrusters in service, scaled down uniformly into the
        polygons: :func:`~autovoyage.symbolic.allocation.safe_projection`, built once (on the
        first fallback) and evaluated by CasADi.
        """
        if self._projection is None:
            self._projection = symbolic_allocation.safe_projection(self.thrusters, self.weights)
        f, sigma = self._projection(demand, self.in_service.astype(float))
        return np.asarray(f, dtype=float).ravel() / self.thrusters.thrust_max, float(sigma)

    def _to_azimuths(self, f: FloatArray) -> tuple[FloatArray, FloatArray, bool]:
        """Thrust, angle and rate-limit flag by the rule of ``allocation_azimuths``."""
        thrust, angle, _, held = (
            np.asarray(o, dtype=float).ravel()
            for o in self._azimuths(
                f * self.thrusters.thrust_max, self._angle, self.in_service.astype(float),
                -1.0 if self.dt is None else self.dt,
            )
        )  # fmt: skip
        return thrust, angle, bool(held[0] > 0.5)

    def _count(self, status: str, saturated: bool, rate_limited: bool, fallback: bool) -> None:
        s = self.stats
        s.solves += 1
        s.saturated += saturated
        s.rate_limited += rate_limited
        s.fallbacks += fallback
        s.statuses[status] = s.statuses.get(status, 0) + 1
