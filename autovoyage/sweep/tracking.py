"""Tracking sweeps: the path-following validation of the control laws as the runs of a sweep.

A sweep file with ``[sweep] tracking = {...}`` instead of ``scenario`` runs
:func:`~autovoyage.sim.tracking.simulate_tracking` (the reference loop that verifies the laws:
a given path, a chosen plant, exact or observer feedback, a bias or current, dropouts) once
per run, through the same machinery (tasks on Dask, resumable rows, one results table):

.. code-block:: toml

    [sweep]
    samples = 20
    [sweep.tracking]                     # a table (an inline one must be on one line)
    waypoints = [[0, 0], [6, 1], [10, 5]]
    x0 = [0.3, -0.3, 0.4, 0, 0, 0]
    duration = 120
    [sweep.uniform]
    "tracking.bias" = [[-0.3, -0.3, 0.0], [0.3, 0.3, 0.0]]   # N, N, N m (NED)
    [sweep.grid]
    "tracking.law" = ["backstepping", "pid"]

The ``tracking`` table takes ``waypoints`` ((n, 2) [m], n >= 2; required), ``lam`` and
``lam_rule`` (of :func:`~autovoyage.pathgen.generate_path`; default 1.0, "chord"),
``heading`` (initial heading of the path [rad]; default 0), ``x0`` ([eta; nu], default 0),
``law`` ("backstepping" or "pid"), ``plant`` ("design" or "maneuvering"), ``observer``
(true: the default observer gains; default false, exact feedback), ``bias`` (3,),
``current`` (2,) [m/s], ``dropouts`` ([[t0, t1], ...] [s]), ``u_d`` [m/s], ``dt`` and
``duration`` [s] (:class:`~autovoyage.sim.tracking.TrackingConfig`); the keys to vary are
``tracking.<key>`` (``tracking.x0[2]`` for one element). A gains file applies as in any sweep.

Each row holds the figures the validation checks: ``tracking.final_position_error_m`` and
``tracking.max_position_error_m`` (|p - p_d| at the end and over the second half),
``tracking.final_heading_error_rad``, ``tracking.rms_position_error_m``,
``tracking.z1_ratio`` (|z1| at the end over |z1| at the start; backstepping),
``tracking.s_dot_error`` (|s_dot - v_s| at the end, the dynamic task), ``tracking.s_final``,
``tracking.bias_error`` (|b_hat - b| / |b| at the end; observer on the design plant),
``tracking.max_tau_N`` and ``reached`` (true when the final position error is below
``tolerance``, default 0.05 m, and nothing is non-finite).
"""

from __future__ import annotations

import math
from typing import Any

from autovoyage.errors import InputError

__all__ = ["TRACKING_KEYS", "run_tracking", "tracking_setup"]

#: The keys of ``[sweep] tracking``.
TRACKING_KEYS = ("waypoints", "lam", "lam_rule", "heading", "x0", "law", "plant", "observer",
                 "bias", "current", "dropouts", "u_d", "dt", "duration", "tolerance")


def _real(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"`tracking.{key}` must be a finite number, got {value!r}")
    return float(value)


def _vector(value: Any, key: str, n: int) -> tuple[float, ...]:
    if not isinstance(value, list | tuple) or len(value) != n:
        raise InputError(f"`tracking.{key}` must be {n} numbers, got {value!r}")
    return tuple(_real(v, f"{key}[{i}]") for i, v in enumerate(value))


def tracking_setup(document: dict[str, Any], gains: dict | None = None) -> tuple:
    """Validate a tracking run's document into ``(path, x0, config, tolerance)``.

    Parameters
    ----------
    document : dict
        ``{"tracking": {...}}`` (the module docstring).
    gains : dict, optional
        ``backstepping``, ``pid`` and ``observer`` gains of the run.

    Returns
    -------
    tuple
        The :class:`~autovoyage.pathgen.StepwisePath`, x0 (6,), the
        :class:`~autovoyage.sim.tracking.TrackingConfig` and the tolerance [m].

    Raises
    ------
    InputError
        An unknown key or a bad value, naming ``tracking.<key>``.
    """
    import numpy as np

    from autovoyage.control import ObserverGains
    from autovoyage.pathgen import generate_path
    from autovoyage.sim.tracking import TrackingConfig

    t = document.get("tracking")
    if not isinstance(t, dict):
        raise InputError(f"`sweep.tracking` must be a table, got {t!r}")
    unknown = sorted(set(t) - set(TRACKING_KEYS))
    if unknown:
        raise InputError(f"unknown key `tracking.{unknown[0]}`; it takes {list(TRACKING_KEYS)}")
    wps = t.get("waypoints")
    if not isinstance(wps, list) or len(wps) < 2:
        raise InputError(f"`tracking.waypoints` must list 2 or more [x, y] points, got {wps!r}")
    points = np.array([_vector(p, f"waypoints[{i}]", 2) for i, p in enumerate(wps)])
    lam = _real(t.get("lam", 1.0), "lam")
    rule = t.get("lam_rule", "chord")
    if rule not in ("chord", "fixed"):
        raise InputError(f"`tracking.lam_rule` must be 'chord' or 'fixed', got {rule!r}")
    heading = _real(t.get("heading", 0.0), "heading")
    x0 = _vector(t.get("x0", [0.0] * 6), "x0", 6)
    observer = t.get("observer", False)
    if not isinstance(observer, bool):
        raise InputError(f"`tracking.observer` must be true or false, got {observer!r}")
    dropouts = t.get("dropouts", [])
    if not isinstance(dropouts, list):
        raise InputError(f"`tracking.dropouts` must be [[t0, t1], ...], got {dropouts!r}")
    windows = tuple(_vector(w, f"dropouts[{i}]", 2) for i, w in enumerate(dropouts))
    tolerance = _real(t.get("tolerance", 0.05), "tolerance")
    g = gains or {}
    kw: dict[str, Any] = {k: g[k] for k in ("backstepping", "pid") if g.get(k) is not None}
    if observer:
        kw["observer"] = g.get("observer") or ObserverGains()
    for key in ("law", "plant"):
        if key in t:
            if not isinstance(t[key], str):
                raise InputError(f"`tracking.{key}` must be a string, got {t[key]!r}")
            kw[key] = t[key]
    if "bias" in t:
        kw["bias"] = _vector(t["bias"], "bias", 3)
    if "current" in t:
        kw["current"] = _vector(t["current"], "current", 2)
    for key in ("u_d", "dt", "duration"):
        if key in t:
            kw[key] = _real(t[key], key)
    try:
        config = TrackingConfig(dropouts=windows, **kw)
        path = generate_path(points, lam=lam, lam_rule=rule, heading=heading)
    except InputError as exc:
        raise InputError(f"`sweep.tracking`: {exc}") from None
    if config.duration / config.dt > 2e6:
        raise InputError(f"`tracking.duration` / `tracking.dt` = {config.duration / config.dt:.3g}"
                         " steps is more than 2e6")  # fmt: skip
    return path, np.array(x0), config, tolerance


def run_tracking(document: dict[str, Any], gains: dict | None = None) -> dict[str, Any]:
    """Run one tracking validation and return its row's figures (the module docstring).

    Parameters
    ----------
    document : dict
        ``{"tracking": {...}}``.
    gains : dict, optional
        The run's gains.

    Returns
    -------
    dict
        ``reached``, ``reason``, ``sim_time_s`` and the ``tracking.*`` figures.
    """
    import numpy as np

    from autovoyage.sim.tracking import simulate_tracking

    path, x0, config, tolerance = tracking_setup(document, gains)
    r = simulate_tracking(path, x0, config)
    err = np.linalg.norm(r.eta[:2] - r.eta_d[:2], axis=0)
    dpsi = np.angle(np.exp(1j * (r.eta[2] - r.eta_d[2])))
    half = r.t >= r.t[-1] / 2
    out: dict[str, Any] = {
        "tracking.final_position_error_m": float(err[-1]),
        "tracking.max_position_error_m": float(np.max(err[half])),
        "tracking.rms_position_error_m": float(np.sqrt(np.mean(err**2))),
        "tracking.final_heading_error_rad": float(abs(dpsi[-1])),
        "tracking.s_dot_error": float(abs(r.s_dot[-1] - r.v_s[-1])),
        "tracking.s_final": float(r.s[-1]),
        "tracking.max_tau_N": float(np.max(np.abs(r.tau[:2]))),
        "tracking.z1_ratio": None, "tracking.bias_error": None,
    }  # fmt: skip
    if config.law == "backstepping":
        z = np.linalg.norm(r.z1, axis=0)
        out["tracking.z1_ratio"] = float(z[-1] / z[0]) if z[0] > 0 else None
    b = np.asarray(config.bias, dtype=float)
    if config.observer is not None and config.plant == "design" and np.linalg.norm(b) > 0:
        out["tracking.bias_error"] = float(np.linalg.norm(r.b_hat[:, -1] - b) / np.linalg.norm(b))
    finite = all(v is None or math.isfinite(v) for v in out.values())
    out = {k: (v if v is None or math.isfinite(v) else None) for k, v in out.items()}
    ok = finite and err[-1] < tolerance
    reason = "tracked" if ok else ("diverged" if not finite else
                                   f"final position error {err[-1]:.3g} m >= {tolerance:g} m")
    return {"reached": bool(ok), "reason": reason, "sim_time_s": float(r.t[-1]), **out}
