"""Checks of user input shared by the file loaders and the public API (issue 16).

Every function here raises :class:`~autovoyage.errors.InputError` with one line that names
the key (``environment.current[1]``) or argument and echoes the bad value; none lets a
TypeError, ValueError, UnicodeDecodeError or RecursionError from deep inside escape.

* :func:`read_text`, :func:`load_toml`, :func:`load_json`: a file as UTF-8 (the error names
  the file and the byte offset of the first bad byte), parsed (the error names the line).
* :func:`real`, :func:`integer`, :func:`flag`, :func:`choice`, :func:`vector`: one value,
  with its type (a bool is not a number, a string is not a number, a count is a whole
  number), finiteness and range.
* :func:`check_keys`: unknown keys of a table, with a "did you mean" hint.
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
import stat
import sys
import tomllib
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from autovoyage.errors import InputError

__all__ = [
    "MAX_COORDINATE",
    "check_keys",
    "choice",
    "flag",
    "integer",
    "load_json",
    "load_toml",
    "read_text",
    "real",
    "show",
    "suggest",
    "vector",
]

_SHOW = 60  # characters of a bad value echoed in a message

# Largest coordinate of a point in a local NED frame. A geographic map is refused beyond
# about 470 km from its centre (geo.MAX_SCALE_ERROR); 1000 km covers that with room, and
# keeps GEOS's tolerances meaningful (a coordinate of 2**62 m fails inside its Voronoi
# diagram with "Tolerance is too small compared to geometry length").
MAX_INPUT_BYTES = 512 * 2**20
"""Largest scenario, gains, sweep or map file read [bytes]: they are read whole."""

MAX_COORDINATE = 1e6  # [m]


def show(value: object) -> str:
    """Return ``repr(value)`` cut to one short line (a message echoes the bad value).

    Examples
    --------
    >>> show("x" * 100)[-5:]
    'xx...'
    """
    try:
        text = repr(value)
    except Exception:  # noqa: BLE001 - a repr that fails must not hide the real error
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= _SHOW else text[: _SHOW - 3] + "..."


def read_text(path: Path | str, what: str) -> str:
    """Return the text of a UTF-8 file.

    Parameters
    ----------
    path : path-like
        The file.
    what : str
        What it is, for the message ("scenario", "gains file", "map file").

    Returns
    -------
    str

    Raises
    ------
    InputError
        The file cannot be read (its OS reason), or is not UTF-8 (the byte offset).
    """
    path = Path(path)
    try:
        # a regular file of a sane size: a FIFO would block, /dev/zero never ends
        info = path.stat()
        if not stat.S_ISREG(info.st_mode):
            kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
            raise InputError(f"cannot read {what} {path}: {kind}")
        if info.st_size > MAX_INPUT_BYTES:
            raise InputError(f"{what} {path} is {info.st_size / 1e6:.0f} MB; input files are "
                             f"read whole, at most {MAX_INPUT_BYTES / 1e6:.0f} MB")  # fmt: skip
        with open(path, "rb") as fh:
            raw = fh.read(MAX_INPUT_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read {what} {path}: {exc.strerror or exc}") from exc
    if len(raw) > MAX_INPUT_BYTES:  # grew while read
        raise InputError(f"{what} {path} is over {MAX_INPUT_BYTES / 1e6:.0f} MB")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(
            f"{what} {path} is not UTF-8 text: byte 0x{raw[exc.start]:02x} at offset "
            f"{exc.start}; save it as UTF-8"
        ) from None


def load_toml(path: Path | str, what: str) -> dict[str, Any]:
    """Return a TOML file's document, read as UTF-8.

    Raises
    ------
    InputError
        Unreadable, not UTF-8, or not TOML (with tomllib's line and column).
    """
    text = read_text(path, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = " ".join(str(exc).split())
        raise InputError(f"{what} {path} is not valid TOML: {msg}") from None
    except RecursionError:
        raise InputError(f"{what} {path} is nested too deeply to read") from None
    except InputError:
        raise
    except ValueError as exc:  # an integer of more digits than Python converts (4300)
        raise InputError(f"{what} {path} holds a number too long to read (more than "
                         f"{sys.get_int_max_str_digits()} digits)") from None  # fmt: skip


def load_json(path: Path | str, what: str, *, constants: bool = False) -> Any:
    """Return a JSON file's document, read as UTF-8 (strict: no NaN or Infinity).

    Parameters
    ----------
    path : path-like
        The file.
    what : str
        What it is, for the message.
    constants : bool, optional
        Read ``NaN``, ``Infinity`` and ``-Infinity`` as floats (for a caller that refuses
        them naming their key) instead of refusing the file.

    Raises
    ------
    InputError
        Unreadable, not UTF-8, empty, not JSON (with the line), NaN/Infinity literals, or
        nested too deeply for the parser (Python's recursion limit).
    """
    text = read_text(path, what)
    if not text.strip():
        raise InputError(f"{what} {path} is empty")

    def constant(name: str) -> float:
        if constants:
            return float(name.replace("Infinity", "inf"))
        raise InputError(f"{what} {path} holds {name}, which is not JSON; write a number")

    try:
        return json.loads(text, parse_constant=constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"{what} {path} is not valid JSON: {exc.msg} (line {exc.lineno}, "
                         f"column {exc.colno})") from None  # fmt: skip
    except RecursionError:
        raise InputError(f"{what} {path} is nested too deeply to read") from None
    except InputError:
        raise
    except ValueError as exc:  # an integer of more digits than Python converts (4300)
        raise InputError(f"{what} {path} holds a number too long to read (more than "
                         f"{sys.get_int_max_str_digits()} digits)") from None  # fmt: skip


def suggest(name: str, options: Iterable[str]) -> str:
    """Return ``"; did you mean X?"`` for the closest of ``options``, or ``""``.

    Examples
    --------
    >>> suggest("backsteping", ["backstepping", "pid"])
    '; did you mean backstepping?'
    >>> suggest("zzz", ["backstepping"])
    ''
    """
    close = difflib.get_close_matches(str(name), sorted(options), n=1, cutoff=0.6)
    return f"; did you mean {close[0]}?" if close else ""


def check_keys(table: object, allowed: Iterable[str], where: str, *, tables: bool = False) -> dict:
    """Check that ``table`` is a dict whose keys are all in ``allowed``; return it.

    Parameters
    ----------
    table : object
        The parsed table.
    allowed : iterable of str
        Its known keys.
    where : str
        Its name in messages: ``"[planner]"``, or ``""`` for the top level of a file.
    tables : bool, optional
        The keys are tables (the top level): the hint reads ``[name]``.

    Raises
    ------
    InputError
        ``table`` is not a table, or has an unknown key (the closest known one suggested).
    """
    if not isinstance(table, dict):
        raise InputError(f"{where or 'the document'} must be a table, got {show(table)}")
    allowed = set(allowed)
    unknown = sorted(set(table) - allowed, key=str)
    if unknown:
        key = unknown[0]
        if tables:
            hint = suggest(key, allowed)
            hint = hint.replace("mean ", "mean [").replace("?", "]?") if hint else ""
            raise InputError(f"unknown table `[{key}]`{hint} (known: {', '.join(sorted(allowed))})")
        raise InputError(f"unknown key `{key}` in {where}{suggest(key, allowed)} (known: "
                         f"{', '.join(sorted(allowed))})")  # fmt: skip
    return table


def _is_real(value: object) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and not (hasattr(value, "dtype") and getattr(value, "dtype").kind == "b"))  # fmt: skip


def real(
    value: object, key: str, *, lo: float | None = None, hi: float | None = None,
    lo_open: bool = False, hi_open: bool = False, unit: str = "",
) -> float:  # fmt: skip
    """Return ``value`` as a finite float within [lo, hi] (open ends as asked).

    Parameters
    ----------
    value : object
        An int or float (numpy scalars too); not a bool, a string or a complex number.
    key : str
        Its name in messages.
    lo, hi : float, optional
        Bounds; ``lo_open``/``hi_open`` exclude them.
    unit : str, optional
        Unit shown after the bounds in messages.

    Raises
    ------
    InputError
        Wrong type, not finite, or out of range.

    Examples
    --------
    >>> real(2, "dt", lo=0, lo_open=True)
    2.0
    >>> real(True, "dt")
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: `dt` must be a number, got True
    """
    if not _is_real(value):
        raise InputError(f"`{key}` must be a number, got {show(value)}")
    try:
        x = float(value)  # type: ignore[arg-type]
    except (OverflowError, TypeError, ValueError):
        raise InputError(f"`{key}` must be a finite number, got {show(value)}") from None
    if not math.isfinite(x):
        raise InputError(f"`{key}` must be a finite number, got {show(value)}")
    u = f" {unit}" if unit else ""
    if lo is not None and (x < lo or (lo_open and x == lo)):
        op = ">" if lo_open else ">="
        raise InputError(f"`{key}` must be {op} {lo:g}{u}, got {show(value)}")
    if hi is not None and (x > hi or (hi_open and x == hi)):
        op = "<" if hi_open else "<="
        raise InputError(f"`{key}` must be {op} {hi:g}{u}, got {show(value)}")
    return x


def integer(value: object, key: str, *, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``value`` as an int (a whole number given as an int, not 1.5, 1.0 or True).

    Raises
    ------
    InputError
        Not an integer, or out of [lo, hi].

    Examples
    --------
    >>> integer(3, "seed", lo=0)
    3
    >>> integer(1.5, "seed")
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: `seed` must be a whole number, got 1.5
    """
    if not isinstance(value, numbers.Integral) or isinstance(value, bool):
        raise InputError(f"`{key}` must be a whole number, got {show(value)}")
    n = int(value)
    if lo is not None and n < lo:
        raise InputError(f"`{key}` must be >= {lo}, got {n}")
    if hi is not None and n > hi:
        raise InputError(f"`{key}` must be <= {hi}, got {n}")
    return n


def flag(value: object, key: str) -> bool:
    """Return ``value`` if it is a bool (``true``/``false``), else raise InputError."""
    if not isinstance(value, bool):
        raise InputError(f"`{key}` must be true or false, got {show(value)}")
    return value


def choice(value: object, key: str, options: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of the strings ``options``, else raise InputError."""
    if not isinstance(value, str) or value not in options:
        names = " or ".join(f'"{o}"' for o in options)
        hint = suggest(value, options) if isinstance(value, str) else ""
        raise InputError(f"`{key}` must be {names}, got {show(value)}{hint}")
    return value


def vector(value: object, key: str, n: int | None, **bounds: Any) -> tuple[float, ...]:
    """Return a list/tuple/array of ``n`` reals (any length >= 1 when ``n`` is None).

    Each element is checked by :func:`real` with ``bounds`` and named ``key[i]``.

    Raises
    ------
    InputError
        Not a sequence, the wrong length, or a bad element.
    """
    if hasattr(value, "tolist") and not isinstance(value, str | bytes):
        value = value.tolist()  # numpy arrays
    if not isinstance(value, list | tuple):
        want = f"{n} numbers" if n is not None else "numbers"
        raise InputError(f"`{key}` must be a list of {want}, got {show(value)}")
    if n is not None and len(value) != n:
        raise InputError(f"`{key}` must be a list of {n} numbers, got {len(value)}: "
                         f"{show(value)}")  # fmt: skip
    return tuple(real(v, f"{key}[{i}]", **bounds) for i, v in enumerate(value))
