"""Simulation: open-water runs of the CSAD model through generated C."""

from autovoyage.sim.open_water import OpenWaterResult as OpenWaterResult
from autovoyage.sim.open_water import default_manoeuvre as default_manoeuvre
from autovoyage.sim.open_water import simulate_open_water as simulate_open_water
from autovoyage.sim.plots import plot_open_water as plot_open_water

__all__ = ["OpenWaterResult", "default_manoeuvre", "plot_open_water", "simulate_open_water"]
