"""Dotted keys into a scenario document: ``environment.current``, ``moving_obstacles[0].heading``.

A key names a value of the scenario TOML (README "Scenario files") as a path of table names,
each optionally indexed into an array of tables. Setting a key on a parsed document creates
missing tables (``[environment]`` absent from the base is made) but never missing array
entries: ``moving_obstacles[2]`` needs a base with three moving obstacles.
"""

from __future__ import annotations

import copy
import re
from typing import Any

from autovoyage.errors import InputError

__all__ = ["is_variable", "parse_key", "set_key"]

_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")
_INDEX = re.compile(r"\[(\d+)\]")
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def is_variable(key: str) -> bool:
    """Whether ``key`` is a free variable (a bare name) rather than a scenario key.

    Parameters
    ----------
    key : str

    Returns
    -------
    bool
        True for a name without dots or indices (``current_speed``), which no scenario
        table is: such a value is only read by derived expressions.

    Examples
    --------
    >>> is_variable("current_speed"), is_variable("environment.current")
    (True, False)
    """
    return _IDENT.fullmatch(key) is not None


def parse_key(key: str, where: str) -> tuple[tuple[str, tuple[int, ...]], ...]:
    """Split a dotted key into (name, indices) parts.

    Parameters
    ----------
    key : str
        ``table.key`` or ``array[i].key`` and the like.
    where : str
        The sweep table the key is in (``sweep.grid``), for the error message.

    Returns
    -------
    tuple of (str, tuple of int)

    Raises
    ------
    InputError
        The key is not of that form.

    Examples
    --------
    >>> parse_key("moving_obstacles[0].heading", "sweep.grid")
    (('moving_obstacles', (0,)), ('heading', ()))
    >>> parse_key("environment..current", "sweep.grid")
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: `sweep.grid` key "environment..current" is not a dotted key ...
    """
    parts = []
    for text in key.split("."):
        m = _PART.fullmatch(text)
        if m is None:
            raise InputError(f'`{where}` key "{key}" is not a dotted key such as '
                             '"environment.current" or "moving_obstacles[0].heading"')  # fmt: skip
        parts.append((m.group(1), tuple(int(i) for i in _INDEX.findall(m.group(2)))))
    return tuple(parts)


def set_key(doc: dict[str, Any], key: str, value: Any, where: str) -> dict[str, Any]:
    """Return a copy of a scenario document with ``key`` set to ``value``.

    Parameters
    ----------
    doc : dict
        The parsed scenario TOML; not modified.
    key : str
        Dotted key (:func:`parse_key`).
    value : object
        The new value (a number, a list, a string).
    where : str
        The sweep table the key is in, for error messages.

    Returns
    -------
    dict

    Raises
    ------
    InputError
        The key is malformed, indexes past an array of the base, or runs through a value
        that is not a table.

    Examples
    --------
    >>> set_key({"voyage": {"speed": 0.1}}, "environment.current", [0.01, 0.0], "sweep.grid")
    {'voyage': {'speed': 0.1}, 'environment': {'current': [0.01, 0.0]}}
    """
    parts = parse_key(key, where)
    out = copy.deepcopy(doc)
    node: Any = out
    for n, (name, indices) in enumerate(parts):
        last = n == len(parts) - 1
        if not isinstance(node, dict):
            raise InputError(f'`{where}` key "{key}": `{name}` is inside a value that is not '
                             "a table")  # fmt: skip
        if not indices:
            if last:
                node[name] = value
                return out
            node = node.setdefault(name, {})
            continue
        container = node.get(name)
        for j, i in enumerate(indices):
            if not isinstance(container, list) or i >= len(container):
                have = len(container) if isinstance(container, list) else 0
                raise InputError(f'`{where}` key "{key}": the base scenario has {have} '
                                 f"`{name}` entries, index {i} is past them")  # fmt: skip
            if last and j == len(indices) - 1:
                container[i] = value
                return out
            container = container[i]
        node = container
    return out
