"""The thrusters' capacity on each axis: six LPs, solved once per thruster set and process.

The LPs need no QP solver and no sparse matrices (the allocation QP is not built): the
force map B and the polygons' facets of :mod:`autovoyage.allocation.qp`, solved by HiGHS
(:mod:`autovoyage.lp`), so that a voyage's speed limits cost no scipy import.
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict

import numpy as np

from autovoyage.allocation.qp import AllocationWeights, force_map, polygon_facets
from autovoyage.lp import solve_lp
from autovoyage.types import FloatArray

__all__ = ["axis_extremes", "thrust_capacity"]

_SEEN: OrderedDict[tuple, object] = OrderedDict()
_KEEP = 16  # thruster sets remembered (a sweep over thruster data keeps the last ones)


def _key(thrusters: object) -> tuple:
    """The thruster set's data as a hashable value (arrays by dtype, shape and bytes)."""
    items = []
    for f in dataclasses.fields(thrusters):
        v = getattr(thrusters, f.name)
        if isinstance(v, np.ndarray):
            a = np.ascontiguousarray(v)
            v = (a.dtype.str, a.shape, a.tobytes())
        items.append((f.name, v))
    return tuple(items)


def axis_extremes(thrusters: object, weights: AllocationWeights, in_service: np.ndarray
                  ) -> FloatArray:  # fmt: skip
    """The largest pure X, Y and N the thrusters in service give: one LP per axis and sign.

    Each maximises (or minimises) one component of B f with the two others zero, every
    thruster's force f_i inside its polygon (radius ``weights.polygon_radius``, 0 for one out
    of service), and keeps the smaller of the two magnitudes.

    Parameters
    ----------
    thrusters : Azimuths
        The thruster set.
    weights : AllocationWeights
        Its polygons (``polygon_sides``, ``polygon_radius``).
    in_service : ndarray of bool, shape (n,)
        Which thrusters produce force.

    Returns
    -------
    ndarray, shape (3,)
        [X_max (N), Y_max (N), N_max (N m)].
    """
    n, m = thrusters.count, weights.polygon_sides
    B, scale = force_map(thrusters)
    A_ub = np.kron(np.eye(n), polygon_facets(m))  # each thruster's m-gon
    b_ub = np.repeat(np.where(np.asarray(in_service, dtype=bool), weights.polygon_radius, 0.0), m)
    extremes = []
    for j in range(3):
        others = [k for k in range(3) if k != j]
        best = np.inf
        for sign in (1.0, -1.0):
            res = solve_lp(-sign * B[j], A_ub, b_ub, B[others], np.zeros(2), lower=-np.inf,
                           upper=np.inf)  # fmt: skip
            best = min(best, -res.fun if res.optimal else 0.0)
        extremes.append(best * scale[j])
    return np.array(extremes)


def thrust_capacity(thrusters: object = None) -> object:
    """Return the largest pure X, Y and N of a thruster set, all in service.

    Six LPs (:func:`axis_extremes`, the same as ``ThrustAllocator(thrusters).capacity()``),
    solved the first time a set is seen and remembered for the process.

    Parameters
    ----------
    thrusters : Azimuths, optional
        The thruster set; default CSAD's.

    Returns
    -------
    Capacity
        ``X_max`` [N], ``Y_max`` [N], ``N_max`` [N m] and their fractions.
    """
    from autovoyage.allocation.azimuth_qp import Capacity
    from autovoyage.vessel import Azimuths

    thrusters = Azimuths() if thrusters is None else thrusters
    key = _key(thrusters)
    if key not in _SEEN:
        extremes = axis_extremes(thrusters, AllocationWeights(), np.ones(thrusters.count, bool))
        fraction = np.divide(extremes, extremes, out=np.zeros(3), where=extremes > 0)
        _SEEN[key] = Capacity(*extremes, fraction=fraction)
        while len(_SEEN) > _KEEP:
            _SEEN.popitem(last=False)
    _SEEN.move_to_end(key)
    return _SEEN[key]
