"""AutoVoyage: autonomous ship transit for the CSAD model ship.

The chain: global planner -> local planner (BINN) -> stepwise C^3 path -> guidance ->
maneuvering control with observer -> thrust allocation -> simulation, with the model, path
and control laws written in CasADi (:mod:`autovoyage.symbolic`) and run as generated C
(:mod:`autovoyage.codegen`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from autovoyage._lazy import lazy_exports

# Public names, loaded on first use (PEP 562): `import autovoyage` and the command line's
# `--help` stay light; `autovoyage.simulate_voyage` imports the simulator when first read.
_LAZY = {
    "Allocation": "autovoyage.allocation",
    "AllocationWeights": "autovoyage.allocation",
    "ThrustAllocator": "autovoyage.allocation",
    "GeneratedFunction": "autovoyage.codegen",
    "check_generated": "autovoyage.codegen",
    "load_generated": "autovoyage.codegen",
    "write_generated": "autovoyage.codegen",
    "BacksteppingGains": "autovoyage.control",
    "ObserverGains": "autovoyage.control",
    "PIDGains": "autovoyage.control",
    "AutoVoyageError": "autovoyage.errors",
    "CodegenError": "autovoyage.errors",
    "InfeasibleAllocationError": "autovoyage.errors",
    "InputError": "autovoyage.errors",
    "NoPathError": "autovoyage.errors",
    "StepwisePath": "autovoyage.pathgen",
    "generate_path": "autovoyage.pathgen",
    "GlobalPlanner": "autovoyage.planning",
    "Map": "autovoyage.planning",
    "Route": "autovoyage.planning",
    "load_geojson": "autovoyage.planning",
    "plan_route": "autovoyage.planning",
    "OpenWaterResult": "autovoyage.sim",
    "Scenario": "autovoyage.sim",
    "TrackingConfig": "autovoyage.sim",
    "VoyageResult": "autovoyage.sim",
    "load_scenario": "autovoyage.sim",
    "simulate_open_water": "autovoyage.sim",
    "simulate_tracking": "autovoyage.sim",
    "simulate_voyage": "autovoyage.sim",
    "tune": "autovoyage.tuning",
    "CSADParameters": "autovoyage.vessel",
}

if TYPE_CHECKING:  # for type checkers and IDEs: the same names, eagerly
    from autovoyage.allocation import Allocation as Allocation
    from autovoyage.allocation import AllocationWeights as AllocationWeights
    from autovoyage.allocation import ThrustAllocator as ThrustAllocator
    from autovoyage.codegen import GeneratedFunction as GeneratedFunction
    from autovoyage.codegen import check_generated as check_generated
    from autovoyage.codegen import load_generated as load_generated
    from autovoyage.codegen import write_generated as write_generated
    from autovoyage.control import BacksteppingGains as BacksteppingGains
    from autovoyage.control import ObserverGains as ObserverGains
    from autovoyage.control import PIDGains as PIDGains
    from autovoyage.errors import AutoVoyageError as AutoVoyageError
    from autovoyage.errors import CodegenError as CodegenError
    from autovoyage.errors import InfeasibleAllocationError as InfeasibleAllocationError
    from autovoyage.errors import InputError as InputError
    from autovoyage.errors import NoPathError as NoPathError
    from autovoyage.pathgen import StepwisePath as StepwisePath
    from autovoyage.pathgen import generate_path as generate_path
    from autovoyage.planning import GlobalPlanner as GlobalPlanner
    from autovoyage.planning import Map as Map
    from autovoyage.planning import Route as Route
    from autovoyage.planning import load_geojson as load_geojson
    from autovoyage.planning import plan_route as plan_route
    from autovoyage.sim import OpenWaterResult as OpenWaterResult
    from autovoyage.sim import Scenario as Scenario
    from autovoyage.sim import TrackingConfig as TrackingConfig
    from autovoyage.sim import VoyageResult as VoyageResult
    from autovoyage.sim import load_scenario as load_scenario
    from autovoyage.sim import simulate_open_water as simulate_open_water
    from autovoyage.sim import simulate_tracking as simulate_tracking
    from autovoyage.sim import simulate_voyage as simulate_voyage
    from autovoyage.tuning import tune as tune
    from autovoyage.vessel import CSADParameters as CSADParameters


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())

__version__ = "0.1.0"

__all__ = [
    "Allocation",
    "AllocationWeights",
    "AutoVoyageError",
    "BacksteppingGains",
    "CSADParameters",
    "CodegenError",
    "GlobalPlanner",
    "GeneratedFunction",
    "InfeasibleAllocationError",
    "InputError",
    "Map",
    "NoPathError",
    "ObserverGains",
    "OpenWaterResult",
    "PIDGains",
    "Route",
    "Scenario",
    "StepwisePath",
    "ThrustAllocator",
    "TrackingConfig",
    "VoyageResult",
    "check_generated",
    "generate_path",
    "load_generated",
    "load_geojson",
    "load_scenario",
    "plan_route",
    "simulate_open_water",
    "simulate_tracking",
    "simulate_voyage",
    "tune",
    "write_generated",
]
