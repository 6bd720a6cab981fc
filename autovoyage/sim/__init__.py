"""Simulation: voyages, the path-following reference and open-water runs, in generated C."""

from __future__ import annotations

from typing import TYPE_CHECKING

from autovoyage._lazy import lazy_exports

# loaded on first use: `from autovoyage.sim.scenario import ...` does not import the plots
_LAZY = {
    "LoopRunner": "autovoyage.sim.loop",
    "GuidanceTargets": "autovoyage.sim.metrics",
    "check_targets": "autovoyage.sim.metrics",
    "guidance_metrics": "autovoyage.sim.metrics",
    "OpenWaterResult": "autovoyage.sim.open_water",
    "default_manoeuvre": "autovoyage.sim.open_water",
    "simulate_open_water": "autovoyage.sim.open_water",
    "plot_open_water": "autovoyage.sim.plots",
    "random_voyage": "autovoyage.sim.random_voyages",
    "Scenario": "autovoyage.sim.scenario",
    "load_scenario": "autovoyage.sim.scenario",
    "TrackingConfig": "autovoyage.sim.tracking",
    "TrackingResult": "autovoyage.sim.tracking",
    "simulate_tracking": "autovoyage.sim.tracking",
    "VoyageResult": "autovoyage.sim.voyage",
    "simulate_voyage": "autovoyage.sim.voyage",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())

if TYPE_CHECKING:
    from autovoyage.sim.loop import LoopRunner as LoopRunner
    from autovoyage.sim.metrics import GuidanceTargets as GuidanceTargets
    from autovoyage.sim.metrics import check_targets as check_targets
    from autovoyage.sim.metrics import guidance_metrics as guidance_metrics
    from autovoyage.sim.open_water import OpenWaterResult as OpenWaterResult
    from autovoyage.sim.open_water import default_manoeuvre as default_manoeuvre
    from autovoyage.sim.open_water import simulate_open_water as simulate_open_water
    from autovoyage.sim.plots import plot_open_water as plot_open_water
    from autovoyage.sim.random_voyages import random_voyage as random_voyage
    from autovoyage.sim.scenario import Scenario as Scenario
    from autovoyage.sim.scenario import load_scenario as load_scenario
    from autovoyage.sim.tracking import TrackingConfig as TrackingConfig
    from autovoyage.sim.tracking import TrackingResult as TrackingResult
    from autovoyage.sim.tracking import simulate_tracking as simulate_tracking
    from autovoyage.sim.voyage import VoyageResult as VoyageResult
    from autovoyage.sim.voyage import simulate_voyage as simulate_voyage

__all__ = [
    "GuidanceTargets",
    "LoopRunner",
    "OpenWaterResult",
    "Scenario",
    "TrackingConfig",
    "TrackingResult",
    "VoyageResult",
    "check_targets",
    "default_manoeuvre",
    "guidance_metrics",
    "load_scenario",
    "plot_open_water",
    "random_voyage",
    "simulate_open_water",
    "simulate_tracking",
    "simulate_voyage",
]
