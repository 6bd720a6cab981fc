"""The voyage's record: state and per-step log columns, grown as the voyage goes.

Memory follows the steps actually simulated, not ``duration / dt``: the buffers start small
and double when full (amortised O(1) per step, at most twice the columns in use), so a 1e6 s
time limit on a voyage that ends after 500 s costs what 500 s costs.
"""

from __future__ import annotations

import numpy as np

from autovoyage.types import FloatArray

__all__ = ["Record"]

_FIRST_COLUMNS = 4096  # steps of room before the first growth (80 s at dt = 0.02 s)


class Record:
    """State columns ``X[:, 0..k]`` and log columns ``log[:, 0..k-1]`` of a voyage.

    Parameters
    ----------
    x0 : (n_x,)
        The state at the start (column 0 of ``X``).
    n_log : int
        Rows of the per-step log.
    limit : int
        The most steps the voyage may take (its time limit over dt); the buffers never grow
        past it.
    """

    def __init__(self, x0: FloatArray, n_log: int, limit: int) -> None:
        self.limit = int(limit)
        cols = min(self.limit, _FIRST_COLUMNS)
        self._X = np.empty((np.size(x0), cols + 1))
        self._log = np.empty((n_log, cols))
        self._X[:, 0] = x0
        self.k = 0  # steps recorded

    def _room(self, m: int) -> None:
        need = self.k + m
        if need <= self._log.shape[1]:
            return
        cols = min(max(need, 2 * self._log.shape[1]), self.limit)
        X, log = np.empty((self._X.shape[0], cols + 1)), np.empty((self._log.shape[0], cols))
        X[:, : self.k + 1], log[:, : self.k] = self._X[:, : self.k + 1], self._log[:, : self.k]
        self._X, self._log = X, log  # one assignment each: an interrupt leaves either whole

    def append(self, X: FloatArray, log: FloatArray) -> None:
        """Record ``m`` more steps: states after each (n_x, m) and their logs (n_log, m).

        Raises
        ------
        ValueError
            More steps than the limit leaves.
        """
        m = X.shape[1]
        if self.k + m > self.limit:
            raise ValueError(f"{m} steps past the record's limit of {self.limit}")
        self._room(m)
        self._X[:, self.k + 1 : self.k + 1 + m] = X
        self._log[:, self.k : self.k + m] = log
        self.k += m  # last: an interrupt before it leaves the record as it was

    def hold(self, m: int) -> None:
        """Record ``m`` steps at rest: the last state repeated, a zero log."""
        self._room(m)
        self._X[:, self.k + 1 : self.k + 1 + m] = self._X[:, self.k : self.k + 1]
        self._log[:, self.k : self.k + m] = 0.0
        self.k += m

    @property
    def state(self) -> FloatArray:
        """The last recorded state (n_x,), a view: the caller may set flags in it."""
        return self._X[:, self.k]

    def arrays(self, k: int | None = None) -> tuple[FloatArray, FloatArray]:
        """Return copies of ``X[:, :k + 1]`` and ``log[:, :k]`` (default: all recorded)."""
        k = self.k if k is None else k
        return self._X[:, : k + 1].copy(), self._log[:, :k].copy()
