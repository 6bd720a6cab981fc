"""A union of polygons that never drops one of them.

GEOS' union (``shapely.union_all``; GEOS 3.14.1 with shapely 2.2 here) can lose whole input
polygons on nearly degenerate input (libgeos/geos#965, "Polygon disappears in
unaryUnion", open): the five valid rectangles of one COLREG encounter's zones, touching along
nearly collinear edges, came back as 78 of their 137 m^2, and the own ship was led through
the water the lost ones closed. :func:`union_all` checks GEOS' result and, where a piece is
missing, redoes the union with snap-rounding (OverlayNG on a fixed grid, robust by
construction) on a grid a billionth of the pieces' extent; where GEOS got it right the result
is GEOS' own, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely

__all__ = ["union_all"]

GRID = 1e-9  # snap-rounding grid of the fallback, relative to the pieces' extent


def union_all(geometries: Sequence[shapely.Geometry]) -> shapely.Geometry:
    """Return the union of ``geometries``, with every one of them in it.

    Parameters
    ----------
    geometries : sequence of shapely.Geometry
        Polygons (any geometries) [m].

    Returns
    -------
    shapely.Geometry
        ``shapely.union_all(geometries)`` when it covers a point on the surface of every
        non-empty input; otherwise the snap-rounded union (grid :data:`GRID` times the
        largest extent of the inputs' bounds), which moves vertices by at most that much.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> union_all([box(0, 0, 1, 1), box(1, 0, 2, 1)]).area
    2.0
    >>> union_all([]).is_empty
    True
    """
    geoms = np.asarray(list(geometries), dtype=object)
    if not geoms.size:
        return shapely.union_all(geoms)
    merged = shapely.union_all(geoms)
    pieces = geoms[~shapely.is_empty(geoms)]
    if not pieces.size or bool(np.all(shapely.covers(merged, shapely.point_on_surface(pieces)))):
        return merged
    x0, y0, x1, y1 = shapely.total_bounds(pieces)
    size = max(x1 - x0, y1 - y0, abs(x0), abs(y0), abs(x1), abs(y1), 1.0)
    return shapely.union_all(pieces, grid_size=GRID * size)
