"""Path generation: stepwise C^3 hybrid path through waypoints (thesis ch. 7)."""

from autovoyage.pathgen.stepwise import PathReference as PathReference
from autovoyage.pathgen.stepwise import PathSegment as PathSegment
from autovoyage.pathgen.stepwise import StepwisePath as StepwisePath
from autovoyage.pathgen.stepwise import generate_path as generate_path

__all__ = ["PathReference", "PathSegment", "StepwisePath", "generate_path"]
