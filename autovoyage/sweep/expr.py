"""Derived parameters of a sweep: small arithmetic expressions, evaluated without ``eval``.

An expression of ``[sweep.derived]`` is Python syntax restricted to numbers, the names of the
sweep's free variables (and ``run``, ``sample``, ``pi``), ``+ - * / // % **``, lists of
expressions and calls of the functions in :data:`FUNCTIONS` (``sin``, ``cos``, ``hypot``,
``radians``, ...). Anything else (attributes, subscripts, keywords, comprehensions) is refused
with a one-line error naming the key, before any voyage runs.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable, Mapping
from typing import Any

from autovoyage.errors import InputError

__all__ = ["FUNCTIONS", "evaluate", "names_in"]

#: The functions a derived expression may call (angles in radians).
FUNCTIONS: dict[str, Callable[..., Any]] = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "atan2": math.atan2,
    "sqrt": math.sqrt, "hypot": math.hypot, "exp": math.exp, "log": math.log,
    "radians": math.radians, "degrees": math.degrees, "abs": abs, "min": min, "max": max,
    "round": round, "int": int, "float": float,
}  # fmt: skip

def _pow(a: Any, b: Any) -> Any:
    """``a ** b``, in floats past small integers (``10 ** 10 ** 10`` is an overflow, not hours)."""
    if isinstance(a, int) and isinstance(b, int) and (abs(b) > 64 or abs(a) > 2**63):
        return float(a) ** float(b)
    return operator.pow(a, b)


_BINARY: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
    ast.Div: operator.truediv, ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod,
    ast.Pow: _pow,
}  # fmt: skip
_SHOW = 60  # characters of an expression echoed in a message


def _show(text: str) -> str:
    return repr(text) if len(text) <= _SHOW else repr(text[: _SHOW - 3] + "...")
_UNARY: dict[type, Callable[[Any], Any]] = {ast.USub: operator.neg, ast.UAdd: operator.pos}


def _parse(text: str, key: str) -> ast.expr:
    if not isinstance(text, str):
        raise InputError(f"`sweep.derived.{key}` must be an expression string, got {text!r}")
    try:
        return ast.parse(text, mode="eval").body
    except SyntaxError as exc:
        raise InputError(f"`sweep.derived.{key}`: {_show(text)} is not an expression "
                         f"({exc.msg})") from None  # fmt: skip
    except (RecursionError, MemoryError):
        raise InputError(f"`sweep.derived.{key}`: {_show(text)} is nested too deeply") from None


def names_in(text: str, key: str) -> set[str]:
    """Return the variable names an expression reads (functions excluded).

    Parameters
    ----------
    text : str
        The expression.
    key : str
        Its key in ``[sweep.derived]``, for the error message.

    Returns
    -------
    set of str

    Examples
    --------
    >>> sorted(names_in("[v * cos(radians(d)), v * sin(radians(d))]", "environment.current"))
    ['d', 'v']
    """
    tree = _parse(text, key)
    called = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call)
              and isinstance(n.func, ast.Name)}  # fmt: skip
    return {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)} - called


def evaluate(text: str, variables: Mapping[str, Any], key: str) -> Any:
    """Evaluate a derived expression.

    Parameters
    ----------
    text : str
        The expression (see the module docstring).
    variables : mapping of str to number or list
        The values of the names it may read.
    key : str
        Its key in ``[sweep.derived]``, for the error message.

    Returns
    -------
    float, int or list
        The value; a list expression gives a list.

    Raises
    ------
    InputError
        A construct outside the allowed set, an unknown name or function, or an arithmetic
        error (division by zero, a domain error), naming ``key``.

    Examples
    --------
    >>> evaluate("[s * cos(d), s * sin(d)]", {"s": 0.02, "d": 0.0}, "environment.current")
    [0.02, 0.0]
    >>> evaluate("speed / 0", {"speed": 1.0}, "voyage.speed")
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: `sweep.derived.voyage.speed`: float division by zero
    """

    def ev(node: ast.AST) -> Any:
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float) \
                and not isinstance(node.value, bool):  # fmt: skip
            return node.value
        if isinstance(node, ast.Name):
            if node.id in variables:
                return variables[node.id]
            if node.id == "pi":
                return math.pi
            raise InputError(f"`sweep.derived.{key}`: unknown name `{node.id}`; known: "
                             f"{sorted([*variables, 'pi'])}")  # fmt: skip
        if isinstance(node, ast.List | ast.Tuple):
            return [ev(e) for e in node.elts]
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            left, right = ev(node.left), ev(node.right)
            if isinstance(left, list) or isinstance(right, list):
                raise InputError(f"`sweep.derived.{key}`: {_show(ast.unparse(node))}: arithmetic "
                                 "is on numbers, not lists (write [a * x, b * x])")  # fmt: skip
            return _BINARY[type(node.op)](left, right)
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](ev(node.operand))
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            if node.func.id not in FUNCTIONS:
                raise InputError(f"`sweep.derived.{key}`: unknown function `{node.func.id}`; "
                                 f"known: {sorted(FUNCTIONS)}")  # fmt: skip
            return FUNCTIONS[node.func.id](*(ev(a) for a in node.args))
        raise InputError(f"`sweep.derived.{key}`: {_show(ast.unparse(node))} is not allowed "
                         "(numbers, names, + - * / // % **, lists and function calls only)")

    tree = _parse(text, key)
    try:
        return ev(tree)
    except InputError:
        raise
    except (ArithmeticError, ValueError, TypeError) as exc:
        raise InputError(f"`sweep.derived.{key}`: {exc}") from None
    except (RecursionError, MemoryError):
        raise InputError(f"`sweep.derived.{key}`: {_show(text)} is nested too deeply") from None
