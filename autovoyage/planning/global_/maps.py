"""Maps of the operation area: a boundary polygon and obstacle polygons in local NED metres.

GeoJSON input: a FeatureCollection whose coordinates are ``[x_north, y_east]`` in metres.
Polygon and MultiPolygon features are obstacles, except one feature with
``"properties": {"role": "boundary"}``, the operation area. Without it, the boundary is the
obstacles' bounding box grown by ``margin``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, box, shape

from autovoyage.errors import InputError

__all__ = ["Map", "load_geojson"]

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

    Raises
    ------
    InputError
        A polygon that is empty, invalid or of zero area.
    """

    boundary: Polygon
    obstacles: tuple[Polygon, ...]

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


def load_geojson(path: Path | str, *, margin: float = DEFAULT_MARGIN) -> Map:
    """Read a map from a GeoJSON FeatureCollection (see the module docstring).

    Parameters
    ----------
    path : path-like
        The GeoJSON file, coordinates [x_north, y_east] in m.
    margin : float, optional
        Without a boundary feature: how far the boundary box reaches past the obstacles [m].

    Returns
    -------
    Map
        Its boundary and obstacles, MultiPolygon features split into their polygons.

    Raises
    ------
    InputError
        Empty or unreadable file, not a FeatureCollection, two boundaries, a feature that is
        not a polygon, or an invalid polygon (with shapely's reason).
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"cannot read map {path}: {exc.strerror}") from exc
    if not text.strip():
        raise InputError(f"map file {path} is empty")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"map file {path} is not valid JSON: {exc.msg} (line {exc.lineno})"
        ) from exc
    if not isinstance(data, dict) or data.get("type") != "FeatureCollection":
        raise InputError(f"map file {path} must hold a GeoJSON FeatureCollection")
    features = data.get("features") or []
    if not features:
        raise InputError(f"map file {path} has no features")
    boundary, obstacles = None, []
    for i, feature in enumerate(features):
        try:
            geom = shape(feature["geometry"])
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise InputError(f"feature {i} of {path} has no readable geometry: {exc}") from exc
        role = (feature.get("properties") or {}).get("role")
        parts = list(geom.geoms) if isinstance(geom, MultiPolygon) else [geom]
        if role == "boundary":
            if boundary is not None:
                raise InputError(f"{path} has more than one boundary feature (feature {i})")
            if len(parts) != 1:
                raise InputError(f"the boundary (feature {i}) must be one polygon")
            boundary = _valid_polygon(parts[0], f"the boundary (feature {i})")
            continue
        for j, part in enumerate(parts):
            what = f"obstacle feature {i}" + (f" part {j}" if len(parts) > 1 else "")
            obstacles.append(_valid_polygon(part, what))
    if boundary is None:
        boundary = _bounding_box(obstacles, margin)
    return Map(boundary, tuple(obstacles))
