"""Controller and observer gains: frozen dataclasses with thesis defaults.

They are read from and written to TOML, one table each (``[backstepping]``, ``[pid]``,
``[observer]``) of one file.
"""

from __future__ import annotations

import numbers
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any, Self

import numpy as np
import tomli_w

from autovoyage.errors import InputError
from autovoyage.inputs import load_toml, real, show, suggest
from autovoyage.symbolic.layout import GAINS
from autovoyage.types import FloatArray
from autovoyage.vessel import CSADParameters

__all__ = [
    "GAIN_MAX",
    "BacksteppingGains",
    "ObserverGains",
    "PIDGains",
    "pack_gains",
    "read_gains",
    "unpack_gains",
    "write_gains",
]


# Largest gain in any unit. The thesis' largest is K2 = 99.6 N s/m and the bias time
# constants T are 1000 s; `autovoyage tune` searches within a factor 20 of its start. A gain
# of 1e6 (T = 1e6 s: 11 days, a constant bias over any voyage) is far beyond what a 50 Hz
# loop can use; larger ones are typos or overflow, and the loop would diverge at once.
GAIN_MAX = 1e6


def _vector3(value: object, name: str, *, positive: bool = True) -> tuple[float, float, float]:
    items = value.tolist() if isinstance(value, np.ndarray) else value
    if (not isinstance(items, list | tuple) or len(items) != 3
            or not all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in items)
            or not all(np.isfinite(float(v)) for v in items)):  # fmt: skip
        raise InputError(f"gain `{name}` must be 3 finite numbers (a diagonal), got "
                         f"{show(value)}")  # fmt: skip
    arr = np.array([float(v) for v in items])
    if positive and not np.all(arr > 0):
        raise InputError(f"gain `{name}` must be positive definite (all > 0), got {arr.tolist()}")
    if np.any(np.abs(arr) > GAIN_MAX):
        raise InputError(f"gain `{name}` must be at most {GAIN_MAX:g}, got {arr.tolist()}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _scalar(value: object, name: str, *, positive: bool = False) -> float:
    """A scalar gain: a finite real >= 0 (> 0 with ``positive``), not a bool or a string."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if ok:
        x = float(value)
        ok = bool(np.isfinite(x)) and (x > 0 if positive else x >= 0) and x <= GAIN_MAX
    if not ok:
        bound = ("positive" if positive else ">= 0") + f" and <= {GAIN_MAX:g}"
        raise InputError(f"gain `{name}` must be {bound} (a finite number), got {show(value)}")
    return x


class _Gains:
    """TOML round trip shared by the gain dataclasses (fields are floats or 3-tuples)."""

    TABLE = ""

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Self:
        """Build from a TOML table; unknown keys are an error that names them."""
        known = {f.name for f in fields(cls)}  # type: ignore[arg-type]
        if not isinstance(data, dict):
            raise InputError(f"[{cls.TABLE}] must be a table, got {show(data)}")
        unknown = sorted(set(data) - known, key=str)
        if unknown:
            raise InputError(
                f"unknown key(s) {unknown} in [{cls.TABLE}]{suggest(unknown[0], known)}; "
                f"expected some of {sorted(known)}"
            )
        return cls(**data)

    @classmethod
    def from_toml(cls, path: Path | str) -> Self:
        """Read the ``[TABLE]`` of a gains file (defaults for keys it leaves out)."""
        return read_gains(path, cls)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict for TOML (tuples as lists)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


@dataclass(frozen=True)
class BacksteppingGains(_Gains):
    """Gains of the backstepping maneuvering law (ch. 8.2); thesis values (ch. 9) by default.

    Parameters
    ----------
    K1 : tuple of 3 float
        Diagonal of K1 = K1' > 0, eq. 8.10 [1/s].
    K2 : tuple of 3 float
        Diagonal of K2 = K2' > 0, eq. 8.34 [N s/m, N s/m, N m s].
    kappa1 : float
        Young's-inequality weight of eq. 8.13, >= 0 (the thesis uses 0).
    mu : float
        Gain of the unit-tangent gradient update law, eq. 8.19, >= 0.
    """

    TABLE = "backstepping"
    K1: tuple[float, float, float] = (0.05, 0.05, 0.035)
    K2: tuple[float, float, float] = (99.6, 99.6, 24.9)
    kappa1: float = 0.0
    mu: float = 0.2

    def __post_init__(self) -> None:
        object.__setattr__(self, "K1", _vector3(self.K1, "K1"))
        object.__setattr__(self, "K2", _vector3(self.K2, "K2"))
        for name in ("kappa1", "mu"):
            object.__setattr__(self, name, _scalar(getattr(self, name), name))


@dataclass(frozen=True)
class PIDGains(_Gains):
    """Gains of the PID tracking law (eq. 8.46-8.48), per axis of the M-normalised loop.

    The thesis gives no values (they were tuned in the lab). Default: tuned by ``autovoyage
    tune`` on the four thesis scenarios and random voyages 0-7 (first 300 s of each), cost
    weights 1 1 0.3, and rounded to 4 digits; the command and the run are in
    ``tuning/pid/tuning.json``, the validation on voyages not tuned on in
    ``tuning/README.md``. ``Ki`` ends on the lower edge of the tuner's box (1/20 of its
    start): over those voyages integral action does not lower the cost, and a constant load
    is held mostly by ``Kp``. The defaults before (issue 12, item 4) were the rule of
    :meth:`from_bandwidth` with omega = 0.2 rad/s: Kp = 0.12, Ki = 0.008, Kd = 0.6 on every
    axis.

    Parameters
    ----------
    Kp : tuple of 3 float
        Diagonal of the proportional gain on the position error, eq. 8.47 [1/s^2].
    Ki : tuple of 3 float
        Diagonal of the integral gain on xi, the integrated position error [1/s^3].
    Kd : tuple of 3 float
        Diagonal of the derivative gain on the body-frame velocity error [1/s].
    """

    TABLE = "pid"
    # tuning/pid/tuning.json, "gains_after" (4 digits)
    Kp: tuple[float, float, float] = (0.1396, 0.3025, 0.2176)
    Ki: tuple[float, float, float] = (0.0004, 0.0004, 0.0004)
    Kd: tuple[float, float, float] = (0.5316, 0.287, 1.247)

    def __post_init__(self) -> None:
        for name in ("Kp", "Ki", "Kd"):
            object.__setattr__(self, name, _vector3(getattr(self, name), name))

    @classmethod
    def from_bandwidth(cls, omega: float) -> PIDGains:
        """Return the gains with a triple pole at -omega in each axis.

        (s + w)^3 = s^3 + 3w s^2 + 3w^2 s + w^3, so Kd = 3w, Kp = 3w^2 and Ki = w^3.

        Parameters
        ----------
        omega : float
            Closed-loop bandwidth w, the same for surge, sway and yaw [rad/s], > 0.

        Returns
        -------
        PIDGains
            Equal gains on all three axes.

        Raises
        ------
        InputError
            ``omega`` is not positive and finite.
        """
        omega = real(omega, "omega", lo=0, lo_open=True, unit="rad/s")
        return cls(Kp=(3 * omega**2,) * 3, Ki=(omega**3,) * 3, Kd=(3 * omega,) * 3)


def _observer_rule(omega: float, params: CSADParameters | None = None) -> tuple[tuple, ...]:
    """(K2, K3, K4) placing each axis' error dynamics at a triple pole -omega; see below."""
    omega = real(omega, "omega", lo=0, lo_open=True, unit="rad/s")
    if params is not None and not isinstance(params, CSADParameters):
        raise InputError(f"`params` must be CSADParameters, got {show(params)}")
    p = params or CSADParameters()
    m, d = np.diag(p.M()), np.diag(p.D())
    k2 = 3 * omega - d / m
    k4 = 3 * m * omega**2 - d * k2
    k3 = m * omega**3
    return tuple(map(float, k2)), tuple(map(float, k3)), tuple(map(float, k4))


_OBSERVER_DEFAULT = _observer_rule(0.5)


@dataclass(frozen=True)
class ObserverGains(_Gains):
    """Gains of the passive observer, eq. 8.1-8.3. Default: :meth:`from_bandwidth` (0.5 rad/s).

    Parameters
    ----------
    K2 : tuple of 3 float
        Injection of the innovation y~ into eta_hat', eq. 8.1 [1/s].
    K3 : tuple of 3 float
        Injection into the bias estimate b_hat', eq. 8.2 [N/(m s)].
    K4 : tuple of 3 float
        Injection into M nu_hat', eq. 8.3 [N/m].
    T : tuple of 3 float
        Bias time constants of eq. 8.2 [s].
    t_resume : float
        Time constant [s] with which measurements regain full weight after a dropout.
    """

    TABLE = "observer"
    K2: tuple[float, float, float] = _OBSERVER_DEFAULT[0]
    K3: tuple[float, float, float] = _OBSERVER_DEFAULT[1]
    K4: tuple[float, float, float] = _OBSERVER_DEFAULT[2]
    T: tuple[float, float, float] = (1000.0, 1000.0, 1000.0)
    t_resume: float = 2.0

    def __post_init__(self) -> None:
        for name in ("K2", "K3", "K4", "T"):
            object.__setattr__(self, name, _vector3(getattr(self, name), name))
        object.__setattr__(self, "t_resume", _scalar(self.t_resume, "t_resume", positive=True))

    @classmethod
    def from_bandwidth(
        cls, omega: float = 0.5, params: CSADParameters | None = None, *, T: float = 1000.0
    ) -> ObserverGains:
        """Place the error dynamics of each axis at a triple pole -omega (rad/s).

        Per axis, with m and d the diagonals of M and D and T -> infinity, the linearised
        error dynamics (psi frozen) have the characteristic polynomial
        m s^3 + (m k2 + d) s^2 + (d k2 + k4) s + k3; matching m (s + omega)^3 gives
        k2 = 3 omega - d/m, k4 = 3 m omega^2 - d k2, k3 = m omega^3. This meets the passivity
        conditions of Fossen and Strand (1999), 1/T << K3/K4 < K2 (here K3/K4 = omega/3
        roughly, K2 = 3 omega), which ``notebooks/03_observer.py`` checks.

        Parameters
        ----------
        omega : float
            Pole of the error dynamics [rad/s], > 0.
        params : CSADParameters, optional
            The vessel whose M and D diagonals enter the rule; CSAD's by default.
        T : float
            Bias time constant of all three axes [s].

        Returns
        -------
        ObserverGains
            K2, K3 and K4 by the rule above, ``t_resume`` at its default.

        Raises
        ------
        InputError
            ``omega`` is not positive and finite.
        """
        k2, k3, k4 = _observer_rule(omega, params)
        T = real(T, "T", lo=0, lo_open=True, unit="s")
        return cls(K2=k2, K3=k3, K4=k4, T=(T, T, T))


def read_gains(path: Path | str, cls: type[_Gains]) -> Any:
    """Read the ``[cls.TABLE]`` table of a TOML file into ``cls`` (defaults if absent).

    Parameters
    ----------
    path : path-like
        The gains file, as :func:`write_gains` writes it.
    cls : type
        :class:`BacksteppingGains`, :class:`PIDGains` or :class:`ObserverGains`.

    Returns
    -------
    BacksteppingGains or PIDGains or ObserverGains
        An instance of ``cls``, with defaults for the keys the table leaves out.

    Raises
    ------
    InputError
        The file cannot be read or parsed, the entry is not a table, or it has unknown keys
        or invalid gains.
    """
    if not (isinstance(cls, type) and issubclass(cls, _Gains) and cls.TABLE):
        raise InputError(f"`cls` must be BacksteppingGains, PIDGains or ObserverGains, got "
                         f"{show(cls)}")  # fmt: skip
    if not isinstance(path, str | Path):
        raise InputError(f"`path` must be a path, got {show(path)}")
    data = load_toml(path, "gains file")
    unknown = sorted(set(data) - set(TABLES), key=str)
    if unknown:
        hint = suggest(unknown[0], TABLES)
        hint = hint.replace("mean ", "mean [").replace("?", "]?") if hint else ""
        raise InputError(f"gains file {path}: unknown table `[{unknown[0]}]`{hint} (a gains "
                         f"file holds {', '.join(f'[{t}]' for t in TABLES)})")  # fmt: skip
    table = data.get(cls.TABLE, {})
    if not isinstance(table, dict):
        raise InputError(f"gains file {path}: [{cls.TABLE}] must be a table, got "
                         f"`{cls.TABLE}` = {show(table)}")  # fmt: skip
    try:
        return cls.from_dict(table)
    except InputError as exc:
        where = "" if f"[{cls.TABLE}]" in str(exc) else f" [{cls.TABLE}]"
        raise InputError(f"gains file {path}{where}: {exc}") from None


def write_gains(path: Path | str, *gains: _Gains) -> None:
    """Write each gain set as its own table of one TOML file.

    Parameters
    ----------
    path : path-like
        The file to write; an existing one is replaced.
    *gains : BacksteppingGains, PIDGains or ObserverGains
        The gain sets, each under its ``TABLE`` name (of two of one kind, the last is kept).
    """
    Path(path).write_text(tomli_w.dumps({g.TABLE: g.to_dict() for g in gains}))


TABLES = ("backstepping", "pid", "observer")  # the tables of a gains file

# The gain vector of the closed-loop step: each dataclass's fields under their own names,
# the observer's with the prefix "obs_" (layout GAINS).
_PREFIX = {"backstepping": "", "pid": "", "observer": "obs_"}


def pack_gains(
    backstepping: BacksteppingGains | None = None, pid: PIDGains | None = None,
    observer: ObserverGains | None = None,
) -> FloatArray:  # fmt: skip
    """Return the gain vector of the closed-loop step (layout ``symbolic.layout.GAINS``).

    Parameters
    ----------
    backstepping, pid, observer : gain dataclasses, optional
        Defaults where left out.

    Returns
    -------
    numpy.ndarray (30,)

    Raises
    ------
    InputError
        A gain set of the wrong type (e.g. PID gains given as ``backstepping``).

    Examples
    --------
    >>> g = pack_gains(pid=PIDGains(Kp=(1.0, 2.0, 3.0)))
    >>> GAINS.get(g, "Kp").tolist()
    [1.0, 2.0, 3.0]
    """
    values = {}
    for gains, cls in ((backstepping, BacksteppingGains), (pid, PIDGains),
                       (observer, ObserverGains)):  # fmt: skip
        gains = cls() if gains is None else gains
        if not isinstance(gains, cls):
            raise InputError(f"expected {cls.__name__}, got {type(gains).__name__}")
        for f in fields(gains):
            values[_PREFIX[gains.TABLE] + f.name] = getattr(gains, f.name)
    return GAINS.pack(**values)


def unpack_gains(vector: FloatArray) -> tuple[BacksteppingGains, PIDGains, ObserverGains]:
    """Return the three gain sets of a gain vector (the inverse of :func:`pack_gains`).

    Parameters
    ----------
    vector : array_like (30,)
        Gains in the layout ``symbolic.layout.GAINS``.

    Returns
    -------
    tuple of BacksteppingGains, PIDGains, ObserverGains

    Raises
    ------
    InputError
        The vector has the wrong size, or a gain is not valid (e.g. not positive).
    """
    try:
        v = np.asarray(vector, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"a gain vector must be {GAINS.size} numbers, got {show(vector)}") from None
    if v.size != GAINS.size:
        raise InputError(f"a gain vector has {GAINS.size} elements, got {v.size}")
    out = []
    for cls in (BacksteppingGains, PIDGains, ObserverGains):
        kwargs = {}
        for f in fields(cls):
            value = GAINS.get(v, _PREFIX[cls.TABLE] + f.name)
            kwargs[f.name] = tuple(map(float, value)) if np.ndim(value) else float(value)
        out.append(cls(**kwargs))
    return out[0], out[1], out[2]
