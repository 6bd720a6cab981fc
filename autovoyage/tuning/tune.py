"""Gain tuning by optimisation over the voyages of a set of scenarios.

Cost (:func:`voyage_cost`): J = int w_pos |p - p_d|^2 + w_psi wrap(psi - psi_d)^2 +
w_tau |tau / tau_ref|^2 dt over the first ``horizon`` seconds of a scenario's voyage
(``symbolic.tuning.cost_rate``; defaults w = [1 1/m^2, 1 1/rad^2, 0.1]). Over a set of
scenarios the tuned cost is the **sum** of their J (not the mean), so one scenario weighs in
with its seconds and errors, as its voyage would on its own; a set of one is a single
scenario's J. Gains are tuned as logarithms, so they stay positive definite.

Methods
-------
- ``"gradient"``: L-BFGS-B with exact gradients of a differentiable twin of the closed loop
  (``symbolic.tuning.rollout_cost``: the same law, observer and CSAD model on the path the
  nominal voyage generated, with allocation replaced by a smooth saturation), generated to C
  for the run's horizon and path, one twin per scenario; the optimiser minimises the sum of
  the twins' J with the sum of their gradients. The result is then scored on the true
  voyages.
- ``"nelder-mead"``: scipy's derivative-free simplex directly on the summed voyage cost, every
  evaluation one full generated-C voyage per scenario.

Parallel evaluation
-------------------
Every batch of per-scenario work (the voyages of one cost evaluation, the twins' J and
gradients of one L-BFGS-B step) goes through ``map_fn(func, items)``, the builtin ``map`` by
default. A ``map_fn`` that runs ``func`` elsewhere (``autovoyage.sweep.robust.client_map``:
Dask workers) gives the same result to the last bit: the items and ``func`` are plain,
picklable data and module-level functions, the results come back in the order of the items
and are summed here in that order.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable, Sequence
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
from autovoyage.tuning.command import check_weights
from autovoyage.types import FloatArray

__all__ = ["ScenarioCost", "TuningResult", "tune", "voyage_cost"]

WEIGHTS = (1.0, 1.0, 0.1)

#: ``map_fn(func, items) -> list``: ``func`` applied to every item, results in their order.
MapFunction = Callable[[Callable, Iterable], Iterable]


@dataclass(frozen=True)
class ScenarioCost:
    """One scenario's share of a tuning run's cost.

    Parameters
    ----------
    name : str
        The scenario's ``name``.
    seed : int
        The scenario's ``seed`` (of its measurement noise).
    duration : float
        Seconds of its voyage the cost covers [s]: ``horizon`` or its whole duration.
    cost_before : float
        Its voyage cost J with the gains given.
    cost_after : float
        Its voyage cost J with the gains returned (may exceed ``cost_before``: only the sum
        is bounded).
    surrogate_before : float or None
        Its twin's J with the gains given (gradient method only).
    surrogate_after : float or None
        Its twin's J at the optimiser's result (gradient method only).
    """

    name: str
    seed: int
    duration: float
    cost_before: float
    cost_after: float
    surrogate_before: float | None = None
    surrogate_after: float | None = None


@dataclass(frozen=True)
class TuningResult:
    """Outcome of a tuning run (costs are voyage costs, from the generated-C simulation).

    Costs are summed over the scenarios (see the module docstring); ``scenarios`` holds each
    one's share.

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
        Summed voyage cost J of the gains given.
    cost_after : float
        Summed voyage cost J of the gains returned, never above ``cost_before``.
    iterations : int
        Optimiser iterations.
    evaluations : int
        Evaluations of the summed cost, each one voyage (Nelder-Mead) or one twin rollout
        (gradient) per scenario.
    wall_time_s : float
        Duration of the whole run, voyages included [s].
    history : list of float
        Summed voyage cost before the first iteration and after each.
    surrogate_before : float or None
        The twins' summed J of the gains given (gradient method only).
    surrogate_after : float or None
        The twins' summed J at the optimiser's result (gradient method only).
    backstepping_before : BacksteppingGains
        Backstepping gains the run started from.
    pid_before : PIDGains
        PID gains the run started from.
    scenarios : tuple of ScenarioCost
        Each scenario's costs, in the order given; their sums are the totals above.
    weights : tuple of float
        Cost weights [w_pos (1/m^2), w_psi (1/rad^2), w_tau].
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
    backstepping_before: BacksteppingGains = field(default_factory=BacksteppingGains)
    pid_before: PIDGains = field(default_factory=PIDGains)
    scenarios: tuple[ScenarioCost, ...] = ()
    weights: tuple[float, ...] = WEIGHTS


def voyage_cost(result: VoyageResult, weights: tuple = WEIGHTS) -> float:
    """J of a simulated voyage (see the module docstring).

    Parameters
    ----------
    result : VoyageResult
        The voyage; its whole log is costed.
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


_TWINS: dict[tuple[str, int, int], GeneratedFunction] = {}
_TWIN_LOCK = threading.Lock()  # a twin's buffers are shared: one call at a time per process


def _twin(law: str, steps: int, n_segments: int) -> GeneratedFunction:
    """The twin of that shape, built (or taken from the cache) once per process."""
    key = (law, steps, n_segments)
    if key not in _TWINS:
        _TWINS[key] = _surrogate(law, steps, n_segments)
    return _TWINS[key]


def _twin_call(law: str, steps: int, n_segments: int, theta: FloatArray,
               consts: tuple) -> tuple[float, FloatArray]:  # fmt: skip
    """J and dJ/dtheta of the twin of that shape."""
    with _TWIN_LOCK:
        J, dJ = _twin(law, steps, n_segments)(theta, *consts)
    return float(J[0, 0]), dJ.ravel()


@dataclass(frozen=True)
class _VoyageJob:
    """One scenario's voyage with given gains (an item of ``map_fn``: plain data)."""

    scenario: Scenario
    gains: tuple  # (backstepping, pid, observer)
    weights: tuple
    twin: bool  # also return what the scenario's twin is built from


def _voyage_job(job: _VoyageJob) -> tuple[float, tuple | None]:
    """The voyage's cost J and, if asked, (steps, segments, X0, C) of its twin (None: no
    step, or no path: the own ship held at the start all the time, for a vessel in its way)."""
    b, p, o = job.gains
    r = simulate_voyage(job.scenario, backstepping=b, pid=p, observer=o, progress=False)
    cost = voyage_cost(r, job.weights)
    if not job.twin:
        return cost, None
    steps = r.X.shape[1] - 1
    if steps < 1 or not r.path.segments:
        return cost, None
    C = np.column_stack([seg.c for seg in r.path.segments])
    return cost, (steps, len(r.path.segments), r.X[:, 0].copy(), C)


def _twin_job(job: tuple) -> tuple[float, FloatArray]:
    """An item of ``map_fn``: (law, steps, segments, theta, consts) -> (J, dJ/dtheta)."""
    return _twin_call(*job)


def _scenario_list(scenarios: Scenario | Sequence[Scenario]) -> list[Scenario]:
    if isinstance(scenarios, Scenario):
        scns = [scenarios]
    elif isinstance(scenarios, list | tuple):
        scns = list(scenarios)
    else:
        raise InputError(f"`scenarios` must be a Scenario or a list of them, got "
                         f"{type(scenarios).__name__}")  # fmt: skip
    if not scns:
        raise InputError("`scenarios` is empty; give at least one Scenario")
    for i, s in enumerate(scns):
        if not isinstance(s, Scenario):
            raise InputError(f"`scenarios[{i}]` must be a Scenario, got {type(s).__name__}")
    return scns


def _law_of(scns: list[Scenario], law: str | None) -> str:
    if law is None:
        laws = sorted({s.law for s in scns})
        if len(laws) > 1:
            named = ", ".join(f"{s.name}: {s.law}" for s in scns)
            raise InputError(f"the scenarios' laws differ ({named}); pass `law`")
        law = laws[0]
    if law not in ("backstepping", "pid"):
        raise InputError(f"`law` must be 'backstepping' or 'pid', got {law!r}")
    return law


def tune(
    scenarios: Scenario | Sequence[Scenario], *, law: str | None = None,
    method: str = "gradient", horizon: float | None = None, maxiter: int = 30,
    weights: tuple = WEIGHTS, backstepping: BacksteppingGains | None = None,
    pid: PIDGains | None = None, observer: ObserverGains | None = None,
    map_fn: MapFunction | None = None,
) -> TuningResult:  # fmt: skip
    """Tune the law's gains on the summed cost of ``scenarios`` (each its first ``horizon`` s).

    Parameters
    ----------
    scenarios : Scenario or sequence of Scenario
        The voyages whose summed cost J the gains are tuned on; one Scenario is a set of one.
    law : {"backstepping", "pid"}, optional
        Default: the scenarios' (they must agree); it replaces each scenario's own.
    method : {"gradient", "nelder-mead"}
        L-BFGS-B on the differentiable twins' exact gradient, or Nelder-Mead on the voyages.
    horizon : float, optional
        Seconds of each voyage the cost covers [s]; default each scenario's whole duration.
    maxiter : int
        Optimiser iterations at most (>= 1).
    weights : (3,)
        Cost weights [w_pos, w_psi, w_tau].
    backstepping, pid, observer : gain dataclasses, optional
        Starting gains (the observer's and kappa1 are kept, not tuned).
    map_fn : callable, optional
        ``map_fn(func, items)`` returning ``[func(item) for item in items]`` in order, however
        it computes them (default the builtin ``map``, in this process); every batch of
        voyages and twin evaluations goes through it (see "Parallel evaluation" in the module
        docstring). The result does not depend on it.

    Returns
    -------
    TuningResult
        The gains, never worse on the summed voyage cost than those given, and each
        scenario's costs before and after.

    Raises
    ------
    InputError
        No scenarios, scenarios of different laws and no ``law``, an unknown law or method,
        a ``horizon`` that is not positive or a ``maxiter`` below 1, a ``map_fn`` that is not
        callable.

    Examples
    --------
    >>> from autovoyage.sim.scenario import scenario_from_dict
    >>> a = scenario_from_dict({"voyage": {"start": [0, 0], "goal": [8, 2]},
    ...                         "planner": {"global": False, "cell": [2, 1]}}, name="a")
    >>> b = replace(a, name="b", current=(0.01, 0.0))
    >>> r = tune([a, b], method="nelder-mead", horizon=2.0, maxiter=1)
    >>> [s.name for s in r.scenarios], r.cost_after <= r.cost_before
    (['a', 'b'], True)
    >>> bool(np.isclose(r.cost_before, sum(s.cost_before for s in r.scenarios)))
    True
    >>> tune([], horizon=2.0)
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: `scenarios` is empty; give at least one Scenario
    """
    scns = _scenario_list(scenarios)
    weights = check_weights(weights)
    law = _law_of(scns, law)
    if method not in ("gradient", "nelder-mead"):
        raise InputError(f"`method` must be 'gradient' or 'nelder-mead', got {method!r}")
    if horizon is not None and not (np.isfinite(horizon) and horizon > 0):
        raise InputError(f"`horizon` must be a positive number of seconds, got {horizon!r}")
    if isinstance(maxiter, bool) or not isinstance(maxiter, int | np.integer) or maxiter < 1:
        raise InputError(f"`maxiter` must be an integer >= 1, got {maxiter!r}")
    dt_max = max(s.dt for s in scns)
    if horizon is not None and horizon < 2 * dt_max:
        raise InputError(f"`horizon` {horizon:g} s is shorter than two steps (dt = {dt_max:g} s): "
                         "there is nothing to tune over")  # fmt: skip
    t0 = time.perf_counter()
    scns = [replace(s, law=law, duration=min(horizon or s.duration, s.duration)) for s in scns]
    gains0 = pack_gains(backstepping, pid, observer)
    b0, p0, _ = unpack_gains(gains0)

    def gains_of(theta: FloatArray) -> tuple:
        return unpack_gains(sym.theta_to_gains(np.asarray(theta, dtype=float), gains0, law))

    if map_fn is not None and not callable(map_fn):
        raise InputError(f"`map_fn` must be callable as map_fn(func, items), got "
                         f"{type(map_fn).__name__}")  # fmt: skip
    mapper = map if map_fn is None else map_fn

    def run_all(theta: FloatArray, twin: bool = False) -> tuple[list[float], list]:
        gains = gains_of(theta)
        jobs = [_VoyageJob(s, gains, tuple(weights), twin) for s in scns]
        out = list(mapper(_voyage_job, jobs))
        return [c for c, _ in out], [t for _, t in out]

    def run(theta: FloatArray) -> float:
        return float(sum(run_all(theta)[0]))

    theta0 = sym.gains_to_theta(gains0, law)
    costs0, shapes = run_all(theta0, twin=method == "gradient")
    cost0 = float(sum(costs0))
    history: list[float] = [cost0]
    bounds = [(t - np.log(20.0), t + np.log(20.0)) for t in theta0]
    sur0 = sur1 = None
    per_sur0: list[float | None] = [None] * len(scns)
    per_sur1: list[float | None] = [None] * len(scns)
    if method == "nelder-mead":
        evals = [0]
        lo, hi = [b[0] for b in bounds], [b[1] for b in bounds]

        def f(theta: FloatArray) -> float:
            evals[0] += 1
            return run(np.clip(theta, lo, hi))

        options = {"maxiter": maxiter, "xatol": 1e-3, "fatol": 1e-6 * cost0}
        res = minimize(f, theta0, method="Nelder-Mead", options=options,
                       callback=lambda xk: history.append(f(xk)))  # fmt: skip
        theta, n_eval = np.clip(res.x, lo, hi), evals[0]
    else:
        twins = []  # (steps, segments, consts) per scenario whose nominal voyage took a step
        for s, shape in zip(scns, shapes, strict=True):
            if shape is None:
                twins.append(None)
                continue
            steps, n_seg, X0, C = shape
            consts = (X0, C, s.speed, np.asarray(s.current, float), s.dt, gains0, weights)
            twins.append((steps, n_seg, consts))
            if map_fn is not None:  # build each shape here first: workers sharing the
                with _TWIN_LOCK:  # cache then find it compiled
                    _twin(law, steps, n_seg)
        count = [0]

        def twin_costs(theta: FloatArray) -> tuple[list[float | None], FloatArray]:
            jobs = [(law, t[0], t[1], np.asarray(theta, dtype=float), t[2])
                    for t in twins if t is not None]  # fmt: skip
            answers = iter(list(mapper(_twin_job, jobs)))
            Js: list[float | None] = []
            grad = np.zeros(theta0.size)
            for twin in twins:
                if twin is None:
                    Js.append(None)
                    continue
                J, dJ = next(answers)
                Js.append(J)
                grad += dJ
            return Js, grad

        def fg(theta: FloatArray) -> tuple[float, FloatArray]:
            count[0] += 1
            Js, grad = twin_costs(theta)
            return float(sum(J for J in Js if J is not None)), grad

        per_sur0 = twin_costs(theta0)[0]
        sur0 = float(sum(J for J in per_sur0 if J is not None))
        res = minimize(fg, theta0, jac=True, method="L-BFGS-B", bounds=bounds,
                       callback=lambda xk: history.append(run(xk)),
                       options={"maxiter": maxiter})  # fmt: skip
        theta, n_eval, sur1 = res.x, count[0], float(res.fun)
        per_sur1 = twin_costs(theta)[0]
    costs1 = run_all(theta)[0]
    if sum(costs1) > cost0:  # never hand back gains that do worse on the voyages themselves
        theta, costs1 = theta0, costs0
    b1, p1, _ = gains_of(theta)
    shares = tuple(
        ScenarioCost(s.name, s.seed, s.duration, c0, c1, j0, j1)
        for s, c0, c1, j0, j1 in zip(scns, costs0, costs1, per_sur0, per_sur1, strict=True)
    )
    return TuningResult(
        law=law, method=method, backstepping=b1, pid=p1, cost_before=cost0,
        cost_after=float(sum(costs1)), iterations=int(res.nit), evaluations=n_eval,
        wall_time_s=time.perf_counter() - t0, history=history, surrogate_before=sur0,
        surrogate_after=sur1, backstepping_before=b0, pid_before=p0, scenarios=shares,
        weights=tuple(float(w) for w in weights),
    )  # fmt: skip
