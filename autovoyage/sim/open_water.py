"""Open-water simulation of CSAD under given thruster commands (no controller).

Three backends run the same RK4 steps:

- ``"c"``: the generated C rollout, ``ROLLOUT_STEPS`` steps per call (the default);
- ``"c-step"``: a Python loop calling the generated single step through its buffer;
- ``"casadi"``: a Python loop calling the CasADi SX step (the reference).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from autovoyage.codegen import load_generated
from autovoyage.codegen.targets import ROLLOUT_STEPS
from autovoyage.errors import InputError
from autovoyage.symbolic import csad
from autovoyage.types import FloatArray

__all__ = ["BACKENDS", "OpenWaterResult", "default_manoeuvre", "simulate_open_water"]

BACKENDS = ("c", "c-step", "casadi")


@dataclass(frozen=True)
class OpenWaterResult:
    """Trajectory of an open-water run.

    Parameters
    ----------
    t : ndarray, shape (N + 1,)
        Time (s).
    x : ndarray, shape (6, N + 1)
        State [x_n (m), y_e (m), psi (rad), u (m/s), v (m/s), r (rad/s)], NED pose, body velocity.
    u : ndarray, shape (12, N)
        Thruster commands [thrust (N) x 6; azimuth angle (rad) x 6] held over each step.
    v_c : ndarray, shape (2,)
        Current [north, east] (m/s).
    backend : str
        The backend that produced it.
    """

    t: FloatArray
    x: FloatArray
    u: FloatArray
    v_c: FloatArray
    backend: str


@lru_cache(maxsize=1)
def _sx_step() -> ca.Function:
    return csad.rk4_step()


def _floats(name: str, value: object) -> FloatArray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):  # strings, complex numbers, ragged lists
        raise InputError(f"`{name}` must be an array of real numbers, got {value!r:.60}") from None


def _validate(x0: object, U: object, v_c: object, dt: float) -> tuple[FloatArray, ...]:
    x0a = _floats("x0", x0).reshape(-1)
    Ua = _floats("U", U)
    vca = _floats("v_c", v_c).reshape(-1)
    if x0a.shape != (csad.N_STATE,):
        raise InputError(f"`x0` must have shape (6,), got {x0a.shape}")
    if Ua.ndim != 2 or Ua.shape[0] != csad.N_INPUT or Ua.shape[1] < 1:
        raise InputError(f"`U` must have shape (12, N >= 1), got {Ua.shape}")
    if vca.shape != (2,):
        raise InputError(f"`v_c` must have shape (2,), got {vca.shape}")
    for name, arr in (("x0", x0a), ("U", Ua), ("v_c", vca)):
        if not np.all(np.isfinite(arr)):
            raise InputError(f"`{name}` contains NaN or infinite values")
    if isinstance(dt, bool) or not isinstance(dt, int | float) or not (np.isfinite(dt) and dt > 0):
        raise InputError(f"`dt` must be positive, got {dt!r}")
    return x0a, Ua, vca


def simulate_open_water(
    x0: FloatArray, U: FloatArray, *, v_c: FloatArray = (0.0, 0.0), dt: float = 0.02,
    backend: str = "c",
) -> OpenWaterResult:  # fmt: skip
    """Simulate CSAD's manoeuvring model under the thruster commands ``U``.

    Parameters
    ----------
    x0 : ndarray, shape (6,)
        Initial state [eta; nu]: NED pose (m, m, rad) and body velocity (m/s, m/s, rad/s).
    U : ndarray, shape (12, N)
        Thrust (N) of thrusters 1-6, then their azimuth angles (rad), one column per step.
    v_c : ndarray, shape (2,), optional
        Constant irrotational current [north, east] (m/s), NED.
    dt : float, optional
        RK4 step (s).
    backend : {"c", "c-step", "casadi"}, optional
        See the module docstring.

    Returns
    -------
    OpenWaterResult
    """
    if backend not in BACKENDS:
        raise InputError(f"`backend` must be one of {BACKENDS}, got {backend!r}")
    x0a, Ua, vca = _validate(x0, U, v_c, dt)
    n = Ua.shape[1]
    X = np.empty((n + 1, csad.N_STATE)).T  # column-major, like the generated C's output
    X[:, 0] = x0a
    if backend == "c":
        _run_rollout(X, np.asfortranarray(Ua), vca, dt)
    elif backend == "c-step":
        f = load_generated("csad_rk4")
        x_in, u_in, vc_in, dt_in = f.inputs
        vc_in[:, 0], dt_in[0, 0] = vca, dt
        x_in[:, 0] = x0a
        for k in range(n):
            u_in[:, 0] = Ua[:, k]
            f.trigger()
            X[:, k + 1] = x_in[:, 0] = f.outputs[0][:, 0]
    else:
        step, xk = _sx_step(), ca.DM(x0a)
        for k in range(n):
            xk = step(xk, Ua[:, k], vca, dt)
            X[:, k + 1] = xk.full().ravel()
    for arr in (X, Ua, vca):
        arr.setflags(write=False)
    return OpenWaterResult(np.arange(n + 1) * dt, X, Ua, vca, backend)


def _run_rollout(X: FloatArray, U: FloatArray, v_c: FloatArray, dt: float) -> None:
    """Fill X[:, 1:] chunk by chunk; the last chunk is padded and its tail discarded."""
    f = load_generated("csad_rollout")
    x_in, U_in, vc_in, dt_in = f.inputs
    vc_in[:, 0], dt_in[0, 0] = v_c, dt
    n = U.shape[1]
    for k0 in range(0, n, ROLLOUT_STEPS):
        m = min(ROLLOUT_STEPS, n - k0)
        x_in[:, 0] = X[:, k0]
        U_in[:, :m] = U[:, k0 : k0 + m]
        U_in[:, m:] = 0.0
        f.trigger()
        X[:, k0 + 1 : k0 + m + 1] = f.outputs[0][:, :m]


def default_manoeuvre(duration: float = 120.0, dt: float = 0.02) -> FloatArray:
    """Thruster commands of the demo: ahead, then crab to starboard, then stop.

    First third: all six azimuths push ahead at 0.5 N. Second third: all point to starboard
    (alpha = pi/2), the stern ones at 0.933 of the bow thrust so that the yaw moments of bow
    (sum lx = 2.937 m) and stern (sum lx = -3.147 m) cancel. Last third: all point astern.

    Parameters
    ----------
    duration : float
        Length of the manoeuvre [s], split in three equal parts.
    dt : float
        Step [s]: one command column per step.

    Returns
    -------
    ndarray, shape (12, N)
        Commands for ``N = round(duration / dt)`` steps.
    """
    n = int(round(duration / dt))
    if n < 3:
        raise InputError(f"`duration` must cover at least three steps of {dt} s, got {duration}")
    U = np.zeros((csad.N_INPUT, n))
    phase = np.minimum((np.arange(n) * 3) // n, 2)
    U[:6] = 0.5
    crab = phase == 1
    U[3:6, crab] = 0.5 * 2.9366 / 3.1466  # stern thrusters 4-6 balance the bow's moment
    U[6:12, crab] = np.pi / 2
    U[6:12, phase == 2] = np.pi
    return U
