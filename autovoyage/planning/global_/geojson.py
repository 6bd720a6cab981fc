"""Maps as GeoJSON files: RFC 7946 longitude/latitude, or local NED metres with a frame member.

A FeatureCollection. Polygon and MultiPolygon features are obstacles (land), except one
feature with ``"properties": {"role": "boundary"}``, the operation area (water; its holes are
land too). Without a boundary, it is the obstacles' bounding box grown by ``margin``.

Coordinates are read one of two ways:

* **RFC 7946** (no frame member): ``[longitude, latitude]`` in degrees, WGS 84, as QGIS,
  OSM exports, geojson.io and GSHHG-derived files write them. The map is projected to a local
  NED frame centred on it (:class:`~autovoyage.planning.global_.geo.LocalProjection`,
  azimuthal equidistant; its distortion is documented there) and keeps that projection.
* **Local metres**: the FeatureCollection carries the top-level member
  ``"autovoyage:frame": "local_ned"`` and coordinates are ``[x_north, y_east]`` in metres.

A file without the member whose coordinates cannot be longitude/latitude is refused, and the
error names the member.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, mapping, shape

from autovoyage.errors import InputError
from autovoyage.inputs import MAX_COORDINATE, load_json, real, show
from autovoyage.planning.global_.geo import MAX_SCALE_ERROR, LocalProjection
from autovoyage.planning.global_.maps import DEFAULT_MARGIN, Map, _bounding_box, _valid_polygon
from autovoyage.types import FloatArray

__all__ = ["FRAME_LOCAL_NED", "FRAME_MEMBER", "load_geojson", "write_geojson"]

FRAME_MEMBER = "autovoyage:frame"  # top-level member of a FeatureCollection in local metres
FRAME_LOCAL_NED = "local_ned"  # its one value: coordinates [x_north, y_east] in m


def _read_collection(path: Path) -> dict:
    # NaN and Infinity are read as numbers here, to be refused by their key path below
    data = load_json(path, "map file", constants=True)
    if not isinstance(data, dict) or data.get("type") != "FeatureCollection":
        got = data.get("type") if isinstance(data, dict) else type(data).__name__
        raise InputError(f"map file {path} must hold a GeoJSON FeatureCollection, got "
                         f"{show(got)}")  # fmt: skip
    return data


# GeoJSON geometry types, the depth of their coordinate arrays and whether a map takes them
_DEPTH = {"Polygon": 3, "MultiPolygon": 4}
_OTHER = ("Point", "MultiPoint", "LineString", "MultiLineString", "GeometryCollection")


def _coordinates(value: object, depth: int, key: str) -> None:
    """Check a GeoJSON coordinate array of ``depth`` levels (positions of 2-3 finite reals)."""
    if not isinstance(value, list):
        raise InputError(f"`{key}` must be an array, got {show(value)}")
    if depth == 1:
        if not 2 <= len(value) <= 3:
            raise InputError(f"`{key}` must be a position [x, y], got {show(value)}")
        for k, c in enumerate(value):
            if isinstance(c, bool) or not isinstance(c, int | float):
                raise InputError(f"`{key}[{k}]` must be a number, got {show(c)}")
            if not math.isfinite(c):
                raise InputError(f"`{key}[{k}]` must be a finite number, got {show(c)}")
            if abs(c) > MAX_COORDINATE:
                raise InputError(f"`{key}[{k}]` = {c:g} lies beyond {MAX_COORDINATE:g} (m of a "
                                 "local frame; degrees are within 180)")  # fmt: skip
        return
    if depth >= 3 and not value:  # an obstacle or boundary that would vanish in silence
        what = "a polygon needs its outer ring" if depth == 3 else "a MultiPolygon needs a polygon"
        raise InputError(f"`{key}` is empty: {what}")
    for k, item in enumerate(value):
        _coordinates(item, depth - 1, f"{key}[{k}]")
    if depth == 2 and len(value) < 4:
        raise InputError(f"`{key}` must be a closed ring of at least 4 positions, got "
                         f"{len(value)}")  # fmt: skip


def _geometries(data: dict, path: Path) -> list[tuple[str | None, list[Polygon], int]]:
    features = data.get("features")
    if not isinstance(features, list):
        raise InputError(f"map file {path}: `features` must be an array of Features, got "
                         f"{show(features)}")  # fmt: skip
    if not features:
        raise InputError(f"map file {path} has no features")
    out = []
    for i, feature in enumerate(features):
        key = f"features[{i}]"
        if not isinstance(feature, dict) or feature.get("type") != "Feature":
            got = feature.get("type") if isinstance(feature, dict) else feature
            raise InputError(f"map file {path}: `{key}` must be a Feature, got {show(got)}")
        props = feature.get("properties")
        if props is not None and not isinstance(props, dict):
            raise InputError(f"map file {path}: `{key}.properties` must be an object or null, "
                             f'got {show(props)}; a boundary has {{"role": "boundary"}}')
        role = (props or {}).get("role")
        if role is not None and not isinstance(role, str):
            raise InputError(f"map file {path}: `{key}.properties.role` must be a string, got "
                             f"{show(role)}")  # fmt: skip
        geometry = feature.get("geometry")
        if not isinstance(geometry, dict):
            raise InputError(f"map file {path}: `{key}.geometry` must be a geometry object, "
                             f"got {show(geometry)}")  # fmt: skip
        kind = geometry.get("type")
        if not isinstance(kind, str) or kind not in _DEPTH:
            what = "is not an area" if kind in _OTHER else "is not a GeoJSON geometry type"
            raise InputError(f"map file {path}: `{key}.geometry.type` = {show(kind)} {what}; a "
                             "map takes Polygon and MultiPolygon")  # fmt: skip
        _coordinates(geometry.get("coordinates"), _DEPTH[kind], f"{key}.geometry.coordinates")
        try:
            geom = shape(geometry)
        except (KeyError, TypeError, ValueError, AttributeError, shapely.errors.GEOSException
                ) as exc:  # fmt: skip
            raise InputError(f"map file {path}: `{key}.geometry` cannot be read: {exc}") from exc
        parts = list(geom.geoms) if isinstance(geom, MultiPolygon) else [geom]
        out.append((role, parts, i))
    return out


def _check_lonlat(items: list, path: Path) -> FloatArray:
    coords = []
    for _, parts, i in items:
        for part in parts:
            xy = shapely.get_coordinates(part)
            bad = (np.abs(xy[:, 0]) > 180.0) | (np.abs(xy[:, 1]) > 90.0) | ~np.isfinite(xy).all(1)
            if np.any(bad):
                x, y = xy[np.flatnonzero(bad)[0]]
                raise InputError(
                    f"map file {path}: feature {i} has the point ({x:g}, {y:g}), which is not "
                    f"[longitude, latitude] (RFC 7946); a map in local metres [x_north, y_east] "
                    f'needs the top-level member "{FRAME_MEMBER}": "{FRAME_LOCAL_NED}"'
                )
            coords.append(xy)
    return np.vstack(coords)


def load_geojson(path: Path | str, *, margin: float = DEFAULT_MARGIN) -> Map:
    """Read a map from a GeoJSON FeatureCollection (see the module docstring).

    Parameters
    ----------
    path : path-like
        The GeoJSON file: RFC 7946 [lon, lat] in degrees, or [x_north, y_east] in m with
        ``"autovoyage:frame": "local_ned"``.
    margin : float, optional
        Without a boundary feature: how far the boundary box reaches past the obstacles [m,
        in the local frame].

    Returns
    -------
    Map
        Its boundary and obstacles in local NED metres, MultiPolygon features split into
        their polygons; ``projection`` set for a geographic file.

    Raises
    ------
    InputError
        Empty or unreadable file, not a FeatureCollection, an unknown frame, coordinates that
        cannot be lon/lat in a file without the frame member, two boundaries, a feature that
        is not a polygon, an invalid polygon (with shapely's reason), or a map too large for
        one local frame.

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> square = [[[10.60, 59.20], [10.61, 59.20], [10.61, 59.21], [10.60, 59.21], [10.60, 59.20]]]
    >>> doc = {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},
    ...        "geometry": {"type": "Polygon", "coordinates": square}}]}
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "islet.geojson"
    >>> _ = path.write_text(json.dumps(doc))
    >>> world = load_geojson(path)
    >>> round(world.obstacles[0].bounds[2] - world.obstacles[0].bounds[0])  # 0.01 deg north, m
    1114
    >>> doc["features"][0]["geometry"]["coordinates"] = [[[0, 0], [500, 0], [500, 9], [0, 0]]]
    >>> _ = path.write_text(json.dumps(doc))
    >>> load_geojson(path)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: map file ...: feature 0 has the point (500, 0), which is not
    [longitude, latitude] (RFC 7946); ... needs the top-level member "autovoyage:frame": ...
    """
    if not isinstance(path, str | Path):
        raise InputError(f"`path` must be a path, got {show(path)}")
    margin = real(margin, "margin", lo=0, unit="m")
    path = Path(path)
    try:
        return _load(path, margin)
    except InputError as exc:
        if str(path) in str(exc):
            raise
        raise InputError(f"map file {path}: {exc}") from None


def _load(path: Path, margin: float) -> Map:
    data = _read_collection(path)
    frame = data.get(FRAME_MEMBER)
    if frame is not None and frame != FRAME_LOCAL_NED:
        raise InputError(
            f'map file {path}: "{FRAME_MEMBER}" = {frame!r} is not a known frame; use '
            f'"{FRAME_LOCAL_NED}" for [x_north, y_east] metres, or leave it out for lon/lat'
        )
    items = _geometries(data, path)
    projection = None
    if frame is None:
        lonlat = _check_lonlat(items, path)
        projection = LocalProjection.centred_on(lonlat)
    boundary, obstacles = None, []
    for role, parts, i in items:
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
    if projection is not None:
        if boundary is not None:
            outline = shapely.get_coordinates(boundary.exterior)
        else:
            outline = shapely.get_coordinates(shapely.box(*shapely.total_bounds(obstacles)))
        err = projection.scale_error(outline)
        if err > MAX_SCALE_ERROR:
            raise InputError(
                f"map file {path} is too large for one local frame: the projection's scale "
                f"error reaches {err:.2g} (> {MAX_SCALE_ERROR:g}); split the map"
            )
        boundary = _project(boundary, projection, "the boundary")
        obstacles = [_project(o, projection, f"obstacle {k}") for k, o in enumerate(obstacles)]
    if boundary is None:
        boundary = _bounding_box(obstacles, margin)
    return Map(boundary, tuple(obstacles), projection)


def _project(poly: Polygon | None, projection: LocalProjection, what: str) -> Polygon | None:
    if poly is None:
        return None
    # shapely hands (x, y) = (lon, lat) arrays; the map's polygons hold (x_north, y_east).
    return _valid_polygon(shapely.transform(poly, projection.to_ned), what)


def write_geojson(world: Map, path: Path | str, *, precision: int = 7) -> None:
    """Write ``world`` as GeoJSON: lon/lat when it has a projection, else local metres.

    Parameters
    ----------
    world : Map
        The map; its boundary is written as the feature with ``"role": "boundary"``.
    path : path-like
        The file to write.
    precision : int, optional
        Decimals of each coordinate (7 decimals of a degree: about 1 cm).
    """
    to_file = world.projection.to_lonlat if world.projection is not None else None

    def feature(poly: Polygon, props: dict) -> dict:
        geom = shapely.transform(poly, to_file) if to_file is not None else poly
        rounded = shapely.transform(geom, lambda xy: np.round(xy, precision))
        return {"type": "Feature", "properties": props, "geometry": mapping(rounded)}

    doc: dict = {"type": "FeatureCollection"}
    if world.projection is None:
        doc[FRAME_MEMBER] = FRAME_LOCAL_NED
    doc["features"] = [feature(world.boundary, {"role": "boundary"})] + [
        feature(o, {}) for o in world.obstacles
    ]
    Path(path).write_text(json.dumps(doc, allow_nan=False) + "\n")
