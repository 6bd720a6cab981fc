"""Path-following runs on a given path: the reference loop that verifies the control laws.

Two set-ups:

- ``plant="design"``, no observer: the design model (eq. 3.6-3.7) with a constant NED bias
  b, exact state feedback and exact bias; the closed loop (eta, nu, s, xi) is integrated as
  one ODE with RK4, so Lyapunov functions can be checked along it without hold errors.
- otherwise: the law's tau is held over each step (as on a real controller); the plant is the
  design model with bias or the nonlinear manoeuvring model with current behind the thrust
  allocation; the observer (optional) estimates eta, nu and b from pose measurements, with
  dropouts.

Each step evaluates the generated C (``backend="c"``) or CasADi's functions (``"casadi"``)
from Python: this loop is a reference, not the fast simulator.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from autovoyage.allocation import ThrustAllocator
from autovoyage.codegen.load import call as _call
from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.errors import InputError
from autovoyage.pathgen import StepwisePath
from autovoyage.types import FloatArray

__all__ = ["TrackingConfig", "TrackingResult", "simulate_tracking"]


@dataclass(frozen=True)
class TrackingConfig:
    """Set-up of a path-following run (SI units, NED).

    Attributes
    ----------
    law : {"backstepping", "pid"}
    backstepping, pid : gains of the two laws.
    observer : ObserverGains or None
        None: exact state (and, on the design plant, exact bias) feedback.
    plant : {"design", "maneuvering"}
    bias : (3,) constant NED bias of the design plant [N, N, N m].
    current : (2,) NED current of the manoeuvring plant [m/s].
    dropouts : list of (t_start, t_end)
        Windows without pose measurements [s].
    u_d : desired speed along the path [m/s].
    dt, duration : step and length of the run [s].
    backend : {"c", "casadi"}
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


@dataclass(frozen=True)
class TrackingResult:
    """Time series of a run, component-major (each (k, N) or (N,)).

    ``eta``, ``nu`` true state; ``eta_hat``, ``b_hat`` estimates (NaN without observer);
    ``eta_d`` path point at s; ``s``, ``s_dot``, ``v_s``; ``z1``, ``z2`` backstepping errors
    (NaN under PID); ``tau`` commanded force; ``dropout`` flags.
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
    dropout: FloatArray


class _Loop:
    def __init__(self, path: StepwisePath, cfg: TrackingConfig) -> None:
        self.path, self.cfg, self.be = path, cfg, cfg.backend
        self.bias = np.asarray(cfg.bias, dtype=float)

    def control(self, eta, nu, b_hat, s, xi):  # noqa: ANN001, ANN201
        """tau, s_dot, xi_dot, z1, z2, eta_d, v_s at one instant."""
        # at the end of the path the path point stops: u_d = 0 there
        ref = self.path.reference(s, self.cfg.u_d if s < self.path.s_max else 0.0)
        if self.cfg.law == "backstepping":
            g = self.cfg.backstepping
            tau, s_dot, z1, z2 = _call(
                "backstepping_tau", self.be, eta, nu, ref.eta_d, ref.eta_d_s, ref.eta_d_ss,
                ref.v_s, ref.v_s_t, ref.v_s_s, b_hat, g.K1, g.K2, g.kappa1, g.mu,
            )  # fmt: skip
            xi_dot = np.zeros(3)
        else:
            g = self.cfg.pid
            tau, xi_dot, s_dot = _call(
                "pid_tau", self.be, eta, nu, xi, ref.eta_d, ref.eta_d_s, ref.v_s, g.Kp, g.Ki,
                g.Kd,
            )  # fmt: skip
            z1 = z2 = np.full(3, np.nan)
        if s >= self.path.s_max:  # the end of the path: hold s there
            s_dot = np.zeros(1)
        return tau, float(s_dot[0]), xi_dot, z1, z2, ref.eta_d, ref.v_s

    def design_rhs(self, x: FloatArray) -> tuple[FloatArray, tuple]:
        """Closed-loop ODE of [eta, nu, s, xi] on the design plant with exact feedback."""
        eta, nu, s, xi = x[0:3], x[3:6], x[6], x[7:10]
        out = self.control(eta, nu, self.bias, s, xi)
        tau, s_dot, xi_dot = out[0], out[1], out[2]
        eta_dot, nu_dot = _call("csad_design_rhs", self.be, eta, nu, tau, self.bias)
        return np.concatenate([eta_dot, nu_dot, [s_dot], xi_dot]), out


def _rk4_design(loop: _Loop, x: FloatArray, tau: FloatArray, dt: float) -> FloatArray:
    """One RK4 step of the design model with tau and the bias held."""

    def f(z: FloatArray) -> FloatArray:
        return np.concatenate(_call("csad_design_rhs", loop.be, z[:3], z[3:], tau, loop.bias))

    k1 = f(x)
    k2 = f(x + dt / 2 * k1)
    k3 = f(x + dt / 2 * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def simulate_tracking(
    path: StepwisePath, x0: FloatArray, config: TrackingConfig | None = None
) -> TrackingResult:
    """Follow ``path`` from the state ``x0`` = [eta; nu] (6,), s starting at 0."""
    cfg = config or TrackingConfig()
    x0 = np.asarray(x0, dtype=float).reshape(-1)
    if x0.shape != (6,) or not np.all(np.isfinite(x0)):
        raise InputError(f"`x0` must be 6 finite numbers [eta; nu], got {x0!r}")
    loop = _Loop(path, cfg)
    n = int(round(cfg.duration / cfg.dt))
    rec = {k: np.full((d, n + 1), np.nan) for k, d in (
        ("eta", 3), ("nu", 3), ("eta_hat", 3), ("b_hat", 3), ("eta_d", 3), ("z1", 3),
        ("z2", 3), ("tau", 3), ("s", 1), ("s_dot", 1), ("v_s", 1), ("dropout", 1))}  # fmt: skip
    x = np.concatenate([x0, [0.0], np.zeros(3)])  # eta, nu, s, xi
    obs = cfg.observer
    x_hat = np.concatenate([x0[:3], np.zeros(3), np.zeros(3), [1.0]])
    alloc = ThrustAllocator(dt=cfg.dt) if cfg.plant == "maneuvering" else None
    exact = cfg.plant == "design" and obs is None
    dt = cfg.dt
    for k in range(n + 1):
        t = k * dt
        eta, nu, s, xi = x[0:3], x[3:6], x[6], x[7:10]
        if obs is not None:
            valid = 0.0 if any(a <= t < b for a, b in cfg.dropouts) else 1.0
            eta_fb, nu_fb, b_fb = x_hat[0:3], x_hat[3:6], x_hat[6:9]
        else:
            valid = 1.0
            eta_fb, nu_fb = eta, nu
            b_fb = loop.bias if cfg.plant == "design" else np.zeros(3)
        tau, s_dot, xi_dot, z1, z2, eta_d, v_s = loop.control(eta_fb, nu_fb, b_fb, s, xi)
        for key, val in (("eta", eta), ("nu", nu), ("eta_d", eta_d), ("z1", z1), ("z2", z2),
                         ("tau", tau), ("s", s), ("s_dot", s_dot), ("v_s", v_s),
                         ("dropout", 1.0 - valid)):  # fmt: skip
            rec[key][:, k] = val
        if obs is not None:
            rec["eta_hat"][:, k], rec["b_hat"][:, k] = x_hat[0:3], x_hat[6:9]
        if k == n:
            break
        if exact:  # RK4 of the whole closed loop
            k1 = loop.design_rhs(x)[0]
            k2 = loop.design_rhs(x + dt / 2 * k1)[0]
            k3 = loop.design_rhs(x + dt / 2 * k2)[0]
            k4 = loop.design_rhs(x + dt * k3)[0]
            x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            continue
        if obs is not None:  # observer step with the measurement of this instant
            y = eta if valid else np.full(3, np.nan)
            (x_hat, _) = _call(
                "observer_step", loop.be, x_hat, y, valid, tau, obs.K2, obs.K3, obs.K4, obs.T,
                obs.t_resume, dt,
            )  # fmt: skip
        if cfg.plant == "design":  # tau and b held over the step
            xp = _rk4_design(loop, np.concatenate([eta, nu]), tau, dt)
        else:
            a = alloc.allocate(tau)
            (xp,) = _call(
                "csad_rk4", loop.be, np.concatenate([eta, nu]), np.concatenate([a.thrust, a.angle]),
                np.asarray(cfg.current, float), dt,
            )  # fmt: skip
        s_next = min(s + dt * s_dot, path.s_max)
        x = np.concatenate([xp, [s_next], xi + dt * xi_dot])
    t = np.arange(n + 1) * dt
    return TrackingResult(t=t, s=rec["s"][0], s_dot=rec["s_dot"][0], v_s=rec["v_s"][0],
                          dropout=rec["dropout"][0],
                          **{k: rec[k] for k in ("eta", "nu", "eta_hat", "b_hat", "eta_d", "z1",
                                                 "z2", "tau")})  # fmt: skip
