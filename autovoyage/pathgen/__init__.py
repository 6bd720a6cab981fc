"""Path generation: stepwise C^3 hybrid path through waypoints (thesis ch. 7), hull sweeps."""

from autovoyage.pathgen.stepwise import PathReference as PathReference
from autovoyage.pathgen.stepwise import PathSegment as PathSegment
from autovoyage.pathgen.stepwise import StepwisePath as StepwisePath
from autovoyage.pathgen.stepwise import generate_path as generate_path
from autovoyage.pathgen.sweep import hull_clearance as hull_clearance
from autovoyage.pathgen.sweep import swept_hull as swept_hull

__all__ = [
    "PathReference",
    "PathSegment",
    "StepwisePath",
    "generate_path",
    "hull_clearance",
    "swept_hull",
]
