"""Gain tuning by optimisation over the voyages of a set of scenarios (gradient or simplex)."""

from autovoyage.tuning.tune import ScenarioCost as ScenarioCost
from autovoyage.tuning.tune import TuningResult as TuningResult
from autovoyage.tuning.tune import tune as tune
from autovoyage.tuning.tune import voyage_cost as voyage_cost

__all__ = ["ScenarioCost", "TuningResult", "tune", "voyage_cost"]
