"""Gain tuning by optimisation over the voyages of a set of scenarios (gradient or simplex)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from autovoyage._lazy import lazy_exports

# loaded on first use, so that the `tune` subcommand's parser imports nothing heavy
_LAZY = dict.fromkeys(("ScenarioCost", "TuningResult", "tune", "voyage_cost"),
                      "autovoyage.tuning.tune")  # fmt: skip
__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())

if TYPE_CHECKING:
    from autovoyage.tuning.tune import ScenarioCost as ScenarioCost
    from autovoyage.tuning.tune import TuningResult as TuningResult
    from autovoyage.tuning.tune import tune as tune
    from autovoyage.tuning.tune import voyage_cost as voyage_cost

__all__ = ["ScenarioCost", "TuningResult", "tune", "voyage_cost"]
