"""The local frame between two global waypoints and its grid of rectangular cells (ch. 6.2).

Local frame (eq. 6.7-6.8): origin p_k, y axis towards p_k+1, x axis 90 degrees to port of it
(so that (x, y) is right-handed like NED's (north, east)). A point is
p = p_k + x_l e_x + y_l e_y. The operation area is X_w wide across the leg and reaches
``extension`` metres past both ends; cells are ``cell = (along, across)`` metres, longer along
the leg (the thesis' 4 m x 1 m). Arrays are indexed [i across, j along].

A grid may hold only some of the leg's columns (stations along it): ``columns = (j0, n)`` is
the moving window of :class:`~autovoyage.planning.binn.planner.LocalPlanner` on long legs.
Its cells are exactly the leg's cells j0 ... j0 + n - 1 (:attr:`LocalGrid.leg_shape` counts
them all), indexed from 0; nothing is allocated for the columns outside it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely

from autovoyage.errors import InputError
from autovoyage.inputs import real, show, vector
from autovoyage.types import FloatArray

__all__ = ["MIN_SHARE", "LocalGrid"]

MIN_SHARE = 0.01  # least share of a cell's length a box may span (a share of 1e-300 gave
# boxes of no length that nothing intersects: a zone went unseen)


@dataclass(frozen=True)
class LocalGrid:
    """Grid of cells in the local frame from ``p_k`` to ``p_next``.

    Parameters
    ----------
    p_k, p_next : ndarray, shape (2,)
        Global waypoints [m, NED].
    cell : (float, float)
        Cell size (along, across) the leg [m].
    width : float
        X_w, width of the operation area across the leg [m].
    extension : float
        How far the area reaches past each end of the leg [m].
    columns : (int, int) or None
        ``(j0, n)``: the grid is the window of the leg's columns j0 ... j0 + n - 1; None: all
        of them.
    """

    p_k: FloatArray
    p_next: FloatArray
    cell: tuple[float, float] = (4.0, 1.0)
    width: float = 20.0
    extension: float = 5.0
    columns: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        try:
            p_k, p_next = (np.array(vector(np.asarray(p).reshape(-1).tolist() if isinstance(
                p, np.ndarray) else p, name, 2)) for p, name in ((self.p_k, "p_k"),
                                                                  (self.p_next, "p_next")))
        except InputError as exc:
            raise InputError(f"the leg's waypoints must be finite points (x, y): {exc}") from None
        length = float(np.linalg.norm(p_next - p_k))
        cell = self.cell.tolist() if isinstance(self.cell, np.ndarray) else self.cell
        try:
            along, across = vector(cell, "cell", 2, lo=0, lo_open=True, unit="m")
        except InputError:
            raise InputError(f"`cell` sizes must be positive, got {show(self.cell)}") from None
        width = real(self.width, "width", lo=0, lo_open=True, unit="m")
        extension = real(self.extension, "extension", lo=0, unit="m")
        object.__setattr__(self, "cell", (along, across))
        object.__setattr__(self, "width", width)
        object.__setattr__(self, "extension", extension)
        if length <= 0:
            raise InputError("the leg has zero length: p_k equals p_k+1")
        if along > length or across > self.width:
            raise InputError(
                f"cell {along:g} m x {across:g} m is larger than the leg ({length:.3g} m long, "
                f"{self.width:g} m wide); use smaller cells"
            )
        object.__setattr__(self, "p_k", p_k)
        object.__setattr__(self, "p_next", p_next)
        if self.columns is not None:
            j0, n = (int(c) for c in self.columns)
            if not (0 <= j0 and n >= 1 and j0 + n <= self.leg_shape[1]):
                raise InputError(f"`columns` {self.columns} do not lie within the leg's "
                                 f"{self.leg_shape[1]} columns")  # fmt: skip
            object.__setattr__(self, "columns", (j0, n))

    @cached_property
    def length(self) -> float:
        """Length of the leg [m]."""
        return float(np.linalg.norm(self.p_next - self.p_k))

    @cached_property
    def e_y(self) -> FloatArray:
        """Unit vector along the leg (NED)."""
        return (self.p_next - self.p_k) / self.length

    @cached_property
    def e_x(self) -> FloatArray:
        """Unit vector across the leg, 90 degrees to port of e_y (NED)."""
        ey = self.e_y
        return np.array([ey[1], -ey[0]])

    @cached_property
    def leg_shape(self) -> tuple[int, int]:
        """(n_across, n_along) of the whole leg's grid, whatever the window."""
        along, across = self.cell
        n_along = int(np.ceil((self.length + 2 * self.extension) / along - 1e-9))
        n_across = int(np.ceil(self.width / across - 1e-9))
        return n_across, n_along

    @property
    def shape(self) -> tuple[int, int]:
        """(n_across, n_along) of this grid: the window's when ``columns`` is set."""
        n_across, n_along = self.leg_shape
        return (n_across, n_along) if self.columns is None else (n_across, self.columns[1])

    @property
    def j0(self) -> int:
        """The leg's column index of this grid's column 0."""
        return 0 if self.columns is None else self.columns[0]

    def _origin(self) -> FloatArray:
        """Local coordinates (x_l, y_l) of the corner of cell [0, 0]."""
        return self._corner

    @cached_property
    def _corner(self) -> FloatArray:
        """:meth:`_origin`, computed once (the grid is frozen)."""
        n_across, n_along = self.leg_shape
        along, across = self.cell
        span_y = n_along * along
        y0 = 0.5 * self.length - 0.5 * span_y + self.j0 * along  # the leg's grid, centred
        x0 = -0.5 * n_across * across
        return np.array([x0, y0])

    def leg_column(self, p: FloatArray) -> int:
        """Return the leg's column index (unbounded) of the station of the NED point ``p``.

        Parameters
        ----------
        p : array_like, shape (2,)
            Point (north, east) [m].

        Returns
        -------
        int
            ``j0`` plus the column of ``p`` in this grid (may lie outside it).
        """
        along = self.cell[0]
        _, y0 = self._origin()
        yl = self.to_local(np.asarray(p, dtype=float))[1]
        return self.j0 + int(np.floor((yl - y0) / along))

    def to_ned(self, local: FloatArray) -> FloatArray:
        """Convert local coordinates [x_l, y_l] to NED (eq. 6.7).

        Parameters
        ----------
        local : array_like, shape (..., 2)
            Points (x_l across, y_l along the leg) in the local frame [m].

        Returns
        -------
        ndarray, shape (..., 2)
            The same points (north, east) [m].
        """
        local = np.asarray(local, dtype=float)
        return self.p_k + local[..., :1] * self.e_x + local[..., 1:2] * self.e_y

    def to_local(self, ned: FloatArray) -> FloatArray:
        """Convert NED points to the local frame, the inverse of :meth:`to_ned`.

        Parameters
        ----------
        ned : array_like, shape (..., 2)
            Points (north, east) [m].

        Returns
        -------
        ndarray, shape (..., 2)
            Their local coordinates [x_l, y_l] relative to ``p_k`` [m].
        """
        d = np.asarray(ned, dtype=float) - self.p_k
        return np.stack([d @ self.e_x, d @ self.e_y], axis=-1)

    def centre(self, i: int, j: int) -> FloatArray:
        """Return the NED centre of cell [i, j].

        Parameters
        ----------
        i, j : int
            Cell index across and along the leg.

        Returns
        -------
        ndarray, shape (2,)
            Centre (north, east) [m].
        """
        along, across = self.cell
        x0, y0 = self._origin()
        return self.to_ned(np.array([x0 + (i + 0.5) * across, y0 + (j + 0.5) * along]))

    def centres(self) -> FloatArray:
        """Return the NED centres of all cells.

        Returns
        -------
        ndarray, shape (n_across, n_along, 2)
            ``centres()[i, j]`` is :meth:`centre` ``(i, j)`` [m].
        """
        n_across, n_along = self.shape
        along, across = self.cell
        x0, y0 = self._origin()
        xl = x0 + (np.arange(n_across) + 0.5) * across
        yl = y0 + (np.arange(n_along) + 0.5) * along
        local = np.stack(np.meshgrid(xl, yl, indexing="ij"), axis=-1)
        return self.to_ned(local)

    def cell_of(self, p: FloatArray) -> tuple[int, int] | None:
        """Return the cell [i, j] containing the NED point ``p``, or None outside the area.

        Parameters
        ----------
        p : array_like, shape (2,)
            Point (north, east) [m].

        Returns
        -------
        (int, int) or None
            Index [i across, j along]; None when ``p`` is outside the operation area.
        """
        along, across = self.cell
        x0, y0 = self._origin()
        xl, yl = self.to_local(np.asarray(p, dtype=float))
        i, j = int(np.floor((xl - x0) / across)), int(np.floor((yl - y0) / along))
        n_across, n_along = self.shape
        return (i, j) if 0 <= i < n_across and 0 <= j < n_along else None

    def cell_boxes(self, along_share: float = 1.0) -> np.ndarray:
        """Return shapely polygons of all cells in NED.

        Parameters
        ----------
        along_share : float, optional
            Share of each cell's length along the leg, about its centre, that the box
            spans (the full width across always), at least :data:`MIN_SHARE`; 1 (default):
            the whole cell.

        Returns
        -------
        ndarray of shapely.Polygon, shape (n_across, n_along)
            The rectangle of each cell, corners (north, east) [m].
        """
        if not (isinstance(along_share, int | float | np.floating)
                and not isinstance(along_share, bool)
                and MIN_SHARE <= along_share <= 1):  # fmt: skip
            raise InputError(f"`along_share` must be a share in [{MIN_SHARE:g}, 1], got "
                             f"{along_share!r}")  # fmt: skip
        n_across, n_along = self.shape
        along, across = self.cell
        x0, y0 = self._origin()
        xs = x0 + np.arange(n_across + 1) * across
        ys = y0 + np.arange(n_along) * along
        trim = 0.5 * (1.0 - along_share) * along
        lo, hi = np.meshgrid(xs, ys + trim, indexing="ij"), np.meshgrid(xs, ys + along - trim,
                                                                         indexing="ij")
        lo, hi = np.stack(lo, axis=-1), np.stack(hi, axis=-1)
        quad = np.stack([lo[:-1], lo[1:], hi[1:], hi[:-1]], axis=2)
        return shapely.polygons(self.to_ned(quad))

    def touched_by(self, geometry: shapely.Geometry | Sequence[shapely.Geometry], *,
                   min_area: float = 0.0, along_share: float = 1.0) -> np.ndarray:  # fmt: skip
        """Return the boolean mask of the cells that a geometry, or any of several, touches.

        Several geometries are tested one by one, not through their union: GEOS' union
        (3.14.1, shapely 2.2) of a few valid rectangles that touch along nearly collinear
        edges has been seen to drop some of them, silently, which opened water that a
        vessel's COLREG zone closes.

        Parameters
        ----------
        geometry : shapely.Geometry or sequence of shapely.Geometry
            Obstacles in NED [m].
        min_area : float, optional
            Overlap with a geometry that a cell must exceed to count [m^2]; 0 (default):
            any contact, touching its edge included.
        along_share : float, optional
            Share of each cell's length along the leg, about its centre, that a geometry
            must reach into (:meth:`cell_boxes`; ``min_area`` is then the overlap with that
            part); 1 (default): anywhere in the cell. A geometry that reaches into no cell's
            part (a thin one across the boundary of two) counts wherever it overlaps a cell
            by more than the same share of it: none goes unseen.

        Returns
        -------
        ndarray of bool, shape (n_across, n_along)
            True where a cell's rectangle intersects a geometry (touching its edge counts,
            with ``min_area`` 0) or overlaps one by more than ``min_area``.
        """
        if not (isinstance(min_area, int | float) and 0 <= min_area < np.inf):
            raise InputError(f"`min_area` must be a finite area >= 0 in m^2, got {min_area!r}")
        geoms = np.asarray([geometry] if isinstance(geometry, shapely.Geometry)
                           else list(geometry), dtype=object)  # fmt: skip
        pairs = _overlaps(geoms, self.cell_boxes(along_share).ravel(), min_area)
        hits = [pairs[1]]
        unseen = np.setdiff1d(np.arange(geoms.size), pairs[0])
        if along_share < 1 and unseen.size:
            hits.append(_overlaps(geoms[unseen], self.cell_boxes().ravel(),
                                  min_area / along_share)[1])  # fmt: skip
        mask = np.zeros(self.shape, dtype=bool).ravel()
        mask[np.concatenate(hits)] = True
        return mask.reshape(self.shape)


def _overlaps(geoms: np.ndarray, boxes: np.ndarray, min_area: float) -> np.ndarray:
    """(geometry, box) index pairs, shape (2, n), of the boxes each geometry intersects
    (``min_area`` 0) or overlaps by more than ``min_area`` [m^2]."""
    pairs = np.asarray(shapely.STRtree(boxes).query(geoms, predicate="intersects"))
    if min_area > 0 and pairs.size:
        # a box covered whole needs no area; the others are measured
        whole = shapely.covers(geoms[pairs[0]], boxes[pairs[1]])
        part = np.flatnonzero(~whole)
        area = shapely.area(shapely.intersection(geoms[pairs[0, part]], boxes[pairs[1, part]]))
        keep = whole.copy()
        keep[part] = area > min_area
        pairs = pairs[:, keep]
    return pairs
