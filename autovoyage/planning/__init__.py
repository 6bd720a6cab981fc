"""Planning: the global route (``global_``) and, per leg, the local planner."""

from autovoyage.planning.global_ import GlobalPlanner as GlobalPlanner
from autovoyage.planning.global_ import Map as Map
from autovoyage.planning.global_ import Route as Route
from autovoyage.planning.global_ import load_geojson as load_geojson
from autovoyage.planning.global_ import plan_route as plan_route

__all__ = ["GlobalPlanner", "Map", "Route", "load_geojson", "plan_route"]
