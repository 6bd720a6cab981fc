"""Local NED frame of a geographic map: WGS 84 longitude/latitude <-> north, east metres.

The projection is azimuthal equidistant on the WGS 84 ellipsoid, centred at the map
(``+proj=aeqd +lat_0 +lon_0 +datum=WGS84``, through pyproj/PROJ). Its x_north axis is grid
north at the centre, y_east grid east.

Distortion: distances and bearings *from the centre* are exact; a length in any other
direction is scaled by k = rho / sin(rho) with rho the angular distance from the centre
(sphere), k - 1 ~ rho^2 / 6 = d^2 / (6 R^2) at d metres from the centre (R = 6371 km):
1.0e-6 (1 mm per km) at 15 km, 8.6e-6 at 45 km, 1.0e-4 at 150 km. Planning lengths and
clearances in the frame are then true to that fraction; :meth:`LocalProjection.scale_error`
gives the largest value over a map (PROJ's meridional and parallel scale factors), and maps
on which it passes :data:`MAX_SCALE_ERROR` are refused.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from autovoyage.errors import InputError
from autovoyage.types import FloatArray

__all__ = ["MAX_SCALE_ERROR", "LocalProjection"]

MAX_SCALE_ERROR = 1e-3  # [-] largest linear scale error accepted over a map (d ~ 470 km)
NEAR_CENTRE = 1e-8  # [deg] closer to the centre (1 mm), the tangent plane is used
EQUATOR_SNAP = 1e-6  # [deg] a centre this close to the equator or meridian 0 is put on it


@dataclass(frozen=True)
class LocalProjection:
    """Azimuthal equidistant projection of WGS 84 at (lon0, lat0), as NED metres.

    Parameters
    ----------
    lon0 : float
        Longitude of the centre [deg], in [-180, 180]; within :data:`EQUATOR_SNAP` of 0 it
        is set to 0.
    lat0 : float
        Latitude of the centre [deg], in (-90, 90); within :data:`EQUATOR_SNAP` of the
        equator it is set to 0.

    Examples
    --------
    >>> proj = LocalProjection(10.6, 59.25)
    >>> ned = proj.to_ned([[10.6, 59.25], [10.6, 59.26]])
    >>> bool(abs(ned[0]).max() < 1e-9), round(float(ned[1, 0]), 1)  # 0.01 deg north
    (True, 1114.0)
    >>> LocalProjection(10.6, 95.0)
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: projection centre `lat0` = 95 must lie in (-90, 90) deg
    """

    lon0: float
    lat0: float
    _forward: object = field(init=False, repr=False, compare=False)  # pyproj.Transformer
    _inverse: object = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.lon0) and -180.0 <= self.lon0 <= 180.0):
            raise InputError(
                f"projection centre `lon0` = {self.lon0:g} must lie in [-180, 180] deg"
            )
        if not (np.isfinite(self.lat0) and -90.0 < self.lat0 < 90.0):
            raise InputError(f"projection centre `lat0` = {self.lat0:g} must lie in (-90, 90) deg")
        for name in ("lon0", "lat0"):
            if abs(getattr(self, name)) < EQUATOR_SNAP:
                # PROJ's aeqd loses up to 5e-6 of its scale for 1e-12 < |lat_0| < 1e-7 deg
                # and drops a |lon_0| of 1e-9 deg (measured, PROJ 9); at 0 it is exact
                object.__setattr__(self, name, 0.0)
        import pyproj  # here: PROJ (0.1 s to import) is only needed for lon/lat maps

        crs = pyproj.CRS.from_proj4(self.proj4)
        wgs84 = pyproj.CRS.from_epsg(4326)
        object.__setattr__(
            self, "_forward", pyproj.Transformer.from_crs(wgs84, crs, always_xy=True)
        )
        object.__setattr__(
            self, "_inverse", pyproj.Transformer.from_crs(crs, wgs84, always_xy=True)
        )

    @property
    def proj4(self) -> str:
        """PROJ string of the projection (easting, northing in m).

        Returns
        -------
        str
            ``+proj=aeqd`` centred at (lon0, lat0) on WGS 84.
        """
        return (
            f"+proj=aeqd +lat_0={self.lat0!r} +lon_0={self.lon0!r} +x_0=0 +y_0=0 "
            "+datum=WGS84 +units=m +no_defs"
        )

    @classmethod
    def centred_on(cls, lonlat: FloatArray) -> LocalProjection:
        """Return the projection centred on the bounding box of ``lonlat``.

        Parameters
        ----------
        lonlat : array_like, shape (n, 2)
            Points [lon, lat] [deg], WGS 84.

        Returns
        -------
        LocalProjection
            Centred at the middle of their longitude and latitude ranges.
        """
        ll = np.asarray(lonlat, dtype=float).reshape(-1, 2)
        lo, hi = ll.min(axis=0), ll.max(axis=0)
        return cls(float(0.5 * (lo[0] + hi[0])), float(0.5 * (lo[1] + hi[1])))

    def to_ned(self, lonlat: FloatArray) -> FloatArray:
        """Project [lon, lat] points to the local frame.

        Parameters
        ----------
        lonlat : array_like, shape (n, 2) or (2,)
            Longitude, latitude [deg], WGS 84.

        Returns
        -------
        ndarray, same shape
            North, east [m] in the local NED frame.
        """
        ll = np.asarray(lonlat, dtype=float)
        flat = ll.reshape(-1, 2)
        east, north = self._forward.transform(flat[:, 0], flat[:, 1], errcheck=True)
        ned = np.column_stack([north, east])
        # PROJ puts points within 1e-10 rad (0.6 mm) of the centre on it; there the frame is
        # the tangent plane to 1e-11 m: meridian and parallel radii of curvature
        d = np.column_stack([flat[:, 1] - self.lat0, (flat[:, 0] - self.lon0 + 180) % 360 - 180])
        near = np.all(np.abs(d) < NEAR_CENTRE, axis=1)
        if np.any(near):
            ned[near] = np.deg2rad(d[near]) * self._radii
        return ned.reshape(ll.shape)

    def to_lonlat(self, ned: FloatArray) -> FloatArray:
        """Return [lon, lat] of local-frame points (the inverse of :meth:`to_ned`).

        Parameters
        ----------
        ned : array_like, shape (n, 2) or (2,)
            North, east [m] in the local NED frame.

        Returns
        -------
        ndarray, same shape
            Longitude, latitude [deg], WGS 84.
        """
        xy = np.asarray(ned, dtype=float)
        flat = xy.reshape(-1, 2)
        lon, lat = self._inverse.transform(flat[:, 1], flat[:, 0], errcheck=True)
        ll = np.column_stack([lon, lat])
        near = np.all(np.abs(flat) < np.deg2rad(NEAR_CENTRE) * self._radii, axis=1)
        if np.any(near):  # the tangent plane, as in to_ned
            d = np.rad2deg(flat[near] / self._radii)
            ll[near] = np.column_stack([self.lon0 + d[:, 1], self.lat0 + d[:, 0]])
        return ll.reshape(xy.shape)

    @property
    def _radii(self) -> FloatArray:
        """Metres per radian of latitude and of longitude at the centre (WGS 84)."""
        a, f = 6378137.0, 1 / 298.257223563
        e2 = f * (2 - f)
        s2 = np.sin(np.deg2rad(self.lat0)) ** 2
        m = a * (1 - e2) / (1 - e2 * s2) ** 1.5  # meridian radius of curvature
        n = a / np.sqrt(1 - e2 * s2)  # prime vertical radius of curvature
        return np.array([m, n * np.cos(np.deg2rad(self.lat0))])

    def scale_error(self, lonlat: FloatArray) -> float:
        """Return the largest linear scale error ``|k - 1|`` of the projection at the points.

        Parameters
        ----------
        lonlat : array_like, shape (n, 2)
            Points [lon, lat] [deg]; for a map, its outline vertices (the error grows with
            the distance from the centre, so it is largest on the outline).

        Returns
        -------
        float
            max over the points of |meridional scale - 1| and |parallel scale - 1| [-].
        """
        import pyproj

        ll = np.asarray(lonlat, dtype=float).reshape(-1, 2)
        f = pyproj.Proj(self.proj4).get_factors(ll[:, 0], ll[:, 1], errcheck=True)
        k = np.concatenate([np.atleast_1d(f.meridional_scale), np.atleast_1d(f.parallel_scale)])
        return float(np.max(np.abs(k - 1.0)))

    def to_json(self) -> dict[str, object]:
        """Return the projection as written to ``route.json`` and summaries.

        Returns
        -------
        dict
            ``{"projection": "aeqd", "lon0": ..., "lat0": ..., "datum": "WGS84"}``.
        """
        return {"projection": "aeqd", "lon0": self.lon0, "lat0": self.lat0, "datum": "WGS84"}
