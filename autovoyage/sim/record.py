"""The voyage's record: state and per-step log columns, kept as the stretches come.

Memory follows the steps actually simulated, not ``duration / dt``: each stretch's block of
columns is kept as a block (no buffer sized by the time limit, no copying as it grows), and the
blocks are joined once, when the voyage ends. A 1e6 s time limit on a voyage that ends after
500 s costs what 500 s costs.
"""

from __future__ import annotations

import numpy as np

from autovoyage.types import FloatArray

__all__ = ["Record"]


class Record:
    """State columns ``X[:, 0..k]`` and log columns ``log[:, 0..k-1]`` of a voyage.

    Parameters
    ----------
    x0 : (n_x,)
        The state at the start (column 0 of ``X``).
    n_log : int
        Rows of the per-step log.
    limit : int
        The most steps the voyage may take (its time limit over dt).
    """

    def __init__(self, x0: FloatArray, n_log: int, limit: int) -> None:
        self.limit = int(limit)
        self._X = [np.array(x0, dtype=float).reshape(-1, 1)]  # blocks of columns
        self._log = [np.empty((n_log, 0))]
        self.k = 0  # steps recorded

    def append(self, X: FloatArray, log: FloatArray) -> None:
        """Record ``m`` more steps.

        The blocks are copied (a runner may hand out views of buffers it reuses).

        Parameters
        ----------
        X : (n_x, m)
            The state after each step.
        log : (n_log, m)
            Each step's log.

        Raises
        ------
        ValueError
            More steps than the limit leaves, or blocks of different widths.
        """
        m = X.shape[1]
        if log.shape[1] != m:
            raise ValueError(f"{m} states but {log.shape[1]} log columns")
        if self.k + m > self.limit:
            raise ValueError(f"{m} steps past the record's limit of {self.limit}")
        if m == 0:
            return
        self._log.append(np.array(log, dtype=float))
        self._X.append(np.array(X, dtype=float))
        self.k += m  # last: an interrupt before it leaves the count as it was

    def hold(self, m: int, log: FloatArray | None = None) -> None:
        """Record steps at rest: the last state repeated, and one log column repeated.

        Parameters
        ----------
        m : int
            Steps.
        log : (n_log,), optional
            The log of each held step (default zeros).
        """
        column = np.zeros(self._log[0].shape[0]) if log is None else np.asarray(log, float)
        self.append(np.repeat(self.state[:, None], m, axis=1),
                    np.repeat(column[:, None], m, axis=1))  # fmt: skip

    @property
    def state(self) -> FloatArray:
        """The last recorded state (n_x,), a view: the caller may set flags in it."""
        return self._X[-1][:, -1]

    def arrays(self) -> tuple[FloatArray, FloatArray]:
        """Return every recorded step, joined.

        Returns
        -------
        X : (n_x, k + 1)
            The states, the start first.
        log : (n_log, k)
            The logs.
        """
        X = np.concatenate(self._X, axis=1)
        log = np.concatenate(self._log, axis=1)  # may hold a block more than X (an interrupt
        # between the two appends): the count k cuts both to the steps recorded
        return X[:, : self.k + 1], log[:, : self.k]
