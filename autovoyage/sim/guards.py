"""Guards of the voyage loop: divergence (a state no ship can have) and lack of progress."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from autovoyage.errors import InputError
from autovoyage.symbolic.layout import STATE
from autovoyage.types import FloatArray

__all__ = ["GuardLimits", "StallWatch", "first_divergence"]


@dataclass(frozen=True)
class GuardLimits:
    """Where a voyage is stopped because it diverged or makes no progress.

    Parameters
    ----------
    speed : float
        Largest |u| or |v|, true or estimated [m/s]; CSAD's top speed at model scale is
        below 0.5 m/s, so 5 m/s is numerical divergence, never a manoeuvre.
    yaw_rate : float
        Largest |r|, true or estimated [rad/s].
    distance : float
        Largest |x| or |y| of the vessel or its estimate [m].
    stall_time : float
        Simulated time without progress after which the voyage stops [s].
    progress : float
        What counts as progress: the distance still to go along the route shorter by this
        much than its best so far [m].
    """

    speed: float = 5.0
    yaw_rate: float = 10.0
    distance: float = 1e6
    stall_time: float = 600.0
    progress: float = 0.1

    def __post_init__(self) -> None:
        for name in ("speed", "yaw_rate", "distance", "stall_time", "progress"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0 \
                    or not np.isfinite(v):  # fmt: skip
                raise InputError(f"GuardLimits `{name}` must be a positive finite number, "
                                 f"got {v!r}")  # fmt: skip


def _bounded(limits: GuardLimits) -> tuple[np.ndarray, np.ndarray, list[tuple[str, str]]]:
    """Rows of ``STATE`` with a physical bound, the bounds, and (label, unit) per row."""
    rows, bounds, names = [], [], []
    for name in ("nu", "nu_hat", "eta", "eta_hat"):
        start = STATE.slice(name).start
        labels = STATE.labels_of(name)
        if name.startswith("nu"):
            spec = ((0, limits.speed, "m/s"), (1, limits.speed, "m/s"), (2, limits.yaw_rate, "rad/s"))
        else:  # positions; the heading psi is not bounded (it is unwrapped)
            spec = ((0, limits.distance, "m"), (1, limits.distance, "m"))
        for i, bound, unit in spec:
            rows.append(start + i)
            bounds.append(bound)
            names.append((labels[i], unit))
    return np.array(rows), np.array(bounds), names


def first_divergence(X: FloatArray, limits: GuardLimits) -> tuple[int, str] | None:
    """Return the first column of ``X`` outside any physical range, and why; or None.

    A column is outside when any entry is not finite, or a speed |u|, |v|, yaw rate |r|, or
    coordinate |x|, |y| (true or estimated) is past its bound in ``limits``. One vectorised
    test per stretch; the first bad column is looked for only when there is one.

    Parameters
    ----------
    X : (STATE.size, m)
        Closed-loop states (layout ``STATE``).
    limits : GuardLimits

    Returns
    -------
    (int, str) or None
        The column and a phrase naming the quantity, e.g. ``"u = 7.2 m/s, past 5 m/s"``.
    """
    rows, bounds, names = _bounded(limits)
    with np.errstate(invalid="ignore"):  # NaN compares False: counted as outside
        inside = np.abs(X[rows]) <= bounds[:, None]
    finite = np.isfinite(X).all(axis=0)
    good = inside.all(axis=0) & finite
    if good.all():
        return None
    j = int(np.argmin(good))  # the first False
    if not finite[j]:
        bad = [lab for lab, v in zip(STATE.labels, X[:, j], strict=True) if not np.isfinite(v)]
        more = ", ..." if len(bad) > 4 else ""
        return j, f"non-finite state ({', '.join(bad[:4])}{more})"
    i = int(np.argmin(inside[:, j]))
    (label, unit), bound = names[i], bounds[i]
    return j, f"{label} = {X[rows[i], j]:.3g} {unit}, past {bound:g} {unit}"


class StallWatch:
    """Tracks the distance still to go; says when it has not shrunk for too long.

    Parameters
    ----------
    limits : GuardLimits
    """

    def __init__(self, limits: GuardLimits) -> None:
        self.limits = limits
        self.best = np.inf
        self.t_best = 0.0

    def waited(self, duration: float) -> None:
        """Leave a wait for a moving vessel to pass out of the count.

        Parameters
        ----------
        duration : float
            The time waited [s].
        """
        self.t_best += duration

    def stalled(self, t: float, to_go: float) -> bool:
        """Record the distance still to go at a time; say whether progress has stopped.

        Parameters
        ----------
        t : float
            Simulated time [s].
        to_go : float
            Distance still to go along the route [m].

        Returns
        -------
        bool
            True once the distance has not shrunk by ``progress`` for ``stall_time``.
        """
        if to_go < self.best - self.limits.progress:
            self.best, self.t_best = to_go, t
        return t - self.t_best > self.limits.stall_time
