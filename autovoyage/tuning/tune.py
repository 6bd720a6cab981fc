"""Gain tuning by optimisation over a scenario's voyage.

Cost (:func:`voyage_cost`): J = int w_pos |p - p_d|^2 + w_psi wrap(psi - psi_d)^2 +
w_tau |tau / tau_ref|^2 dt over the first ``horizon`` seconds of the scenario's voyage
(``symbolic.tuning.cost_rate``; defaults w = [1 1/m^2, 1 1/rad^2, 0.1]). Gains are tuned as
logarithms, so they stay positive definite.

Methods
-------
- ``"gradient"``: L-BFGS-B with exact gradients of a differentiable twin of the closed loop
  (``symbolic.tuning.rollout_cost``: the same law, observer and CSAD model on the path the
  nominal voyage generated, with allocation replaced by a smooth saturation), generated to C
  for the run's horizon and path; the result is then scored on the true voyage.
- ``"nelder-mead"``: scipy's derivative-free simplex directly on the true voyage cost, every
  evaluation a full generated-C voyage.
"""

from __future__ import annotations

import dataclasses
import hashlib
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from autovoyage.codegen.build import build_library, cache_dir
from autovoyage.codegen.generate import generate_function
from autovoyage.codegen.load import GeneratedFunction
from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.errors import InputError
from autovoyage.sim.scenario import Scenario
from autovoyage.sim.voyage import VoyageResult, simulate_voyage
from autovoyage.symbolic import tuning as sym
from autovoyage.symbolic.voyage import LOG_NAMES
from autovoyage.types import FloatArray

__all__ = ["TuningResult", "tune", "voyage_cost"]

WEIGHTS = (1.0, 1.0, 0.1)
_L = {n: i for i, n in enumerate(LOG_NAMES)}


@dataclass(frozen=True)
class TuningResult:
    """Outcome of a tuning run (costs are voyage costs, from the generated-C simulation)."""

    law: str
    method: str
    backstepping: BacksteppingGains
    pid: PIDGains
    cost_before: float
    cost_after: float
    iterations: int
    evaluations: int
    wall_time_s: float
    history: list = field(default_factory=list)
    surrogate_before: float | None = None
    surrogate_after: float | None = None


def voyage_cost(result: VoyageResult, weights: tuple = WEIGHTS) -> float:
    """J of a simulated voyage (see the module docstring)."""
    n = result.log.shape[1]
    if n == 0:
        return 0.0
    rate = sym.cost_rate().map(n)(
        result.X[0:3, :n], result.log[[_L["x_d"], _L["y_d"], _L["psi_d"]]],
        result.log[[_L["tau_X"], _L["tau_Y"], _L["tau_N"]]], np.reshape(weights, (3, 1)),
    )  # fmt: skip
    return float(np.sum(np.asarray(rate)) * result.scenario.dt)


def _theta(law: str, bs: BacksteppingGains, pid: PIDGains) -> FloatArray:
    if law == "backstepping":
        return np.log(np.r_[bs.K1, bs.K2, bs.mu])
    return np.log(np.r_[pid.Kp, pid.Ki, pid.Kd])


def _gains(law: str, theta: FloatArray, bs: BacksteppingGains, pid: PIDGains):  # noqa: ANN202
    g = np.exp(np.asarray(theta, dtype=float))
    if law == "backstepping":
        return dataclasses.replace(bs, K1=tuple(g[0:3]), K2=tuple(g[3:6]), kappa1=0.0,
                                   mu=float(g[6])), pid  # fmt: skip
    return bs, PIDGains(Kp=tuple(g[0:3]), Ki=tuple(g[3:6]), Kd=tuple(g[6:9]))


def _surrogate(law: str, steps: int, n_segments: int) -> GeneratedFunction:
    f = sym.rollout_cost(law, steps, n_segments)
    key = hashlib.sha256(f"{law}-{steps}-{n_segments}".encode()).hexdigest()[:12]
    folder = cache_dir() / "tuning" / key
    # Regenerate every time (tens of ms): the library name carries the source's hash, so a
    # changed twin is rebuilt and an unchanged one is taken from the cache.
    generate_function(f, folder)
    build_library(f.name(), folder)
    return GeneratedFunction(f.name(), folder)


def tune(
    scenario: Scenario, *, law: str | None = None, method: str = "gradient",
    horizon: float | None = None, maxiter: int = 30, weights: tuple = WEIGHTS,
    backstepping: BacksteppingGains | None = None, pid: PIDGains | None = None,
    observer: ObserverGains | None = None,
) -> TuningResult:  # fmt: skip
    """Tune the law's gains on ``scenario`` (its first ``horizon`` s; default: all of it)."""
    law = law or scenario.law
    if law not in ("backstepping", "pid"):
        raise InputError(f"`law` must be 'backstepping' or 'pid', got {law!r}")
    if method not in ("gradient", "nelder-mead"):
        raise InputError(f"`method` must be 'gradient' or 'nelder-mead', got {method!r}")
    t0 = time.perf_counter()
    duration = min(horizon or scenario.duration, scenario.duration)
    scn = dataclasses.replace(scenario, law=law, duration=duration)
    bs, pd, obs = (
        backstepping or BacksteppingGains(),
        pid or PIDGains(),
        observer or ObserverGains(),
    )

    def run(theta: FloatArray) -> tuple[float, VoyageResult]:
        b, p = _gains(law, theta, bs, pd)
        res = simulate_voyage(scn, backstepping=b, pid=p, observer=obs, progress=False)
        return voyage_cost(res, weights), res

    theta0 = _theta(law, bs, pd)
    cost0, nominal = run(theta0)
    history: list[float] = [cost0]
    bounds = [(t - np.log(20.0), t + np.log(20.0)) for t in theta0]
    if method == "nelder-mead":
        evals = [0]

        def f(theta: FloatArray) -> float:
            evals[0] += 1
            return run(np.clip(theta, [b[0] for b in bounds], [b[1] for b in bounds]))[0]

        options = {"maxiter": maxiter, "xatol": 1e-3, "fatol": 1e-6 * cost0}
        res = minimize(f, theta0, method="Nelder-Mead", options=options,
                       callback=lambda xk: history.append(f(xk)))  # fmt: skip
        theta, n_eval, sur0 = res.x, evals[0], None
        sur1 = None
    else:
        steps = nominal.X.shape[1] - 1
        segments = nominal.path.segments
        F = _surrogate(law, steps, len(segments))
        C = np.column_stack([s.c for s in segments])
        X0 = nominal.X[0:20, 0]
        obs_vec = np.r_[obs.K2, obs.K3, obs.K4, obs.T, obs.t_resume]
        consts = (X0, C, scn.speed, np.asarray(scn.current, float), scn.dt, obs_vec, weights)
        count = [0]

        def fg(theta: FloatArray) -> tuple[float, FloatArray]:
            count[0] += 1
            J, dJ = F(theta, *consts)
            return float(J[0, 0]), dJ.ravel()

        sur0 = fg(theta0)[0]
        res = minimize(fg, theta0, jac=True, method="L-BFGS-B", bounds=bounds,
                       callback=lambda xk: history.append(run(xk)[0]),
                       options={"maxiter": maxiter})  # fmt: skip
        theta, n_eval, sur1 = res.x, count[0], float(res.fun)
    cost1 = run(theta)[0]
    if cost1 > cost0:  # never hand back gains that do worse on the voyage itself
        theta, cost1 = theta0, cost0
    b1, p1 = _gains(law, theta, bs, pd)
    return TuningResult(law, method, b1, p1, cost0, cost1, int(res.nit), n_eval,
                        time.perf_counter() - t0, history, sur0, sur1)  # fmt: skip
