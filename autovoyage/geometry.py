"""A union of polygons that never drops one of them.

GEOS' union (``shapely.union_all``; GEOS 3.14.1 with shapely 2.2 here) can lose whole input
polygons on nearly degenerate input (libgeos/geos#965, "Polygon disappears in
unaryUnion", open): the five valid rectangles of one COLREG encounter's zones, touching along
nearly collinear edges, came back as 78 of their 137 m^2, and the own ship was led through
the water the lost ones closed. :func:`union_all` checks GEOS' result and, where a part is
missing, redoes the union with snap-rounding (OverlayNG on a fixed grid, robust by
construction) on a grid a billionth of the coordinates' size, then one part at a time; where
GEOS got it right the result is GEOS' own, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely

__all__ = ["union_all"]

GRID = 1e-9  # snap-rounding grid of the fallback, relative to the coordinates' size


def _keeps(merged: shapely.Geometry, parts: np.ndarray) -> bool:
    """Whether ``merged`` covers a point on the surface of every part."""
    return bool(np.all(shapely.covers(merged, shapely.point_on_surface(parts))))


def union_all(geometries: Sequence[shapely.Geometry | None]) -> shapely.Geometry:
    """Return the union of ``geometries``, with every part of every one of them in it.

    Parameters
    ----------
    geometries : sequence of shapely.Geometry or None
        Polygons, MultiPolygons, collections [m]; None and empty geometries count for nothing.

    Returns
    -------
    shapely.Geometry
        ``shapely.union_all(geometries)`` when it covers a point on the surface of every
        part of every input (MultiPolygons and collections taken apart); otherwise the
        snap-rounded union (grid :data:`GRID` times the largest coordinate or extent, which
        moves vertices by at most that much), or failing that the parts merged one at a time.

    Raises
    ------
    RuntimeError
        No way of forming the union keeps every part (never seen).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> union_all([box(0, 0, 1, 1), None, box(1, 0, 2, 1)]).area
    2.0
    >>> union_all([]).is_empty
    True
    """
    geoms = np.asarray(list(geometries), dtype=object)
    if geoms.size:
        geoms = geoms[~(shapely.is_missing(geoms) | shapely.is_empty(geoms))]
    merged = shapely.union_all(geoms)
    if not geoms.size:
        return merged
    parts = shapely.get_parts(geoms)
    parts = parts[~shapely.is_empty(parts)]
    if not parts.size or _keeps(merged, parts):
        return merged
    x0, y0, x1, y1 = shapely.total_bounds(parts)
    size = max(x1 - x0, y1 - y0, abs(x0), abs(y0), abs(x1), abs(y1), 1.0)
    merged = shapely.union_all(parts, grid_size=GRID * size)
    if _keeps(merged, parts):
        return merged
    merged = parts[0]
    for part in parts[1:]:
        merged = shapely.union(merged, part)
    if _keeps(merged, parts):
        return merged
    raise RuntimeError(f"GEOS lost part of a union of {len(parts)} polygons however formed")
