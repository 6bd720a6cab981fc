"""Public names of a package loaded on first use (PEP 562).

A package's ``__init__`` lists where each public name lives and gets ``__getattr__`` and
``__dir__`` from :func:`lazy_exports`; importing the package (and its light submodules, such
as a subcommand's parser) then costs nothing until a name is read. The command line's
``--help`` depends on this.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, where: Mapping[str, str], namespace: dict
) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """Return the ``__getattr__`` and ``__dir__`` of ``package`` for its lazy names.

    Parameters
    ----------
    package : str
        The package's dotted name (for the error message).
    where : mapping of str to str
        Public name -> the module that defines it.
    namespace : dict
        The package's ``globals()``; a name read once is stored there, so later reads do
        not come back to ``__getattr__``.

    Returns
    -------
    getattr, dir : callables
        Assign them to the package's ``__getattr__`` and ``__dir__``.
    """

    def __getattr__(name: str) -> object:
        if name in where:
            value = getattr(importlib.import_module(where[name]), name)
            namespace[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(where))

    return __getattr__, __dir__
