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

import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize

from autovoyage.codegen.load import GeneratedFunction, runtime_generated
from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.control.gains import pack_gains, unpack_gains
from autovoyage.errors import InputError
from autovoyage.sim.scenario import Scenario
from autovoyage.sim.voyage import VoyageResult, simulate_voyage
from autovoyage.symbolic import tuning as sym
from autovoyage.types import FloatArray

__all__ = ["TuningResult", "tune", "voyage_cost"]

WEIGHTS = (1.0, 1.0, 0.1)


@dataclass(frozen=True)
class TuningResult:
    """Outcome of a tuning run (costs are voyage costs, from the generated-C simulation).

    Parameters
    ----------
    law : {"backstepping", "pid"}
        The law whose gains were tuned.
    method : {"gradient", "nelder-mead"}
        The optimiser used (see the module docstring).
    backstepping : BacksteppingGains
        Backstepping gains after tuning (as given, or the defaults, when ``law`` is "pid").
    pid : PIDGains
        PID gains after tuning (as given, or the defaults, for ``law`` "backstepping").
    cost_before : float
        Voyage cost J of the gains given.
    cost_after : float
        Voyage cost J of the gains returned, never above ``cost_before``.
    iterations : int
        Optimiser iterations.
    evaluations : int
        Cost evaluations: voyages (Nelder-Mead) or twin rollouts (gradient).
    wall_time_s : float
        Duration of the whole run, voyages included [s].
    history : list of float
        Voyage cost before the first iteration and after each.
    surrogate_before : float or None
        The differentiable twin's J of the gains given (gradient method only).
    surrogate_after : float or None
        The twin's J at the optimiser's result (gradient method only).
    """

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
    """J of a simulated voyage (see the module docstring).

    Parameters
    ----------
    result : VoyageResult
    weights : (3,)
        [w_pos (1/m^2), w_psi (1/rad^2), w_tau].

    Returns
    -------
    float
        J [s, weighted].
    """
    n = result.log.shape[1]
    if n == 0:
        return 0.0
    rate = sym.cost_rate().map(n)(
        result.eta[:, :n], result.eta_d, result.tau_commanded, np.reshape(weights, (3, 1))
    )
    return float(np.sum(np.asarray(rate)) * result.scenario.dt)


def _surrogate(law: str, steps: int, n_segments: int) -> GeneratedFunction:
    return runtime_generated(sym.rollout_cost(law, steps, n_segments))


def tune(
    scenario: Scenario, *, law: str | None = None, method: str = "gradient",
    horizon: float | None = None, maxiter: int = 30, weights: tuple = WEIGHTS,
    backstepping: BacksteppingGains | None = None, pid: PIDGains | None = None,
    observer: ObserverGains | None = None,
) -> TuningResult:  # fmt: skip
    """Tune the law's gains on ``scenario`` (its first ``horizon`` s; default: all of it).

    Parameters
    ----------
    scenario : Scenario
        The voyage whose cost J the gains are tuned on.
    law : {"backstepping", "pid"}, optional
        Default: the scenario's.
    method : {"gradient", "nelder-mead"}
        L-BFGS-B on the differentiable twin's exact gradient, or Nelder-Mead on the voyage.
    horizon : float, optional
        Seconds of the voyage the cost covers [s]; default the whole scenario.
    maxiter : int
        Optimiser iterations at most.
    weights : (3,)
        Cost weights [w_pos, w_psi, w_tau].
    backstepping, pid, observer : gain dataclasses, optional
        Starting gains (the observer's and kappa1 are kept, not tuned).

    Returns
    -------
    TuningResult
        The gains, never worse on the voyage cost than those given.

    Raises
    ------
    InputError
        An unknown law or method.
    """
    law = law or scenario.law
    if law not in ("backstepping", "pid"):
        raise InputError(f"`law` must be 'backstepping' or 'pid', got {law!r}")
    if method not in ("gradient", "nelder-mead"):
        raise InputError(f"`method` must be 'gradient' or 'nelder-mead', got {method!r}")
    t0 = time.perf_counter()
    duration = min(horizon or scenario.duration, scenario.duration)
    scn = replace(scenario, law=law, duration=duration)
    gains0 = pack_gains(backstepping, pid, observer)

    def gains_of(theta: FloatArray) -> tuple:
        return unpack_gains(sym.theta_to_gains(np.asarray(theta, dtype=float), gains0, law))

    def run(theta: FloatArray) -> tuple[float, VoyageResult]:
        b, p, o = gains_of(theta)
        res = simulate_voyage(scn, backstepping=b, pid=p, observer=o, progress=False)
        return voyage_cost(res, weights), res

    theta0 = sym.gains_to_theta(gains0, law)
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
        consts = (nominal.X[:, 0], C, scn.speed, np.asarray(scn.current, float), scn.dt, gains0,
                  weights)  # fmt: skip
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
    b1, p1, _ = gains_of(theta)
    return TuningResult(law, method, b1, p1, cost0, cost1, int(res.nit), n_eval,
                        time.perf_counter() - t0, history, sur0, sur1)  # fmt: skip
