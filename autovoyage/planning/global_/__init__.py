"""Global planner: Voronoi roadmap, A*, clearance, waypoint reduction (thesis ch. 5)."""

from autovoyage.planning.global_.maps import Map as Map
from autovoyage.planning.global_.geojson import load_geojson as load_geojson
from autovoyage.planning.global_.planner import GlobalPlanner as GlobalPlanner
from autovoyage.planning.global_.planner import Route as Route
from autovoyage.planning.global_.planner import plan_route as plan_route

__all__ = ["GlobalPlanner", "Map", "Route", "load_geojson", "plan_route"]
