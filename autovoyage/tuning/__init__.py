"""Gain tuning by optimisation over a scenario's voyage (gradient-based or derivative-free)."""

from autovoyage.tuning.tune import TuningResult as TuningResult
from autovoyage.tuning.tune import tune as tune
from autovoyage.tuning.tune import voyage_cost as voyage_cost

__all__ = ["TuningResult", "tune", "voyage_cost"]
