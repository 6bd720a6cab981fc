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
from autovoyage.geometry import union_all
from autovoyage.inputs import MAX_COORDINATE, real, show, vector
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
    far = max(abs(c) for c in geom.bounds)
    if far > MAX_COORDINATE:
        raise InputError(f"{what} reaches {far:.3g} m from the origin, beyond the local frame's "
                         f"{MAX_COORDINATE:g} m; use coordinates in metres near the origin")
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
        if not isinstance(self.obstacles, tuple | list):
            raise InputError(f"`obstacles` must be a tuple of polygons, got {show(self.obstacles)}")
        for i, obstacle in enumerate(self.obstacles):
            _valid_polygon(obstacle, f"obstacle {i}")
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        if self.projection is not None and not isinstance(self.projection, LocalProjection):
            raise InputError(f"`projection` must be a LocalProjection or None, got "
                             f"{show(self.projection)}")  # fmt: skip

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
        if isinstance(obstacles, np.ndarray):
            obstacles = list(obstacles)
        if not isinstance(obstacles, list | tuple):
            raise InputError(f"`obstacles` must be a list of rings [[[x, y], ...], ...], got "
                             f"{show(obstacles)}")  # fmt: skip
        margin = real(margin, "margin", lo=0, unit="m")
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
        return union_all(self.obstacles) if self.obstacles else Polygon()

    def land(self) -> tuple[Polygon, ...]:
        """Return every polygon of land inside the boundary: the obstacles, then the holes.

        Returns
        -------
        tuple of shapely.Polygon
            ``obstacles`` followed by one polygon per hole of the boundary [m, NED].
        """
        return self.obstacles + tuple(Polygon(h) for h in self.boundary.interiors)


def _polygon(ring: object, what: str) -> Polygon:
    if isinstance(ring, np.ndarray):
        ring = ring.tolist()
    if not isinstance(ring, list | tuple) or len(ring) < 3:
        shape = np.shape(ring) if isinstance(ring, list | tuple) else type(ring).__name__
        raise InputError(f"{what}: needs at least 3 points [[x, y], ...], got {show(ring)} "
                         f"({shape})")  # fmt: skip
    try:
        points = [vector(p, f"{what}[{k}]", 2) for k, p in enumerate(ring)]
    except InputError as exc:
        raise InputError(f"{what}: coordinates must be finite [[x, y], ...] numbers: {exc}") from None
    return Polygon(points)


def _bounding_box(polys: list[Polygon], margin: float) -> Polygon:
    if not polys:
        raise InputError("a map without obstacles needs a boundary")
    minx, miny, maxx, maxy = shapely.total_bounds(polys)
    return box(minx - margin, miny - margin, maxx + margin, maxy + margin)
