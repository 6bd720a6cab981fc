"""Froude scaling: a full-scale chart sailed by the 1:scale model, and its figures back.

Froude similarity keeps U / sqrt(g L) equal between model and ship, so with the length ratio
``scale`` = L_ship / L_model (90 for CSAD, the 1:90 model of a supply vessel; thesis ch. 2):

* lengths divide by ``scale``,
* speeds by ``sqrt(scale)``,
* times by ``sqrt(scale)``,
* forces by ``scale**3`` and moments by ``scale**4`` (the same water density; salt against
  fresh water, 1025 / 1000, is left out),
* angles, rates of turn times the time scale, and ratios are kept.

``[map] scale = 90`` in a scenario says the chart (``[map] file``) is full scale: the map is
divided by the scale (:func:`model_scale_map`) and, on a geographic chart, ``[voyage] start``
and ``goal`` are [lon, lat] (:func:`model_scale_point`). Every other length of the scenario
is already at model scale. :func:`full_scale_figures` turns a voyage's summary back into
full-scale figures, with the scale stated.

Examples
--------
>>> to_model(20_000.0, "length", 90.0)  # a 20 km transit is 222 m in the basin
222.22222222222223
>>> round(to_full(0.1, "speed", 90.0), 3)  # 0.1 m/s in the basin is 0.95 m/s (1.8 kn)
0.949
>>> to_model(1.0, "mass", 90.0)
Traceback (most recent call last):
...
autovoyage.errors.InputError: `quantity` must be one of ['angle', 'force', 'length', \
'moment', 'speed', 'time'], got 'mass'
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry import Polygon

from autovoyage.errors import InputError
from autovoyage.inputs import real, show
from autovoyage.planning.global_.maps import Map
from autovoyage.types import FloatArray

__all__ = [
    "CSAD_SCALE",
    "MAX_SCALE",
    "check_scale",
    "full_scale_figures",
    "model_scale_map",
    "model_scale_point",
    "to_full",
    "to_model",
]

CSAD_SCALE = 90.0  # [-] CSAD is a 1:90 model (thesis ch. 2)
MAX_SCALE = 1000.0  # [-] largest accepted scale: a 1:1000 model of a ship is a few cm long

# exponent of the scale in (full-scale value) / (model-scale value), Froude similarity
_EXPONENT = {"length": 1.0, "speed": 0.5, "time": 0.5, "force": 3.0, "moment": 4.0,
             "angle": 0.0}  # fmt: skip


def check_scale(value: object, key: str = "scale") -> float:
    """Return ``value`` as a Froude scale: a real number in [1, :data:`MAX_SCALE`].

    Parameters
    ----------
    value : object
        The scale L_ship / L_model [-].
    key : str, optional
        Name of the key in messages (``map.scale`` for a scenario file).

    Returns
    -------
    float

    Raises
    ------
    InputError
        Not a real number, or outside [1, MAX_SCALE] (a scale below 1 would sail a model
        larger than the chart's ship).

    Examples
    --------
    >>> check_scale(90)
    90.0
    >>> check_scale(0.5, "map.scale")
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: `map.scale` must be >= 1, got 0.5
    """
    return real(value, key, lo=1.0, hi=MAX_SCALE)


def _exponent(quantity: str) -> float:
    if quantity not in _EXPONENT:
        raise InputError(f"`quantity` must be one of {sorted(_EXPONENT)}, got {show(quantity)}")
    return _EXPONENT[quantity]


def to_model(value: float | FloatArray, quantity: str, scale: float) -> float | FloatArray:
    """Map a full-scale value to model scale (Froude similarity).

    Parameters
    ----------
    value : float or ndarray
        The full-scale value, SI (m, m/s, s, N, N m, rad).
    quantity : {"length", "speed", "time", "force", "moment", "angle"}
        What it is.
    scale : float
        L_ship / L_model [-].

    Returns
    -------
    float or ndarray
        ``value / scale**k``, k = 1, 1/2, 1/2, 3, 4, 0.
    """
    return value / check_scale(scale) ** _exponent(quantity)


def to_full(value: float | FloatArray, quantity: str, scale: float) -> float | FloatArray:
    """Map a model-scale value to full scale, the inverse of :func:`to_model`.

    Parameters
    ----------
    value : float or ndarray
        The model-scale value, SI.
    quantity : {"length", "speed", "time", "force", "moment", "angle"}
        What it is.
    scale : float
        L_ship / L_model [-].

    Returns
    -------
    float or ndarray
        ``value * scale**k``.
    """
    return value * check_scale(scale) ** _exponent(quantity)


def model_scale_map(world: Map, scale: float) -> Map:
    """Return the full-scale ``world`` divided by ``scale`` about its origin.

    Parameters
    ----------
    world : Map
        The chart in local NED metres at full scale (a geographic map's origin is its
        projection's centre).
    scale : float
        L_ship / L_model [-].

    Returns
    -------
    Map
        Boundary, holes and obstacles with every coordinate divided by ``scale`` [m, model
        scale]; no projection (the projection maps lon/lat to full-scale metres: use
        :func:`model_scale_point` for points).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> small = model_scale_map(Map(box(-900, -900, 900, 900), (box(0, 0, 90, 180),)), 90)
    >>> small.boundary.bounds, small.obstacles[0].bounds
    ((-10.0, -10.0, 10.0, 10.0), (0.0, 0.0, 1.0, 2.0))
    """
    if not isinstance(world, Map):
        raise InputError(f"`world` must be a Map, got {show(world)}")
    s = check_scale(scale)

    def shrink(poly: Polygon) -> Polygon:
        return shapely.transform(poly, lambda xy: xy / s)

    return Map(shrink(world.boundary), tuple(shrink(o) for o in world.obstacles))


def model_scale_point(point: object, key: str, world: Map, scale: float) -> tuple[float, float]:
    """Return a point of the full-scale ``world`` at model scale [m, NED].

    Parameters
    ----------
    point : (2,)
        On a geographic chart (``world.projection`` set) [lon, lat] [deg], WGS 84; on a map
        in local metres, already at model scale [m] (every length of a scenario but the
        chart's is), returned as it is.
    key : str
        The key in messages (``voyage.start``).
    world : Map
        The full-scale chart.
    scale : float
        L_ship / L_model [-].

    Returns
    -------
    tuple of float
        (x_north, y_east) [m] at model scale.

    Raises
    ------
    InputError
        On a geographic chart, a point that is not [lon, lat] (longitude in [-180, 180],
        latitude in [-90, 90]).
    """
    s = check_scale(scale)
    x, y = (float(v) for v in point)  # type: ignore[attr-defined]
    if world.projection is None:
        return x, y
    if not (-180.0 <= x <= 180.0 and -90.0 <= y <= 90.0):
        raise InputError(
            f"`{key}` = {show(list(point))} is not [longitude, latitude]: on a geographic "  # type: ignore[call-overload]
            "chart with `map.scale` the start and goal are [lon, lat] in degrees"
        )
    ned = np.asarray(world.projection.to_ned(np.array([[x, y]])), dtype=float).reshape(2)
    return float(ned[0] / s), float(ned[1] / s)


# summary.json figures by their unit suffix: the quantity each one is
_SUFFIX = (("_m", "length"), ("_s", "time"), ("_m_s", "speed"), ("_N", "force"),
           ("_Nm", "moment"), ("_rad", "angle"))  # fmt: skip
_NOT_SCALED = {"wall_time_s"}  # the computer's time, not the voyage's


def full_scale_figures(summary: dict, scale: float) -> dict[str, object]:
    """Return the full-scale equivalents of a voyage summary's model-scale figures.

    Parameters
    ----------
    summary : dict
        The model-scale summary (:func:`~autovoyage.sim.report.summarize`); each figure is
        recognised by its unit suffix (``_m`` lengths, ``_s`` times, ``_m_s`` speeds, ``_N``
        forces, ``_Nm`` moments, ``_rad`` angles), nested tables included. Figures without
        a unit suffix and ``wall_time_s`` are left out.
    scale : float
        L_ship / L_model [-].

    Returns
    -------
    dict
        ``scale`` and ``similarity`` (what was scaled how), then each recognised figure at
        full scale under its own key (None stays None), nested as in ``summary``.

    Examples
    --------
    >>> full = full_scale_figures({"sim_time_s": 100.0, "path_length_m": 2.5,
    ...     "wall_time_s": 3.0, "steps": 5, "allocation": {"limit_N": 1.0}}, 90)
    >>> full["path_length_m"], round(full["sim_time_s"], 1), full["allocation"]["limit_N"]
    (225.0, 948.7, 729000.0)
    >>> "wall_time_s" in full, "steps" in full
    (False, False)
    """
    s = check_scale(scale)
    if not isinstance(summary, dict):
        raise InputError(f"`summary` must be a dict, got {show(summary)}")
    out: dict[str, object] = {
        "scale": s,
        "similarity": (f"Froude, 1:{s:g}: lengths x {s:g}, speeds and times x sqrt({s:g}) = "
                       f"{math.sqrt(s):.4g}, forces x {s:g}^3, moments x {s:g}^4, angles "
                       "kept"),  # fmt: skip
    }
    out.update(_scaled(summary, s))
    return out


def _scaled(table: dict, s: float) -> dict[str, object]:
    out: dict[str, object] = {}
    for key, value in table.items():
        if isinstance(value, dict):
            inner = _scaled(value, s)
            if inner:
                out[key] = inner
            continue
        if not isinstance(key, str) or key in _NOT_SCALED:
            continue
        # the longest matching suffix decides (``_m_s`` is a speed, not a time)
        match = max((suf for suf in _SUFFIX if key.endswith(suf[0])), key=lambda m: len(m[0]),
                    default=None)  # fmt: skip
        if match is None:
            continue
        if value is None:
            out[key] = None
        elif isinstance(value, int | float) and not isinstance(value, bool):
            out[key] = float(value) * s ** _EXPONENT[match[1]]
    return out
