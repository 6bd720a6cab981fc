"""Path-following runs on a given path: the reference loop that verifies the control laws.

It runs the voyage's own closed-loop step (:mod:`autovoyage.symbolic.closed_loop`, through
:class:`~autovoyage.sim.loop.LoopRunner`) in the variant the set-up asks for:

- ``plant="design"``, no observer: the design model (eq. 3.6-3.7) with a constant NED bias
  b, exact state feedback and exact bias; the closed loop (eta, nu, s, xi) is integrated as
  one ODE with RK4 (``hold=False``), so Lyapunov functions can be checked along it without
  hold errors.
- otherwise: the law's tau is held over each step (as on a real controller); the plant is the
  design model with bias (ideal actuators) or the nonlinear manoeuvring model with current
  behind the thrust allocation; the observer (optional) estimates eta, nu and b from pose
  measurements, with dropouts; without it the feedback is the true state and b.

The path is handed to the step as a window of segments that moves with s. Variants other
than the voyage's are generated to C at run time (once; cached).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.control.gains import pack_gains
from autovoyage.errors import InputError
from autovoyage.pathgen import StepwisePath
from autovoyage.sim.loop import LoopRunner, measurement_valid
from autovoyage.symbolic.closed_loop import EVERYWHERE, K_SEGMENTS, NO_TARGET, LoopOptions
from autovoyage.symbolic.layout import LOG, STATE
from autovoyage.types import FloatArray

__all__ = ["TrackingConfig", "TrackingResult", "simulate_tracking"]


@dataclass(frozen=True)
class TrackingConfig:
    """Set-up of a path-following run (SI units, NED).

    Parameters
    ----------
    law : {"backstepping", "pid"}
        Which of the two gain sets below runs.
    backstepping, pid : BacksteppingGains, PIDGains
        Gains of the two laws.
    observer : ObserverGains or None
        None: exact state (and, on the design plant, exact bias) feedback.
    plant : {"design", "maneuvering"}
        Design model with bias and ideal actuators, or the manoeuvring model behind the
        allocation.
    bias : (3,)
        Constant NED bias of the design plant, or NED force on the manoeuvring plant
        [N, N, N m].
    current : (2,)
        NED current of the manoeuvring plant [m/s].
    dropouts : sequence of (t_start, t_end)
        Windows without pose measurements [s].
    u_d : float
        Desired speed along the path [m/s].
    dt, duration : float
        Step and length of the run [s].
    backend : {"c", "casadi"}
        Generated C, or the CasADi step from Python.
    """

    law: str = "backstepping"
    backstepping: BacksteppingGains = field(default_factory=BacksteppingGains)
    pid: PIDGains = field(default_factory=PIDGains)
    observer: ObserverGains | None = None
    plant: str = "design"
    bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    current: tuple[float, float] = (0.0, 0.0)
    dropouts: tuple[tuple[float, float], ...] = ()
    u_d: float = 0.1
    dt: float = 0.05
    duration: float = 60.0
    backend: str = "c"

    def __post_init__(self) -> None:
        if self.law not in ("backstepping", "pid"):
            raise InputError(f"`law` must be 'backstepping' or 'pid', got {self.law!r}")
        if self.plant not in ("design", "maneuvering"):
            raise InputError(f"`plant` must be 'design' or 'maneuvering', got {self.plant!r}")
        if not (self.dt > 0 and self.duration >= self.dt):
            raise InputError(f"need 0 < `dt` <= `duration`, got {self.dt}, {self.duration}")

    def loop_options(self) -> LoopOptions:
        """Return the variant of the closed-loop step this set-up runs.

        Returns
        -------
        LoopOptions
        """
        exact = self.observer is None
        if self.plant == "design":
            return LoopOptions(self.law, actuators="ideal", plant="design",
                               feedback="exact" if exact else "observer",
                               hold=not exact)  # fmt: skip
        return LoopOptions(self.law, feedback="exact" if exact else "observer")


@dataclass(frozen=True)
class TrackingResult:
    """Time series of a run, component-major, N + 1 samples at t = 0, dt, ..., duration.

    Parameters
    ----------
    t : (N + 1,)
        Time [s].
    eta, nu : (3, N + 1)
        True pose [m, m, rad] and body velocity [m/s, m/s, rad/s].
    eta_hat, b_hat : (3, N + 1)
        Observer's pose and NED bias estimates (NaN without observer).
    eta_d : (3, N + 1)
        Path point at s.
    s, s_dot, v_s : (N + 1,)
        Path parameter, its rate and the speed assignment [1/s].
    z1, z2 : (3, N + 1)
        Backstepping errors (eq. 8.5; NaN under PID).
    tau, tau_produced : (3, N + 1)
        The law's demand and what the actuators produce [N, N, N m], body.
    dropout : (N + 1,)
        1 where the observer had no measurement.
    """

    t: FloatArray
    eta: FloatArray
    nu: FloatArray
    eta_hat: FloatArray
    b_hat: FloatArray
    eta_d: FloatArray
    s: FloatArray
    s_dot: FloatArray
    v_s: FloatArray
    z1: FloatArray
    z2: FloatArray
    tau: FloatArray
    tau_produced: FloatArray
    dropout: FloatArray


def simulate_tracking(
    path: StepwisePath, x0: FloatArray, config: TrackingConfig | None = None
) -> TrackingResult:
    """Follow ``path`` from the state ``x0`` = [eta; nu] (6,), s starting at 0.

    Parameters
    ----------
    path : StepwisePath
        The path, with at least one segment.
    x0 : (6,)
        Initial pose and body velocity [m, m, rad, m/s, m/s, rad/s].
    config : TrackingConfig, optional
        Law, gains, plant, observer, disturbances, step and duration; default
        ``TrackingConfig()``.

    Returns
    -------
    TrackingResult

    Raises
    ------
    InputError
        ``x0`` is not 6 finite numbers, or the path has no segment.
    """
    cfg = config or TrackingConfig()
    x0 = np.asarray(x0, dtype=float).reshape(-1)
    if x0.shape != (6,) or not np.all(np.isfinite(x0)):
        raise InputError(f"`x0` must be 6 finite numbers [eta; nu], got {x0!r}")
    n_seg = len(path.segments)
    if n_seg == 0:
        raise InputError("the path has no segment yet; call `extend` first")
    runner = LoopRunner(cfg.loop_options(), cfg.backend)
    n = int(round(cfg.duration / cfg.dt))
    dt, bias = cfg.dt, np.asarray(cfg.bias, dtype=float)
    gains = pack_gains(cfg.backstepping, cfg.pid, cfg.observer)
    X = np.zeros((STATE.size, n + 2))
    logs = np.zeros((LOG.size, n + 1))
    # The observer starts from the measured pose and no bias; exact feedback knows b.
    start = {"b_hat": bias} if cfg.observer is None else {}
    X[:, 0] = STATE.pack(x=x0, eta_hat=x0[:3], conf=1.0, **start)
    k = 0
    while k <= n:  # n + 1 steps: the log of the last one is the control at t = duration
        s = STATE.get(X[:, k], "s")
        i0 = min(int(np.floor(s)), max(n_seg - K_SEGMENTS, 0))
        m = min(runner.steps, n + 1 - k)
        t_steps = (k + np.arange(m)) * dt
        valid = measurement_valid(t_steps, cfg.dropouts)
        consts = [path.window(i0, K_SEGMENTS), float(i0), path.s_max, NO_TARGET, 0.0, cfg.u_d,
                  np.asarray(cfg.current, float), bias, dt, gains,
                  np.array(EVERYWHERE)]  # fmt: skip
        Xs, lg = runner.run(X[:, k], np.zeros((3, m)), valid, np.ones((6, m)), consts)
        if i0 + K_SEGMENTS < n_seg:  # stop where s nears the window's end; a new one follows
            out = np.flatnonzero(STATE.get(Xs, "s") >= i0 + K_SEGMENTS - 1)
            m = int(out[0]) + 1 if out.size else m
        X[:, k + 1 : k + 1 + m], logs[:, k : k + m] = Xs[:, :m], lg[:, :m]
        k += m
    X = X[:, : n + 1]
    nan3 = np.full((3, n + 1), np.nan)
    observed = cfg.observer is not None
    pid = cfg.law == "pid"
    return TrackingResult(
        t=np.arange(n + 1) * dt, eta=STATE.get(X, "eta"), nu=STATE.get(X, "nu"),
        eta_hat=STATE.get(X, "eta_hat") if observed else nan3,
        b_hat=STATE.get(X, "b_hat") if observed else nan3,
        eta_d=LOG.get(logs, "eta_d"), s=STATE.get(X, "s"), s_dot=LOG.get(logs, "s_dot"),
        v_s=LOG.get(logs, "v_s"), z1=nan3 if pid else LOG.get(logs, "z1"),
        z2=nan3 if pid else LOG.get(logs, "z2"), tau=LOG.get(logs, "tau_commanded"),
        tau_produced=LOG.get(logs, "tau_produced"), dropout=LOG.get(logs, "dropout"),
    )  # fmt: skip
