"""Local planner: bio-inspired neural network (BINN) between two global waypoints (ch. 6)."""

from autovoyage.planning.binn.dynamics import BINNParameters as BINNParameters
from autovoyage.planning.binn.grid import LocalGrid as LocalGrid
from autovoyage.planning.binn.obstacles import MovingObstacle as MovingObstacle
from autovoyage.planning.binn.planner import Decision as Decision
from autovoyage.planning.binn.planner import LocalPlanner as LocalPlanner

__all__ = ["BINNParameters", "Decision", "LocalGrid", "LocalPlanner", "MovingObstacle"]
