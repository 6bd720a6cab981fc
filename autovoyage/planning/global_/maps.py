"""Maps of the operation area: a boundary polygon and obstacle polygons in local NED metres.

The boundary may have holes (islands drawn as holes of the water area); they are land like
the obstacles. A map read from a geographic file carries its :class:`LocalProjection`, the
way back to longitude/latitude. Files: :mod:`autovoyage.planning.global_.geojson`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon, box

from autovoyage.errors import InputError
from autovoyage.planning.global_.geo import LocalProjection

__all__ = ["DEFAULT_MARGIN", "Map"]

DEFAULT_MARGIN = 10.0  # m: boundary margin around the obstacles when none is given


def _valid_polygon(geom: object, what: str) -> Polygon:
    if not isinstance(geom, Polygon) or geom.is_empty:
        raise InputError(f"{what} must be a non-empty polygon, got {type(geom).__name__}")
    if not geom.is_valid:
        raise InputError(f"{what} is not a valid polygon: {shapely.is_valid_reason(geom)}")
    if geom.area <= 0:
        raise InputError(f"{what} has zero area")
    return geom


@dataclass(frozen=True)
class Map:
    """Operation area and obstacles (shapely polygons, coordinates (x_north, y_east) in m).

    Made from polygons directly, or by :meth:`from_coordinates` or :func:`load_geojson`.

    Parameters
    ----------
    boundary : shapely.Polygon
        The operation area.
    obstacles : tuple of shapely.Polygon
        Obstacles, each valid and non-empty.
    projection : LocalProjection or None, optional
        For a map read from longitude/latitude: the projection to the local frame. None for
        a map drawn in local metres.

    Raises
    ------
    InputError
        A polygon that is empty, invalid or of zero area.
    """

    boundary: Polygon
    obstacles: tuple[Polygon, ...]
    projection: LocalProjection | None = None

    def __post_init__(self) -> None:
        _valid_polygon(self.boundary, "the boundary")
        for i, obstacle in enumerate(self.obstacles):
            _valid_polygon(obstacle, f"obstacle {i}")

    @classmethod
    def from_coordinates(
        cls, obstacles: list, boundary: list | None = None, *, margin: float = DEFAULT_MARGIN
    ) -> Map:
        """Build from coordinate lists: ``obstacles = [[[x, y], ...], ...]``, ``boundary``.

        Parameters
        ----------
        obstacles : list of array_like, each shape (n, 2)
            One ring [[x, y], ...] of at least 3 points per obstacle [m, NED].
        boundary : array_like, shape (n, 2), optional
            Ring of the operation area; None: the obstacles' bounding box grown by ``margin``.
        margin : float, optional
            Growth of that bounding box [m]; unused with a ``boundary``.

        Returns
        -------
        Map
            The validated map.

        Raises
        ------
        InputError
            Coordinates that are not finite numbers, a ring of fewer than 3 points, an
            invalid polygon, or neither obstacles nor a boundary.
        """
        polys = []
        for i, ring in enumerate(obstacles):
            polys.append(_valid_polygon(_polygon(ring, f"obstacle {i}"), f"obstacle {i}"))
        if boundary is not None:
            outer = _valid_polygon(_polygon(boundary, "the boundary"), "the boundary")
        else:
            outer = _bounding_box(polys, margin)
        return cls(outer, tuple(polys))

    def obstacle_union(self) -> shapely.Geometry:
        """Return the union of all obstacles (an empty geometry when there are none).

        Returns
        -------
        shapely.Geometry
            A Polygon or MultiPolygon [m, NED]; an empty Polygon on a map without obstacles.
        """
        return shapely.union_all(self.obstacles) if self.obstacles else Polygon()

    def land(self) -> tuple[Polygon, ...]:
        """Return every polygon of land inside the boundary: the obstacles, then the holes.

        Returns
        -------
        tuple of shapely.Polygon
            ``obstacles`` followed by one polygon per hole of the boundary [m, NED].
        """
        return self.obstacles + tuple(Polygon(h) for h in self.boundary.interiors)


def _polygon(ring: object, what: str) -> Polygon:
    try:
        arr = np.asarray(ring, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what}: coordinates must be [[x, y], ...] numbers") from exc
    if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < 3:
        raise InputError(f"{what}: needs at least 3 points [[x, y], ...], got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what}: coordinates must be finite")
    return Polygon(arr)


def _bounding_box(polys: list[Polygon], margin: float) -> Polygon:
    if not polys:
        raise InputError("a map without obstacles needs a boundary")
    minx, miny, maxx, maxy = shapely.total_bounds(polys)
    return box(minx - margin, miny - margin, maxx + margin, maxy + margin)
