"""The static obstacles of a voyage, the land beyond the map's boundary among them."""

from __future__ import annotations

import shapely

__all__ = ["static_obstacles"]


def static_obstacles(world: object, local_obstacles: list) -> list:
    """Every static obstacle of a voyage: the map's, the land beyond its boundary, the local.

    Parameters
    ----------
    world : Map or None
        The map; its boundary is the edge of the water.
    local_obstacles : list of shapely Polygons
        Obstacles only the local planner sees.

    Returns
    -------
    list of shapely geometries
        The map's obstacles, the region outside the boundary (a frame 100 m wide around it)
        and the local obstacles [m].
    """
    out = []
    if world is not None:
        out += list(world.obstacles)
        water = world.boundary
        minx, miny, maxx, maxy = water.bounds
        out.append(shapely.box(minx - 100, miny - 100, maxx + 100, maxy + 100).difference(water))
    return out + list(local_obstacles)
