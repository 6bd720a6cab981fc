"""The bio-inspired neural network: the shunting equation 6.1 as an explicit ODE on a grid.

    dx_i/dt = -A x_i + (B - x_i) ([I_i]^+ + sum_j w_ij [x_j]^+) - (D + x_i) [I_i]^-    (6.1)

with I_i = E at the target, -E at obstacles, 0 elsewhere (6.2), and w_ij = mu / d_ij for the
8 neighbours within r0 (6.3-6.4). A diagonal neighbour that lies past the corner of an obstacle
cell is disconnected, so activity flows only along moves the vessel may make (the neighbours,
weights and corner rule are those of :mod:`autovoyage.planning.binn.neighbours`, which the
next-neuron choice uses too).

Representation. Positive activity falls by a factor of several per cell away from the target,
so it leaves float64's range a few hundred cells out and the gradient would vanish. Free cells
(I_i >= 0, hence x_i >= 0) therefore carry z_i = log x_i. With a step no larger than the
positivity bound dt <= 1 / (A + E + B sum w), explicit Euler reads

    x_i+ = a_i x_i + b_i,  a_i = 1 - dt (A + P_i) >= 0,  b_i = dt B P_i,
    P_i = [I_i]^+ + sum_j w_ij x_j

and in logs z_i+ = logaddexp(z_i + log a_i, log b_i), log P_i a log-sum-exp over neighbours:
the same Euler scheme, with no cancellation and no underflow. Obstacle cells (x_i <= 0, no
positive output) keep their activity linearly. The explicit-Euler stability bound is twice the
positivity bound; both are checked.

Two backends run this one scheme: ``backend="c"`` (default) the fused C kernel of
:mod:`autovoyage.planning.binn.kernel` (one logarithm per cell and step instead of about
eleven transcendental functions), ``backend="numpy"`` the whole-array numpy step below, the
reference it is tested against (to 1e-12).

A landscape that has settled under unchanged inputs stays settled: :meth:`ShuntingNetwork.settle`
then takes no steps until :meth:`ShuntingNetwork.set_inputs` changes a mask or
:meth:`ShuntingNetwork.shift` moves the grid, so a warm decision in a static scene costs only
the next-neuron choice.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from autovoyage.errors import InputError
from autovoyage.planning.binn.kernel import KernelBuffers, kernel_step
from autovoyage.planning.binn.neighbours import DIRECTIONS, corner_cut, log_weights, open_neighbours
from autovoyage.types import FloatArray

__all__ = ["BINNParameters", "ShuntingNetwork"]

_FLOOR = -60.0  # exp(-60) ~ 1e-26: a term that much smaller than the largest is dropped


def _exp_small(t: FloatArray) -> FloatArray:
    """exp(t) for t <= 0, with arguments below -60 flushed to exactly 0.

    numpy's exp is an order of magnitude slower on arguments that underflow; the terms
    flushed are below 1e-26 of the sum they enter.
    """
    out = np.exp(np.maximum(t, _FLOOR))
    out[t < _FLOOR] = 0.0
    return out


def _logaddexp(x: FloatArray, y: FloatArray) -> FloatArray:
    """log(e^x + e^y), with -inf for empty and the same flush as :func:`_exp_small`."""
    hi, lo = np.maximum(x, y), np.minimum(x, y)
    finite = hi > -np.inf
    gap = np.where(finite, lo - np.where(finite, hi, 0.0), -np.inf)
    return np.where(finite, hi + np.log1p(_exp_small(gap)), -np.inf)


@dataclass(frozen=True)
class BINNParameters:
    """Parameters of the network, Table 6.1 by default.

    Activity x is dimensionless, time in seconds.

    Parameters
    ----------
    A : float, optional
        Passive decay rate [1/s].
    B : float, optional
        Upper bound of activity.
    D : float, optional
        The lower bound is -D. Table 6.1 prints D = -1, but in eq. 6.1 the activity is
        bounded below by -D, so D = 1.
    E : float, optional
        External input magnitude [1/s], E >> B.
    mu : float, optional
        Weight constant of eq. 6.4 [m/s]: w_ij = mu / d_ij.
    lam : float, optional
        Heading weight lambda of eq. 6.6, in [0, 1].
    r0 : float or None, optional
        Neighbour radius [m]; None: just past the cell diagonal (the 8 neighbours).
    dt : float or None, optional
        Euler step [s]; None: the positivity bound.

    Raises
    ------
    InputError
        A, B, D, E or mu not finite and positive, or lam outside [0, 1].
    """

    A: float = 50.0
    B: float = 1.0
    D: float = 1.0  # not Table 6.1's -1: the lower bound is -D (see above)
    E: float = 70.0
    mu: float = 1.0
    lam: float = 0.1
    r0: float | None = None
    dt: float | None = None

    def __post_init__(self) -> None:
        for name in ("A", "B", "D", "E", "mu"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InputError(f"BINN parameter `{name}` must be positive, got {value!r}")
        if not 0.0 <= self.lam <= 1.0:
            raise InputError(f"heading weight `lam` must be in [0, 1], got {self.lam!r}")


class ShuntingNetwork:
    """Eq. 6.1 on an (n_across, n_along) grid of cells ``cell = (along, across)`` metres.

    Parameters
    ----------
    shape : (int, int)
        Grid size (n_across, n_along).
    cell : (float, float)
        Cell size (along, across) [m]: sets d_ij.
    params : BINNParameters, optional
        Network constants; None: Table 6.1's.
    backend : {"c", "numpy"}, optional
        The fused C kernel (default), or the numpy step it is tested against.

    Raises
    ------
    InputError
        A step ``params.dt`` that is not positive or is above the positivity bound, or an
        unknown ``backend``.
    """

    def __init__(self, shape: tuple[int, int], cell: tuple[float, float],
                 params: BINNParameters | None = None, *, backend: str = "c") -> None:  # fmt: skip
        if backend not in ("c", "numpy"):
            raise InputError(f"BINN `backend` must be \"c\" or \"numpy\", got {backend!r}")
        self.backend = backend
        self.params = p = params or BINNParameters()
        self._log_w = log_weights(cell, p.mu, p.r0)
        w_sum = float(np.sum(np.exp(self._log_w)))
        self.dt_stability = 2.0 / (p.A + p.E + p.B * w_sum)
        self.dt_positivity = 0.5 * self.dt_stability
        dt = self.dt_positivity if p.dt is None else float(p.dt)
        if not dt > 0:
            raise InputError(f"`dt` must be positive, got {dt!r}")
        if dt > self.dt_stability:
            raise InputError(
                f"`dt` = {dt:g} s is above the explicit-Euler stability bound "
                f"2 / (A + E + B sum w) = {self.dt_stability:.4g} s; use dt <= "
                f"{self.dt_positivity:.4g} s"
            )
        if dt > self.dt_positivity * (1 + 1e-12):
            raise InputError(
                f"`dt` = {dt:g} s is above the positivity bound 1 / (A + E + B sum w) = "
                f"{self.dt_positivity:.4g} s that the log-activity form needs "
                f"(Euler itself is stable up to {self.dt_stability:.4g} s)"
            )
        self.dt = dt
        self.shape = tuple(shape)
        self.z = np.full(self.shape, -np.inf)  # log of positive activity (free cells)
        self.x_obstacle = np.zeros(self.shape)  # activity of obstacle cells (<= 0)
        self.obstacle = np.zeros(self.shape, dtype=bool)
        self.target = np.zeros(self.shape, dtype=bool)
        if backend == "numpy":  # the reference's work arrays (72 bytes a cell)
            self._pad = np.full((self.shape[0] + 2, self.shape[1] + 2), -np.inf)
            self._buf = np.empty((len(DIRECTIONS), *self.shape))
            self._top = np.empty(self.shape)
        self._log_target = np.full(self.shape, -np.inf)
        self._corner_cut: dict[int, np.ndarray] = {}
        self._diag_block: dict[int, FloatArray] = {}
        self._log_dtb = float(np.log(dt * p.B))
        self._kind = np.zeros(self.shape, dtype=np.uint8)  # 0 free, 1 obstacle, 2 target
        self._open = np.zeros(self.shape, dtype=np.uint8)  # bit k: direction k connected
        self._kernel_params = np.array([p.A, p.B, p.D, p.E, dt])
        self._kernel_log_w = np.array(self._log_w, dtype=float)
        self._buffers = KernelBuffers(self.shape) if backend == "c" else None
        self.steps = 0
        self.settled = False  # True once settle() converged; inputs changed since: False
        self.set_inputs(self.target, self.obstacle)

    def set_inputs(self, target: np.ndarray, obstacle: np.ndarray) -> None:
        """Set the external inputs (eq. 6.2) from boolean masks.

        A cell that turns into an obstacle loses its positive activity; one that is freed
        starts from zero.

        Parameters
        ----------
        target : array_like of bool, shape (n_across, n_along)
            Target neurons, input +E (an obstacle cell is never one).
        obstacle : array_like of bool, shape (n_across, n_along)
            Obstacle neurons, input -E.
        """
        target, obstacle = np.asarray(target, bool), np.asarray(obstacle, bool)
        target = target & ~obstacle
        if (self.settled and np.array_equal(obstacle, self.obstacle)
                and np.array_equal(target, self.target)):  # fmt: skip
            return  # nothing changed: a settled landscape stays settled
        self.settled = False
        freed = self.obstacle & ~obstacle
        self.x_obstacle[freed] = 0.0
        self.z[obstacle] = -np.inf
        self.obstacle, self.target = obstacle.copy(), target & ~obstacle
        self._log_target = np.where(self.target, np.log(self.params.E), -np.inf)
        # A diagonal neighbour whose step would pass an obstacle cell's corner is no
        # neighbour: activity then flows only where the vessel may move (no corner cutting).
        self._corner_cut = corner_cut(obstacle)
        self._diag_block = {k: np.where(c, -np.inf, 0.0) for k, c in self._corner_cut.items()}
        self._kind = np.where(obstacle, 1, np.where(self.target, 2, 0)).astype(np.uint8)
        self._open = self._open_mask()

    def _open_mask(self) -> np.ndarray:
        """Bit k of each cell: direction k is a neighbour (in the grid, weighted, no cut)."""
        n, m = self.shape
        out = np.zeros(self.shape, dtype=np.uint8)
        for k, ((di, dj), lw) in enumerate(zip(DIRECTIONS, self._log_w, strict=True)):
            if lw == -np.inf:
                continue
            ok = np.zeros(self.shape, dtype=bool)
            ok[max(-di, 0) : n - max(di, 0), max(-dj, 0) : m - max(dj, 0)] = True
            if k in self._corner_cut:
                ok &= ~self._corner_cut[k]
            out |= (ok.astype(np.uint8) << k).astype(np.uint8)
        return out

    def shift(self, columns: int, target: np.ndarray, obstacle: np.ndarray) -> None:
        """Move the grid ``columns`` cells along (a moving window), keeping the landscape.

        Column j takes the activity of column j + ``columns``; the new columns at the far
        end start without activity. The shifted landscape is the warm start of the next
        settle (its gradient already points along the leg).

        Parameters
        ----------
        columns : int
            Cells moved along the leg, 0 < columns < n_along.
        target, obstacle : array_like of bool, shape (n_across, n_along)
            The inputs of the moved grid (eq. 6.2), as :meth:`set_inputs`.

        Raises
        ------
        InputError
            ``columns`` not in (0, n_along).
        """
        c = int(columns)
        if not 0 < c < self.shape[1]:
            raise InputError(f"`columns` must be in (0, {self.shape[1]}), got {columns!r}")
        z, xo = np.full(self.shape, -np.inf), np.zeros(self.shape)
        z[:, :-c], xo[:, :-c] = self.z[:, c:], self.x_obstacle[:, c:]
        ob = np.zeros(self.shape, dtype=bool)
        ob[:, :-c] = self.obstacle[:, c:]
        self.z, self.x_obstacle, self.obstacle = z, xo, ob
        self.settled = False
        self.set_inputs(target, obstacle)

    def neighbours(self, cell: tuple[int, int]) -> list[tuple[int, int]]:
        """Return the neighbours of ``cell`` it is connected to: the vessel's moves from it.

        Activity reaches ``cell`` from these cells only (those with a nonzero weight within
        ``r0``; by default all 8 neighbours have one).

        Parameters
        ----------
        cell : (int, int)
            The cell [i across, j along].

        Returns
        -------
        list of (int, int)
            Its neighbours inside the grid that are no obstacle cells and whose step from
            ``cell`` passes no obstacle corner, in the order of
            :data:`autovoyage.planning.binn.neighbours.DIRECTIONS`.
        """
        return open_neighbours(self.obstacle, self._corner_cut, cell)

    def _log_neighbour_sum(self) -> FloatArray:
        """Return log sum_j w_ij [x_j]^+ for every cell (-inf where no neighbour is active).

        A log-sum-exp over the 8 shifted copies of the padded grid, in preallocated buffers.
        """
        n, m = self.shape
        pad, buf, top = self._pad, self._buf, self._top
        np.copyto(pad[1:-1, 1:-1], self.z)
        pad[1:-1, 1:-1][self.obstacle] = -np.inf
        for k, ((di, dj), lw) in enumerate(zip(DIRECTIONS, self._log_w, strict=True)):
            np.add(pad[1 + di : 1 + di + n, 1 + dj : 1 + dj + m], lw, out=buf[k])
            if k in self._diag_block:
                buf[k] += self._diag_block[k]
        np.max(buf, axis=0, out=top)
        active = top > -np.inf
        shift = np.where(active, top, 0.0)
        np.subtract(buf, shift, out=buf)
        np.maximum(buf, _FLOOR, out=buf)  # flushed terms are < 1e-26 of the largest
        np.exp(buf, out=buf)
        total = buf.sum(axis=0)
        with np.errstate(divide="ignore"):
            return np.where(active, shift + np.log(total), -np.inf)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` explicit Euler steps of eq. 6.1.

        Parameters
        ----------
        n : int, optional
            Number of steps, each of ``dt`` seconds.
        """
        if n <= 0:
            return
        self.settled = False
        if self.backend == "c":
            self.z = np.ascontiguousarray(self.z, dtype=float)
            self.x_obstacle = np.ascontiguousarray(self.x_obstacle, dtype=float)
            kernel_step(self.z, self.x_obstacle, self._kind, self._open, self._kernel_log_w,
                        self._kernel_params, n, self._buffers)  # fmt: skip
            self.steps += n
            return
        p, dt = self.params, self.dt
        targets = np.flatnonzero(self.target)
        obstacles = np.flatnonzero(self.obstacle)
        log_e = np.log(p.E)
        for _ in range(n):
            log_s = self._log_neighbour_sum()
            s = _exp_small(log_s)  # linear sum: only where it is not negligible beside A
            # log P_i = log(sum w x_j + [I]^+): the input E enters only at the target cells
            log_excite = log_s
            lt = log_excite.reshape(-1)
            lt[targets] = np.logaddexp(lt[targets], log_e)
            a = 1.0 - dt * (p.A + s)
            a.reshape(-1)[targets] -= dt * p.E
            with np.errstate(divide="ignore"):
                z_new = _logaddexp(self.z + np.log(np.maximum(a, 0.0)), self._log_dtb + log_excite)
            z_new.reshape(-1)[obstacles] = -np.inf
            # obstacle cells (few): their activity, linearly
            xo = self.x_obstacle.reshape(-1)
            xs, ss = xo[obstacles], s.reshape(-1)[obstacles]
            xo[obstacles] = xs + dt * (-p.A * xs + (p.B - xs) * ss - (p.D + xs) * p.E)
            self.z = z_new
            self.steps += 1

    def settle(self, max_steps: int, *, tol: float = 1e-9, chunk: int = 10) -> int:
        """Step until the landscape has settled, at most ``max_steps``; return the steps.

        Settled: no log-activity changes by more than ``tol`` per step and no cell gains or
        loses activity. A settled landscape costs nothing more.

        Parameters
        ----------
        max_steps : int
            Most Euler steps to take.
        tol : float, optional
            Largest change of log x per step that counts as settled.
        chunk : int, optional
            Steps taken between two tests of the landscape.

        Returns
        -------
        int
            Steps taken: at most ``max_steps``, a whole number of chunks unless that cuts
            the last one short.
        """
        taken = 0
        if self.settled:
            return 0
        while taken < max_steps:
            before = self.z.copy()
            n = min(chunk, max_steps - taken)
            self.step(n)
            taken += n
            finite = np.isfinite(self.z) & np.isfinite(before)
            if np.array_equal(np.isfinite(self.z), np.isfinite(before)) and (
                not finite.any() or np.max(np.abs(self.z[finite] - before[finite])) < tol * n
            ):
                self.settled = True
                break
        return taken

    def activity(self) -> FloatArray:
        """Return the activity x in linear form.

        Returns
        -------
        ndarray, shape (n_across, n_along)
            Values in [-D, B]; x underflows to 0 far from the target.
        """
        return np.where(self.obstacle, self.x_obstacle, np.exp(self.z))

    def log_activity(self) -> FloatArray:
        """Return log x of free cells, -inf at obstacles and where activity has not arrived.

        Returns
        -------
        ndarray, shape (n_across, n_along)
            The state z the network steps, with obstacle cells masked.
        """
        return np.where(self.obstacle, -np.inf, self.z)
