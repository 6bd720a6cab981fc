"""Where the committed data lives: the generated C and the thesis scenarios.

In a source checkout (and an editable install) they are the folders ``generated/`` and
``scenarios/`` at the top of the repository; an installed wheel carries them as the package
data ``autovoyage/generated`` and ``autovoyage/scenarios`` (``setup.py`` maps them in), found
through :mod:`importlib.resources`.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path

from autovoyage.errors import InputError

__all__ = ["data_dir"]

_NAMES = ("generated", "scenarios")


def data_dir(name: str) -> Path:
    """Return the folder of the committed data ``name``.

    Parameters
    ----------
    name : {"generated", "scenarios"}

    Returns
    -------
    Path
        The package data of an installed wheel, else the checkout's folder.

    Raises
    ------
    InputError
        An unknown name.

    Examples
    --------
    >>> (data_dir("scenarios") / "complete_fig9_7.toml").is_file()
    True
    """
    if name not in _NAMES:
        raise InputError(f"`name` must be one of {_NAMES}, got {name!r}")
    packaged = Path(str(importlib.resources.files("autovoyage"))) / name
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parent.parent / name
