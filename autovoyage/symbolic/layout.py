"""Named layouts of the packed vectors that the closed loop passes around.

The generated C takes and returns flat vectors (CasADi functions have dense inputs); the
meaning of each element is defined here once, and every reader, symbolic or numeric, goes
through the names: ``STATE.get(X, "eta_hat")`` is ``X[6:9]`` on a (51,) vector, rows 6-8 of a
(51, N) trajectory and a CasADi slice of an MX symbol alike.

=========  =======================================================================
layout     fields (size)
=========  =======================================================================
``STATE``  eta (3), nu (3) | eta_hat (3), nu_hat (3), b_hat (3), conf (1) | s, xi (3),
           f_prev (12), alpha_prev (6), f_qp (12), done
``GAINS``  K1 (3), K2 (3), kappa1, mu | Kp, Ki, Kd (3 each) | obs_K2, obs_K3, obs_K4,
           obs_T (3 each), obs_t_resume
``LOG``    tau_commanded (3), tau_produced (3), thrust (6), alpha (6), eta_d (3), v_s,
           s_dot, z1 (3), z2 (3), unmet, tier, dropout, event
=========  =======================================================================

Groups name runs of fields: ``STATE`` has ``x`` = [eta; nu] and ``x_hat`` = [eta_hat; nu_hat;
b_hat; conf] (the observer's state, eq. 8.1-8.4); ``GAINS`` has ``backstepping``, ``pid`` and
``observer``.

Examples
--------
>>> import numpy as np
>>> STATE.slice("eta_hat")
slice(6, 9, None)
>>> X = np.arange(STATE.size, dtype=float)
>>> float(STATE.get(X, "s"))
16.0
>>> LOG.labels[:3]
('tau_X', 'tau_Y', 'tau_N')
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

__all__ = ["GAINS", "LOG", "OBSERVER", "STATE", "TUNED_GAINS", "Field", "Layout"]


@dataclass(frozen=True)
class Field:
    """One named run of elements.

    Parameters
    ----------
    name : str
        Name of the field, as in the thesis where it has one (``eta_hat``, ``b_hat``).
    size : int
        Number of elements.
    labels : tuple of str, optional
        One label per element (CSV column names); default ``name`` for a scalar and
        ``name_1`` ... ``name_n`` otherwise.
    """

    name: str
    size: int = 1
    labels: tuple[str, ...] = ()

    def element_labels(self) -> tuple[str, ...]:
        """Return the labels of the elements.

        Returns
        -------
        tuple of str
            ``size`` labels.
        """
        if self.labels:
            return self.labels
        if self.size == 1:
            return (self.name,)
        return tuple(f"{self.name}_{i}" for i in range(1, self.size + 1))


@dataclass(frozen=True)
class Layout:
    """An ordered set of named fields packed into one vector.

    Parameters
    ----------
    name : str
        What the vector is (used in error messages).
    fields : sequence of Field
        The fields in their order in the vector.
    groups : dict, optional
        Group name -> (first field, last field): a contiguous run of fields.
    """

    name: str
    fields: tuple[Field, ...]
    groups: dict[str, tuple[str, str]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        names = [f.name for f in self.fields]
        if len(set(names) | set(self.groups)) != len(names) + len(self.groups):
            raise ValueError(f"layout {self.name}: repeated field or group names")
        spans, start = {}, 0
        for f in self.fields:
            spans[f.name] = slice(start, start + f.size)
            start += f.size
        for g, (first, last) in self.groups.items():
            spans[g] = slice(spans[first].start, spans[last].stop)
        object.__setattr__(self, "_spans", spans)  # derived once: the layout is frozen

    @property
    def size(self) -> int:
        """Number of elements of the packed vector."""
        return sum(f.size for f in self.fields)

    @property
    def labels(self) -> tuple[str, ...]:
        """One label per element, in order (CSV column names)."""
        return tuple(lab for f in self.fields for lab in f.element_labels())

    def labels_of(self, name: str) -> tuple[str, ...]:
        """Return the element labels of field or group ``name``.

        Parameters
        ----------
        name : str

        Returns
        -------
        tuple of str
        """
        return self.labels[self.slice(name)]

    def slice(self, name: str) -> slice:
        """Return the slice of field or group ``name``.

        Parameters
        ----------
        name : str
            A field or group of this layout.

        Returns
        -------
        slice

        Raises
        ------
        KeyError
            ``name`` is not in this layout.
        """
        spans = self._spans
        if name not in spans:
            raise KeyError(f"{self.name} has no field {name!r}; fields: {list(spans)}")
        return spans[name]

    def index(self, name: str) -> int:
        """Return the index of the scalar field ``name``.

        Parameters
        ----------
        name : str
            A field of size 1.

        Returns
        -------
        int
        """
        sl = self.slice(name)
        if sl.stop - sl.start != 1:
            raise KeyError(f"{self.name}.{name} is not a scalar")
        return sl.start

    def get(self, v: Any, name: str) -> Any:
        """Return field or group ``name`` of ``v`` (rows of a component-major array).

        Parameters
        ----------
        v : numpy array (size,) or (size, N), or casadi SX/MX (size, 1)
            A packed vector or a trajectory of them.
        name : str
            A field or group.

        Returns
        -------
        The elements (rows); a scalar field gives one element, or one row (N,).
        """
        sl = self.slice(name)
        if sl.stop - sl.start == 1:
            return v[sl.start]
        return v[sl]

    def pack(self, **values: Any) -> Any:
        """Pack values by name into one vector; fields left out are zero.

        Parameters
        ----------
        **values
            Field or group name -> value (array-like of its size, or a CasADi expression).

        Returns
        -------
        numpy.ndarray (size,), or a CasADi column if any value is symbolic.
        """
        symbolic = any(isinstance(v, ca.SX | ca.MX) for v in values.values())
        parts: list[Any] = []
        k = 0
        for key, val in sorted(values.items(), key=lambda kv: self.slice(kv[0]).start):
            sl = self.slice(key)
            if sl.start < k:
                raise ValueError(f"{self.name}: {key!r} overlaps another value")
            if sl.start > k:
                parts.append(ca.DM.zeros(sl.start - k) if symbolic else np.zeros(sl.start - k))
            if not symbolic:
                val = np.asarray(val, dtype=float).reshape(-1)
                if val.size != sl.stop - sl.start:
                    raise ValueError(f"{self.name}.{key} needs {sl.stop - sl.start} values, "
                                     f"got {val.size}")  # fmt: skip
            parts.append(val)
            k = sl.stop
        if k < self.size:
            parts.append(ca.DM.zeros(self.size - k) if symbolic else np.zeros(self.size - k))
        return ca.vertcat(*parts) if symbolic else np.concatenate(parts)


def _fields(*spec: tuple[str, int] | tuple[str, int, Sequence[str]]) -> tuple[Field, ...]:
    return tuple(Field(s[0], s[1], tuple(s[2]) if len(s) > 2 else ()) for s in spec)


_XYN = ("X", "Y", "N")

OBSERVER = Layout(
    "OBSERVER",
    _fields(("eta_hat", 3), ("nu_hat", 3), ("b_hat", 3), ("conf", 1)),
)  # fmt: skip
"""The observer's own state (eq. 8.1-8.4): estimates and the measurement confidence c."""

STATE = Layout(
    "STATE",
    _fields(
        ("eta", 3, ("x", "y", "psi")), ("nu", 3, ("u", "v", "r")),
        ("eta_hat", 3, ("x_hat", "y_hat", "psi_hat")), ("nu_hat", 3, ("u_hat", "v_hat", "r_hat")),
        ("b_hat", 3, ("b_hat_X", "b_hat_Y", "b_hat_N")), ("conf", 1),
        ("s", 1), ("xi", 3, ("xi_x", "xi_y", "xi_psi")), ("f_prev", 12), ("alpha_prev", 6),
        ("f_qp", 12), ("done", 1),
    ),
    {"x": ("eta", "nu"), "x_hat": ("eta_hat", "conf")},
)  # fmt: skip
"""Closed-loop state: plant [eta; nu], observer x_hat, path parameter s, PID integral xi, the
applied Cartesian forces (f_x, f_y per thruster) and azimuth angles of the last step, the
allocation's answer of the last step before the azimuth rule (``f_qp``: the next QP's warm
window), and the event flag ``done`` (the step is frozen once the event has happened)."""

GAINS = Layout(
    "GAINS",
    _fields(
        ("K1", 3), ("K2", 3), ("kappa1", 1), ("mu", 1), ("Kp", 3), ("Ki", 3), ("Kd", 3),
        ("obs_K2", 3), ("obs_K3", 3), ("obs_K4", 3), ("obs_T", 3), ("obs_t_resume", 1),
    ),
    {"backstepping": ("K1", "mu"), "pid": ("Kp", "Kd"), "observer": ("obs_K2", "obs_t_resume")},
)  # fmt: skip
"""Gains of both laws and of the observer (diagonals of the gain matrices); the observer's
fields are those of :class:`~autovoyage.control.ObserverGains` with the prefix ``obs_``."""

LOG = Layout(
    "LOG",
    _fields(
        ("tau_commanded", 3, tuple(f"tau_{a}" for a in _XYN)),
        ("tau_produced", 3, tuple(f"tau_prod_{a}" for a in _XYN)),
        ("thrust", 6), ("alpha", 6), ("eta_d", 3, ("x_d", "y_d", "psi_d")), ("v_s", 1),
        ("s_dot", 1), ("z1", 3), ("z2", 3), ("unmet", 1), ("tier", 1), ("dropout", 1),
        ("event", 1),
    ),
)  # fmt: skip
"""Per-step outputs, at the instant the step starts from: the law's demand and what the
actuators produce, thrusters, path point, path speed and s', backstepping errors (zero under
PID), the allocation's unmet fraction and tier, the observer's dropout flag, the event."""

TUNED_GAINS = {"backstepping": ("K1", "K2", "mu"), "pid": ("Kp", "Ki", "Kd")}
"""The gains that tuning varies for each law (kappa1 and the observer's stay as given)."""
