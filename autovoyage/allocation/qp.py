"""The thrust-allocation QP in the extended (Cartesian) formulation, scaled, and its solvers.

Decision variables, scaled: z = [f~ (2n); t], with f~_i = (fx_i, fy_i) / f_max the force of
azimuth i in the body frame, and t the size of the generalised force produced along the unit
direction d = tau~ / T of the demand, where T = ``|tau~|``::

    minimise    (1 + w_p) sum |f~_i|^2 - 2 w_p f~_prev' f~ - w_s t + (eps / 2) t^2
    subject to  B~ f~ - t d = 0                            (produce t along the demand)
                a_k' f~_i <= cos(pi / m)  for k = 1..m      (inscribed m-gon, each thruster)
                0 <= t <= T

The unmet fraction is sigma = 1 - t / T (0 for a zero demand).

Scaling: forces by f_max and the yaw moment by a reference length L_ref (the largest thruster
lever arm), so every entry of B~ is of order one. The demand enters only through its unit
direction d and the bound T, so every coefficient of the QP stays of order one whatever the
size of the demand (1 N or 1e12 N): the penalty on the shortfall does not fade as the demand
grows. (Weighting the unmet *fraction* instead, as before issue 20, made the last newton of
thrust worth w_s / T, and large demands starved the ship: about 6140 N / T.)

Because the force produced is t d, it always points along tau: under saturation the
allocation keeps the direction of [X, Y, N / L_ref] exactly and its size is the capacity along
that direction. The linear weight w_s makes the penalty exact: whenever tau is attainable,
t = T and tau is produced exactly (w_s - eps T exceeds lambda' d, the thrust cost of the last
bit of demand, which is of order one); and when it is not, t is the largest attainable size
(w_s exceeds the marginal thrust cost there as well).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from autovoyage.errors import InputError
from autovoyage.types import FloatArray
from autovoyage.vessel import Azimuths

if TYPE_CHECKING:  # scipy.sparse is imported where the QP is built (0.15 s to import)
    import scipy.sparse as sp

__all__ = ["AllocationWeights", "ScaledQP", "build_qp", "demand_direction", "force_map",
           "polygon_facets"]

T_BOUND_MAX = 1e20  # scaled: the bound |tau~| is capped here (no thruster set comes near it)


POLYGON_SIDES_MAX = 4096
"""Most sides of a thruster's polygon (the QP has one row per side and thruster; 1e7 hung)."""


@dataclass(frozen=True)
class AllocationWeights:
    """Weights and shape of the allocation QP.

    Parameters
    ----------
    smoothing : float
        w_p, weight of |f_i - f_i,prev|^2 relative to |f_i|^2; keeps azimuth angles and thrust
        changing smoothly from step to step.
    shortfall : float
        w_s, linear weight of the size t of the force produced along the demand (scaled
        units, per unit of f_max). The default is large enough to be exact: t < ``|tau~|``
        only where the demand is not attainable, and then t is the capacity along its
        direction. A weight of the order of the thrust cost (about 10 or less) makes the
        allocation give up part of attainable demands to save thrust.
    polygon_sides : int
        m, sides of the regular polygon inscribed in each thrust-limit circle. 128 sides keep
        at least cos(pi/128) = 99.97 % of the circle's radius in every direction, so the
        capacity in any direction is within 0.03 % of the circles' (16 sides: 1.9 %), and the
        sum of f^2 within 0.4 % of the round limits' optimum where they bind (64 sides: 1.3 %;
        ``benchmarks/bench_allocation.py``).
    """

    smoothing: float = 0.1
    shortfall: float = 1.0e3
    polygon_sides: int = 128

    def __post_init__(self) -> None:
        if not (np.isfinite(self.smoothing) and self.smoothing >= 0):
            raise InputError(f"`smoothing` must be >= 0, got {self.smoothing!r}")
        if not (np.isfinite(self.shortfall) and self.shortfall > 0):
            raise InputError(f"`shortfall` must be positive, got {self.shortfall!r}")
        if not (isinstance(self.polygon_sides, int | np.integer) and not isinstance(
                self.polygon_sides, bool) and 3 <= self.polygon_sides <= POLYGON_SIDES_MAX):
            raise InputError(
                f"`polygon_sides` must be an integer from 3 to {POLYGON_SIDES_MAX}, got "
                f"{self.polygon_sides!r}"
            )

    @property
    def polygon_radius(self) -> float:
        """Inradius of the inscribed polygon as a fraction of the thrust limit."""
        return float(np.cos(np.pi / self.polygon_sides))


def demand_direction(tau_scaled: FloatArray) -> tuple[FloatArray, float]:
    """Return the unit direction d and the size ``|tau~|`` of a scaled demand, without overflow.

    Parameters
    ----------
    tau_scaled : ndarray, shape (3,)
        tau~, finite.

    Returns
    -------
    d : ndarray, shape (3,)
        tau~ / ``|tau~|``, zero for a zero demand.
    size : float
        ``|tau~|``, capped at :data:`T_BOUND_MAX` (a demand of 1e308 N has a finite size here).
    """
    peak = float(np.max(np.abs(tau_scaled)))
    if peak == 0.0:
        return np.zeros(3), 0.0
    unit = tau_scaled / peak  # entries in [-1, 1]: the norm cannot overflow
    norm = float(np.linalg.norm(unit))
    return unit / norm, min(peak * norm, T_BOUND_MAX)


@dataclass(frozen=True)
class ScaledQP:
    """Constant data of the scaled QP: 0.5 z'Pz + q'z, l <= A z <= u (OSQP's form).

    Parameters
    ----------
    P : scipy.sparse.csc_matrix, shape (2n + 1, 2n + 1)
        Diagonal Hessian: 2 (1 + w_p) for each force component, eps = 1 for t.
    A : scipy.sparse.csc_matrix, shape (3 + n m + 1, 2n + 1)
        Rows 0-2: [B~ | -d] (the -d column is rewritten every step); then the polygon rows
        of each thruster; last row: t.
    l : ndarray, shape (3 + n m + 1,)
        Lower bounds for all thrusters in service: 0 on rows 0-2 and on t, -inf on polygons.
    u : ndarray, shape (3 + n m + 1,)
        Upper bounds likewise: 0 on rows 0-2, the polygon inradius cos(pi / m), and on t the
        size ``|tau~|`` (rewritten every step).
    B : ndarray, shape (3, 2n)
        Scaled configuration matrix of the Cartesian forces.
    scale : ndarray, shape (3,)
        [f_max, f_max, f_max L_ref] [N, N, N m]: tau~ = tau / scale.
    d_col : ndarray of int, shape (3,)
        Positions of the -d column's three entries in ``A.data`` (for ``Ax_idx`` updates).
    n_poly : int
        m, polygon rows per thruster.
    """

    P: sp.csc_matrix
    A: sp.csc_matrix
    l: FloatArray
    u: FloatArray
    B: FloatArray
    scale: FloatArray
    d_col: np.ndarray
    n_poly: int

    @property
    def n_thrusters(self) -> int:
        """Number of thrusters n."""
        return self.B.shape[1] // 2

    @property
    def facets(self) -> FloatArray:
        """Outward unit normals of the polygon, shape (m, 2), the same for every thruster."""
        return self.A[3 : 3 + self.n_poly, :2].toarray()

    def bounds(
        self, in_service: np.ndarray, size: float = 0.0
    ) -> tuple[FloatArray, FloatArray]:
        """Return the bounds of one step.

        Parameters
        ----------
        in_service : ndarray of bool, shape (n,)
            Which thrusters may produce force; the polygon of each other one shrinks to the
            origin.
        size : float, optional
            ``|tau~|``, the upper bound of t.

        Returns
        -------
        l : ndarray, shape (3 + n m + 1,)
            The constant lower bounds ``self.l`` themselves (not a copy).
        u : ndarray, shape (3 + n m + 1,)
            A copy of ``self.u`` with those polygons at 0 and the bound of t set.
        """
        u = self.u.copy()
        for i in np.flatnonzero(~np.asarray(in_service, dtype=bool)):
            u[3 + i * self.n_poly : 3 + (i + 1) * self.n_poly] = 0.0
        u[-1] = size
        return self.l, u

    def linear_cost(self, f_prev_scaled: FloatArray, weights: AllocationWeights) -> FloatArray:
        """Return the linear cost q = [-2 w_p f~_prev; -w_s].

        Parameters
        ----------
        f_prev_scaled : ndarray, shape (2n,)
            f~_prev: the Cartesian forces of the previous step over f_max, body frame.
        weights : AllocationWeights
            Source of w_p (``smoothing``) and w_s (``shortfall``).

        Returns
        -------
        ndarray, shape (2n + 1,)
            q, the force components' entries first and t's last.
        """
        return np.append(-2.0 * weights.smoothing * f_prev_scaled, -weights.shortfall)


def force_map(thrusters: Azimuths) -> tuple[FloatArray, FloatArray]:
    """The scaled configuration matrix of the Cartesian forces, and the scales.

    Parameters
    ----------
    thrusters : Azimuths
        Positions in the body frame [m] and the thrust limit f_max [N].

    Returns
    -------
    B : ndarray, shape (3, 2n)
        Force columns fx_i -> [1, 0, -ly_i / L_ref], fy_i -> [0, 1, lx_i / L_ref].
    scale : ndarray, shape (3,)
        [f_max, f_max, f_max L_ref] [N, N, N m], L_ref the largest lever arm.
    """
    n = thrusters.count
    lx, ly = thrusters.positions[:, 0], thrusters.positions[:, 1]
    l_ref = float(np.max(np.hypot(lx, ly)))
    scale = np.array([thrusters.thrust_max, thrusters.thrust_max, thrusters.thrust_max * l_ref])
    # Force columns: fx_i -> [1, 0, -ly_i], fy_i -> [0, 1, lx_i] (tau = sum of T(alpha) f).
    B = np.zeros((3, 2 * n))
    B[0, 0::2], B[1, 1::2] = 1.0, 1.0
    B[2, 0::2], B[2, 1::2] = -ly / l_ref, lx / l_ref
    return B, scale


def polygon_facets(m: int) -> FloatArray:
    """Outward unit normals of a thruster's m-gon, shape (m, 2): a_k = (cos, sin)(2 pi k / m).

    Parameters
    ----------
    m : int
        Sides.

    Returns
    -------
    ndarray, shape (m, 2)
    """
    angles = 2.0 * np.pi * np.arange(m) / m
    return np.column_stack([np.cos(angles), np.sin(angles)])


def build_qp(thrusters: Azimuths, weights: AllocationWeights) -> ScaledQP:
    """Assemble the constant part of the scaled allocation QP for ``thrusters``.

    Parameters
    ----------
    thrusters : Azimuths
        Positions in the body frame [m] and the thrust limit f_max [N] that scales the forces.
    weights : AllocationWeights
        w_p enters P, m the polygon rows; w_s only enters :meth:`ScaledQP.linear_cost`.

    Returns
    -------
    ScaledQP
        P, A, l and u with every thruster in service, the -d column of A zero.
    """
    import scipy.sparse as sp

    n, m = thrusters.count, weights.polygon_sides
    B, scale = force_map(thrusters)
    poly = sp.block_diag([polygon_facets(m)] * n)
    d_col = np.ones((3, 1))  # placeholder values; the structure must hold all three entries
    A = sp.bmat(
        [[sp.csc_matrix(B), sp.csc_matrix(d_col)],
         [poly, None],
         [None, sp.csc_matrix(np.ones((1, 1)))]],
        format="csc",
    )  # fmt: skip
    A.sort_indices()
    last = A.indptr[2 * n]
    d_idx = np.arange(last, last + 3)
    if not np.array_equal(A.indices[d_idx], [0, 1, 2]):  # pragma: no cover - layout guard
        raise RuntimeError("unexpected sparsity layout of the allocation constraint matrix")
    A.data[d_idx] = 0.0
    r = weights.polygon_radius
    l = np.r_[np.zeros(3), np.full(n * m, -np.inf), 0.0]
    u = np.r_[np.zeros(3), np.full(n * m, r), 0.0]
    p_diag = np.r_[np.full(2 * n, 2.0 * (1.0 + weights.smoothing)), 1.0]
    P = sp.diags(p_diag, format="csc")
    return ScaledQP(P, A, l, u, B, scale, d_idx, m)
