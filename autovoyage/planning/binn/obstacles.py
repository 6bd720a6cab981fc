"""Moving obstacles in the activity landscape, and the COLREG zones the local planner adds.

A moving obstacle (another vessel) is a rectangle L x B around its position, aligned with its
heading, represented ``inflate`` times larger than it is (ch. 6.2.2) so that the vessel reacts
earlier. Past the thesis, the encounter rules are written into the landscape as extra
obstacle cells on the side a rule forbids:

- head-on (COLREG rule 14: the other vessel is ahead and on a near-reciprocal course): the
  own ship must turn to starboard and pass port to port, so the water on the own ship's port
  side of the other vessel is closed;
- crossing from starboard (rule 15: the other vessel is on the own ship's starboard side and
  its course crosses the own ship's from right to left): the own ship gives way and passes
  astern of it, so the water ahead of the other vessel is closed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon

from autovoyage.errors import InputError
from autovoyage.inputs import real, show, vector
from autovoyage.pathgen.stepwise import _finite_point
from autovoyage.types import FloatArray

__all__ = ["MovingObstacle", "colreg_zones", "encounter"]

HEAD_ON_SECTOR = np.deg2rad(22.5)  # bearing and reciprocal-course tolerance of rule 14
CROSSING_SECTOR = (np.deg2rad(5.0), np.deg2rad(112.5))  # starboard bearings of rule 15


def _wrap(a: float) -> float:
    return float(np.angle(np.exp(1j * a)))


@dataclass(frozen=True)
class MovingObstacle:
    """Another vessel: a rectangle L x B moving at constant velocity.

    Parameters
    ----------
    position : array_like, shape (2,)
        Centre (north, east) [m].
    heading : float
        Direction of motion, from north towards east [rad]; the rectangle's long axis.
    speed : float
        Speed along ``heading`` [m/s], >= 0.
    size : (float, float), optional
        Length L and beam B of the vessel [m].
    inflate : float, optional
        Factor >= 1 on L and B in the landscape (ch. 6.2.2).

    Raises
    ------
    InputError
        A position that is not two finite numbers, a heading or speed that is not finite,
        a negative speed, a size that is not positive, or ``inflate`` < 1.
    """

    position: FloatArray
    heading: float
    speed: float
    size: tuple[float, float] = (2.5, 0.4)
    inflate: float = 2.0

    def __post_init__(self) -> None:
        try:
            pos = _finite_point(self.position, "position")
        except InputError:
            raise InputError(f"moving obstacle `position` must be (x, y), got "
                             f"{show(self.position)}") from None  # fmt: skip
        heading = real(self.heading, "moving obstacle heading")
        speed = real(self.speed, "moving obstacle speed", lo=0, unit="m/s")
        size = vector(self.size.tolist() if isinstance(self.size, np.ndarray) else self.size,
                      "moving obstacle size", 2, lo=0, lo_open=True, unit="m")  # fmt: skip
        inflate = real(self.inflate, "moving obstacle inflate", lo=1)
        object.__setattr__(self, "heading", heading)
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "inflate", inflate)
        object.__setattr__(self, "position", pos)

    @property
    def velocity(self) -> FloatArray:
        """NED velocity [m/s]."""
        return self.speed * np.array([np.cos(self.heading), np.sin(self.heading)])

    def moved(self, dt: float) -> MovingObstacle:
        """Return the obstacle ``dt`` seconds later (constant velocity).

        Parameters
        ----------
        dt : float
            Time ahead [s].

        Returns
        -------
        MovingObstacle
            The same vessel at ``position + dt * velocity``.
        """
        return MovingObstacle(self.position + dt * self.velocity, self.heading, self.speed,
                              self.size, self.inflate)  # fmt: skip

    def footprint(self, *, ahead: float = 0.0, side: float = 0.0) -> Polygon:
        """Return the inflated rectangle, optionally grown forward or sideways.

        Parameters
        ----------
        ahead : float, optional
            Growth forward, past the bow [m].
        side : float, optional
            Growth to the vessel's port side [m]; negative: to starboard.

        Returns
        -------
        shapely.Polygon
            ``inflate`` times (L, B) about ``position``, aligned with ``heading``, plus the
            growth; corners (north, east) [m].
        """
        length, beam = (self.inflate * s for s in self.size)
        fwd = np.array([np.cos(self.heading), np.sin(self.heading)])
        stb = np.array([-fwd[1], fwd[0]])  # starboard: heading + 90 degrees in NED
        back, front = -length / 2, length / 2 + ahead
        left, right = -beam / 2 - max(side, 0.0), beam / 2 + max(-side, 0.0)
        corners = [(back, left), (front, left), (front, right), (back, right)]
        return Polygon([self.position + a * fwd + b * stb for a, b in corners])


def encounter(own_position: FloatArray, own_heading: float, other: MovingObstacle) -> str:
    """Classify the encounter with ``other``: "head-on", "crossing-starboard" or "none".

    Parameters
    ----------
    own_position : array_like, shape (2,)
        Own ship (north, east) [m].
    own_heading : float
        Own ship's heading [rad].
    other : MovingObstacle
        The other vessel.

    Returns
    -------
    str
        "head-on" (COLREG rule 14), "crossing-starboard" (rule 15, the other vessel coming
        from starboard) or "none", also whenever ``other`` is not moving.
    """
    d = other.position - np.asarray(own_position, dtype=float)
    bearing = _wrap(np.arctan2(d[1], d[0]) - own_heading)  # relative, + to starboard
    course = _wrap(other.heading - own_heading)
    if other.speed <= 0:
        return "none"
    if abs(bearing) < HEAD_ON_SECTOR and abs(abs(course) - np.pi) < HEAD_ON_SECTOR:
        return "head-on"
    lo, hi = CROSSING_SECTOR
    # crossing from starboard: it sits to starboard and heads across to port (course ~ -90)
    if lo < bearing < hi and -np.pi + HEAD_ON_SECTOR < course < -HEAD_ON_SECTOR:
        return "crossing-starboard"
    return "none"


def colreg_zones(own_position: FloatArray, own_heading: float, other: MovingObstacle, *,
                 reach: float = 8.0) -> list[Polygon]:  # fmt: skip
    """Return the extra obstacle polygons that make the landscape obey rules 14 and 15.

    Parameters
    ----------
    own_position : array_like, shape (2,)
        Own ship [m, NED].
    own_heading : float
        Own heading [rad].
    other : MovingObstacle
        The vessel met; its :func:`encounter` decides the zone.
    reach : float, optional
        How far a zone reaches past the other vessel's footprint [m].

    Returns
    -------
    list of shapely.Polygon
        Head-on: its footprint grown ``reach`` to its starboard (the own ship's port side of
        it); crossing from starboard: grown ``reach`` ahead of it; otherwise none.
    """
    kind = encounter(own_position, own_heading, other)
    if kind == "head-on":
        # close the own ship's port side of the other vessel: on the other vessel, that is
        # its starboard side (the two headings are reciprocal)
        return [other.footprint(side=-reach)]
    if kind == "crossing-starboard":
        return [other.footprint(ahead=reach)]  # pass astern: close the water ahead of it
    return []
