"""Plot of a global route: obstacles, Voronoi roadmap, A* path, reduced and final route.

As the thesis' Fig. 9.1 and 9.2; east to the right, north up.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.collections import LineCollection

from autovoyage.planning._plot import save_ned_map
from autovoyage.planning.global_.planner import GlobalPlanner, Route

__all__ = ["plot_route"]


def plot_route(planner: GlobalPlanner, route: Route, path: Path | str) -> None:
    """Save the route plot to ``path`` (PNG).

    Parameters
    ----------
    planner : GlobalPlanner
        Planner that made ``route``: its map, roadmap and clearance are drawn.
    route : Route
        The route, drawn with its A* path and reduced waypoints.
    path : path-like
        The PNG file to write.
    """
    world = planner.world
    fig, ax = plt.subplots(figsize=(8, 8))
    bx, by = world.boundary.exterior.xy
    ax.plot(by, bx, "k-", lw=1.2, label="boundary")
    for i, obstacle in enumerate(world.obstacles):
        ox, oy = obstacle.exterior.xy
        ax.fill(oy, ox, fc="0.6", ec="0.3", label="obstacles" if i == 0 else None)
    segs = planner.roadmap.all_edges[:, :, ::-1]
    ax.add_collection(LineCollection(segs, colors="0.85", lw=0.5, label="Voronoi diagram"))
    rm = planner.roadmap
    kept = rm.nodes[rm.edges][:, :, ::-1]
    ax.add_collection(LineCollection(kept, colors="tab:cyan", lw=0.6, label="roadmap"))
    for pts, style, label in (
        (route.astar_path, "b-", "A* path"),
        (route.reduced, "g--o", "reduced (Algorithm 3)"),
        (route.waypoints, "r-o", f"route, {route.length:.1f} m"),
    ):
        ax.plot(pts[:, 1], pts[:, 0], style, lw=1.5, ms=4, label=label)
    p0, pt = route.waypoints[0], route.waypoints[-1]
    ax.plot(p0[1], p0[0], "ks", ms=8, label="p0")
    ax.plot(pt[1], pt[0], "k*", ms=12, label="pt")
    title = f"Global route, clearance {planner.clearance:g} m (min {route.clearance:.2f} m)"
    save_ned_map(fig, ax, path, title=title, legend_loc="best", dpi=120)
