"""The classical fourth-order Runge-Kutta step, the one integrator of every symbolic model."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

__all__ = ["rk4"]

T = TypeVar("T")


def rk4(f: Callable[[T], T], x: T, dt: T | float) -> T:
    """One RK4 step of x' = f(x), with everything f closes over held over the step.

    Parameters
    ----------
    f : callable
        Right-hand side; takes and returns expressions (CasADi SX or MX, or numpy arrays) of
        the shape of ``x``.
    x : expression
        State at the start of the step.
    dt : expression or float
        Step [s].

    Returns
    -------
    expression
        State after the step.

    Examples
    --------
    >>> import numpy as np
    >>> round(float(rk4(lambda x: -x, np.array(1.0), 0.1)), 9)  # exp(-0.1) to 4th order
    0.9048375
    """
    k1 = f(x)
    k2 = f(x + dt / 2 * k1)
    k3 = f(x + dt / 2 * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
