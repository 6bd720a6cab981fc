"""The thrusters' capacity on each axis, solved once per thruster set and process."""

from __future__ import annotations

import dataclasses
from collections import OrderedDict

import numpy as np

__all__ = ["thrust_capacity"]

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


def thrust_capacity(thrusters: object = None) -> object:
    """Return the largest pure X, Y and N of a thruster set, all in service.

    Six LPs (``ThrustAllocator(thrusters).capacity()``), solved the first time a set is
    seen and remembered for the process.

    Parameters
    ----------
    thrusters : Azimuths, optional
        The thruster set; default CSAD's.

    Returns
    -------
    Capacity
        ``X_max`` [N], ``Y_max`` [N], ``N_max`` [N m] and their fractions.
    """
    from autovoyage.allocation.azimuth_qp import ThrustAllocator
    from autovoyage.vessel import Azimuths

    thrusters = Azimuths() if thrusters is None else thrusters
    key = _key(thrusters)
    if key not in _SEEN:
        _SEEN[key] = ThrustAllocator(thrusters).capacity()
        while len(_SEEN) > _KEEP:
            _SEEN.popitem(last=False)
    _SEEN.move_to_end(key)
    return _SEEN[key]
