"""Plot of a global route: obstacles, Voronoi roadmap, A* path, reduced and final route.

As the thesis' Fig. 9.1 and 9.2; east to the right, north up. A geographic map is drawn as a
chart instead: longitude and latitude axes at the true aspect (1 / cos(lat)), sea blue, land
buff with a dark coastline, the route and its waypoints.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import shapely
from matplotlib.collections import LineCollection
from matplotlib.patches import PathPatch
from matplotlib.path import Path as MplPath

from autovoyage.planning._plot import save_ned_map
from autovoyage.planning.global_.planner import GlobalPlanner, Route

__all__ = ["plot_route"]

SEA = "#d6eaf8"  # chart colours: sea, land, coastline
LAND = "#f3e2b8"
COAST = "#5b4a2f"
PLOT_SEGMENTS = 20_000  # roadmap edges drawn at most (2 million took 11 s of a plan's 18)


def _decimated(segments: np.ndarray, label: str) -> tuple[np.ndarray, str]:
    """At most :data:`PLOT_SEGMENTS` of ``segments`` (every k-th), and the legend's label."""
    k = max(1, -(-len(segments) // PLOT_SEGMENTS))
    return (segments, label) if k == 1 else (segments[::k], f"{label} (every {k}th edge)")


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
    if planner.world.projection is not None:
        _plot_chart(planner, route, path)
        return
    world = planner.world
    fig, ax = plt.subplots(figsize=(8, 8))
    bx, by = world.boundary.exterior.xy
    ax.plot(by, bx, "k-", lw=1.2, label="boundary")
    for i, obstacle in enumerate(world.land()):
        ox, oy = obstacle.exterior.xy
        ax.fill(oy, ox, fc="0.6", ec="0.3", label="obstacles" if i == 0 else None)
    segs, label = _decimated(planner.roadmap.all_edges, "Voronoi diagram")
    ax.add_collection(LineCollection(segs[:, :, ::-1], colors="0.85", lw=0.5, label=label))
    rm = planner.roadmap
    kept, label = _decimated(rm.nodes[rm.edges], "roadmap")
    ax.add_collection(LineCollection(kept[:, :, ::-1], colors="tab:cyan", lw=0.6, label=label))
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


def _patch(poly: shapely.Polygon, to_lonlat, **style) -> PathPatch:  # noqa: ANN001, ANN003
    """A matplotlib patch of a polygon with holes, in lon/lat."""
    verts, codes = [], []
    for ring in (poly.exterior, *poly.interiors):
        ll = to_lonlat(np.asarray(ring.coords))
        verts.append(ll)
        codes += [MplPath.MOVETO] + [MplPath.LINETO] * (len(ll) - 2) + [MplPath.CLOSEPOLY]
    return PathPatch(MplPath(np.vstack(verts), codes), **style)


def _plot_chart(planner: GlobalPlanner, route: Route, path: Path | str) -> None:
    world, proj = planner.world, planner.world.projection
    to_ll = proj.to_lonlat
    fig, ax = plt.subplots(figsize=(8, 8))
    ax.set_facecolor(LAND)  # beyond the boundary: land, as on a chart
    ax.add_patch(_patch(world.boundary, to_ll, fc=SEA, ec=COAST, lw=0.8, label="sea"))
    for i, land in enumerate(world.obstacles):
        ax.add_patch(_patch(land, to_ll, fc=LAND, ec=COAST, lw=0.6,
                            label="land" if i == 0 else None))  # fmt: skip
    wl = to_ll(route.waypoints)
    ax.plot(wl[:, 0], wl[:, 1], "-", color="tab:red", lw=1.6,
            label=f"route, {route.length / 1e3:.2f} km")  # fmt: skip
    ax.plot(wl[1:-1, 0], wl[1:-1, 1], "o", color="tab:red", ms=3, label="waypoints")
    ax.plot(wl[0, 0], wl[0, 1], "ks", ms=7, label="p0")
    ax.plot(wl[-1, 0], wl[-1, 1], "k*", ms=11, label="pt")
    lon0, lat0, lon1, lat1 = shapely.bounds(shapely.transform(world.boundary, to_ll))
    ax.set_xlim(lon0, lon1)
    ax.set_ylim(lat0, lat1)
    ax.set_aspect(1.0 / np.cos(np.deg2rad(proj.lat0)))  # a degree of longitude is shorter
    ax.set(xlabel="Longitude (deg E)", ylabel="Latitude (deg N)",
           title=f"Global route, clearance {planner.clearance:g} m "
                 f"(min {route.clearance:.1f} m), WGS 84")  # fmt: skip
    ax.grid(color="0.5", lw=0.3, alpha=0.5)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
