"""Gain tuning by optimisation over the voyages of a set of scenarios (gradient or simplex)."""

from __future__ import annotations

import sys
import types
from typing import TYPE_CHECKING

from autovoyage._lazy import lazy_exports

# loaded on first use, so that the `tune` subcommand's parser imports nothing heavy
_LAZY = dict.fromkeys(("ScenarioCost", "TuningResult", "tune", "voyage_cost"),
                      "autovoyage.tuning.tune")  # fmt: skip
__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


class _Package(types.ModuleType):
    """This package, whose name ``tune`` is the function although a submodule has that name.

    Importing the submodule ``autovoyage.tuning.tune`` (as ``report.py`` and the command do)
    makes the import system set the package's ``tune`` to the module; with the names loaded
    lazily nothing would set it back, and ``from autovoyage.tuning import tune`` would hand
    out a module. The function is kept instead, as the eager import did before.
    """

    def __setattr__(self, name: str, value: object) -> None:
        if name == "tune" and isinstance(value, types.ModuleType):
            value = value.tune
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package

if TYPE_CHECKING:
    from autovoyage.tuning.tune import ScenarioCost as ScenarioCost
    from autovoyage.tuning.tune import TuningResult as TuningResult
    from autovoyage.tuning.tune import tune as tune
    from autovoyage.tuning.tune import voyage_cost as voyage_cost

__all__ = ["ScenarioCost", "TuningResult", "tune", "voyage_cost"]
