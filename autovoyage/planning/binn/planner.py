"""The local planner between two global waypoints: grid, BINN landscape and next-neuron choice.

At each circle of acceptance (eq. 6.5) the next waypoint is the neighbour cell (8-connected,
diagonals included) that maximises eq. 6.6,

    (1 - diff(theta_n, theta_j) / pi) lambda x_j + (1 - lambda) x_j
        = x_j (1 - lambda diff(theta_n, theta_j) / pi),

compared in logs: log x_j + log(1 - lambda diff / pi), among the neighbours whose activity is
above the current cell's (gradient ascent: the landscape has no local maxima off the target,
so one always exists once it has settled, and the path cannot cycle). The heading term is a
factor in
[1 - lambda, 1], so it attenuates turns but can never outweigh an activity that is larger by
more than 1 / (1 - lambda); added as a constant it would swamp activities that span many
orders of magnitude.

A cell is a point, the vessel is not. :meth:`LocalPlanner.decide` takes an optional ``accept``
test of a candidate waypoint, e.g. that the hull swept along the path segment to it stays a
clearance away from the static obstacles (:func:`autovoyage.pathgen.hull_clearance` of
:meth:`~autovoyage.pathgen.StepwisePath.preview`); the choice is then the best-scored
neighbour that passes it, so the hull, not the cell, decides which turns are open.

Scale. The network holds at most :data:`MAX_CELLS` cells. A leg longer than ``window``
columns (stations along it) is planned in a moving window of that many columns: its target
neuron is the leg's end p_k+1 once that lies inside the window, before that the cell on the
leg's axis in the window's last column (or the free cell of that column nearest to it). When a
decision is made past the window's middle, the window moves on so that the decision point
sits a quarter of the way in; the landscape moves with it and is the warm start of the next
settle (:meth:`ShuntingNetwork.shift`), and the new columns get their static obstacles. Work
and memory per decision are then set by the width and ``window``, not by the leg's length.
A grid wider than :data:`MAX_CELLS` allows is refused before any work, naming the sizes.

Chains. With ``chain = k > 1`` a decision hands over up to k cells at once: after the first
cell (the eq. 6.6 choice that ``accept`` passes) the planner follows its own next-neuron
choice while it keeps the same direction, stops before the target cell, and returns the last
cell of that straight run if ``accept`` passes it (else the first). This is what k decisions
in a row would choose in a static landscape, so a straight run through fine cells costs one
decision and one path segment instead of k. While a moving obstacle is in the grid, a
decision hands over one cell (the vessel must look again at every cell).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from autovoyage.errors import InputError, NoPathError
from autovoyage.inputs import real, show
from autovoyage.pathgen.stepwise import _finite_point  # one check of a point (x, y)
from autovoyage.planning.binn.dynamics import BINNParameters, ShuntingNetwork
from autovoyage.planning.binn.grid import MIN_SHARE, LocalGrid
from autovoyage.planning.binn.obstacles import MovingObstacle, colreg_zones
from autovoyage.types import FloatArray

__all__ = ["MAX_CELLS", "WINDOW", "Decision", "LocalPlanner"]

MAX_CELLS = 1_048_576  # largest network (n_across x window columns), 1024 x 1024 cells
WINDOW = 256  # columns along the leg in the moving window of a long leg
LEAVE_MOVES = 4  # how far (in moves) the own ship looks for a cell where holding is safe
SLIVER = 0.005  # a moving zone closes a cell it overlaps by more than this share of it: a
# zone's corner grazing a cell's far corner (its safety distance and margin are wider than
# such a sliver) would otherwise close it and, by the corner rule, the diagonal past it
CORE = 0.5  # a COLREG zone closes a cell where it reaches into the middle half of the cell's
# length along the leg (the own ship's waypoint is the centre, and the zone holds the safety
# distance, the own reach and the margin already): one whose edge only clips a 4 m cell's far
# end would hold the own ship a whole cell short. A zone too thin to reach any middle half
# still closes the cells it overlaps (LocalGrid.touched_by), and a voyage raises the share
# where its narrowest zone could lie within the outer parts of two neighbouring cells


@dataclass(frozen=True)
class Decision:
    """Outcome of one next-neuron choice.

    Parameters
    ----------
    status : {"move", "reached", "wait"}
        "move": go to ``waypoint``; "reached": ``waypoint`` is p_k+1, the end of the leg;
        "wait": every neighbour is blocked (or refused by ``accept``) while a moving obstacle
        is about: hold position.
    waypoint : ndarray, shape (2,)
        Next local waypoint [m, NED]: a cell centre, or p_k+1 itself.
    cell : (int, int)
        Its cell [i across, j along] in the planner's grid (its window's on a long leg:
        add ``LocalPlanner.grid.j0`` for the leg's column).
    steps : int
        Euler steps spent on this decision.
    rejected : int, optional
        Candidates that the ``accept`` of :meth:`LocalPlanner.decide` turned down: those
        scored better than the one taken, or all of them on a "wait"; a voyage logs how often
        the hull changed the choice.
    cells : int, optional
        Cells the waypoint hands over: 1, or the length of a chain (``LocalPlanner(chain=)``).
    """

    status: str
    waypoint: FloatArray
    cell: tuple[int, int]
    steps: int
    rejected: int = 0
    cells: int = 1


class LocalPlanner:
    """BINN planner on the local frame from ``p_k`` to ``p_next``.

    Parameters
    ----------
    p_k, p_next : array_like, shape (2,)
        The leg's global waypoints [m, NED]; the target neuron is the cell of p_next.
    cell : (float, float), optional
        Cell size (along, across) the leg [m].
    width, extension : float, optional
        X_w across the leg, and the reach past each end [m].
    obstacles : sequence of shapely geometries, optional
        Static obstacles [m, NED]; every cell they touch is an obstacle neuron.
    params : BINNParameters, optional
        Constants of its shunting network (None: Table 6.1).
    decision_steps : int, optional
        Most Euler steps before each warm-started decision (fewer once it has settled).
    window : int, optional
        Columns along the leg that the network holds at once (see the module docstring).
    chain : int, optional
        Most cells one decision hands over along a straight run (1: the thesis' one cell).
    progress : callable, optional
        ``progress(done, total)``, called during the priming of a fresh network (Euler
        steps taken, and the most it may take).
    backend : {"c", "numpy"}, optional
        The network's step (:class:`ShuntingNetwork`).

    Raises
    ------
    InputError
        A bad leg or cell (:class:`LocalGrid`), a target inside an obstacle, or a network
        larger than :data:`MAX_CELLS` (before anything is allocated).
    """

    def __init__(
        self, p_k: FloatArray, p_next: FloatArray, *, cell: tuple[float, float] = (4.0, 1.0),
        width: float = 20.0, extension: float = 5.0, obstacles: tuple = (),
        params: BINNParameters | None = None, decision_steps: int = 100, window: int = WINDOW,
        chain: int = 1, progress: Callable[[int, int], None] | None = None,
        backend: str = "c",
    ) -> None:  # fmt: skip
        p_k, p_next = _finite_point(p_k, "p_k"), _finite_point(p_next, "p_next")
        leg = LocalGrid(p_k, p_next, cell, width, extension)
        if not (_whole(window) and _whole(chain)) or int(window) < 2 or int(chain) < 1:
            raise InputError(f"`window` must be >= 2 columns and `chain` >= 1 cell, got "
                             f"{window!r} and {chain!r}")  # fmt: skip
        if not _whole(decision_steps) or int(decision_steps) < 1:
            raise InputError(f"`decision_steps` must be a whole number >= 1, got "
                             f"{show(decision_steps)}")  # fmt: skip
        if params is not None and not isinstance(params, BINNParameters):
            raise InputError(f"`params` must be BINNParameters or None, got {show(params)}")
        if progress is not None and not callable(progress):
            raise InputError(f"`progress` must be callable or None, got {show(progress)}")
        if isinstance(obstacles, shapely.Geometry) or not isinstance(obstacles, tuple | list):
            raise InputError(f"`obstacles` must be a tuple of shapely geometries, got "
                             f"{show(obstacles)}")  # fmt: skip
        for i, g in enumerate(obstacles):
            if g is not None and not isinstance(g, shapely.Geometry):
                raise InputError(f"`obstacles[{i}]` must be a shapely geometry, got {show(g)}")
        n_across, n_along = leg.leg_shape
        n_window = min(n_along, int(window))
        if n_across * n_window > MAX_CELLS:
            raise InputError(
                f"local grid of {n_across} x {n_window} cells ({leg.cell[0]:g} m x "
                f"{leg.cell[1]:g} m cells, {width:g} m wide, {n_window} of the leg's {n_along} "
                f"columns) exceeds the largest BINN grid of {MAX_CELLS:,} cells; use larger "
                "cells or a narrower local area"
            )
        self.grid = leg if n_window == n_along else replace(leg, columns=(0, n_window))
        self.windowed = n_window < n_along
        self.net = ShuntingNetwork(self.grid.shape, self.grid.cell, params, backend=backend)
        self.decision_steps = int(decision_steps)
        self.chain = int(chain)
        self._static_geometry = [g for g in obstacles if g is not None and not g.is_empty]
        goal = shapely.Point(self.grid.p_next)
        if any(g.covers(goal) for g in self._static_geometry):
            raise InputError(
                f"the target p_k+1 = ({self.grid.p_next[0]:g}, {self.grid.p_next[1]:g}) lies "
                "inside an obstacle; move the waypoint"
            )
        self._static = self._rasterize()
        self._moving = np.zeros(self.grid.shape, dtype=bool)
        self._may_hold = True  # set_moving_obstacles' hold, step_aside and safe_wait
        self._step_aside = True
        self._target_closed = False  # a moving vessel's zone lies over the target cell
        self._live = np.zeros(self.grid.shape, dtype=bool)  # cells of vessels that move
        self._live_shapes: list = []
        self._still = np.zeros(self.grid.shape, dtype=bool)  # cells of vessels that do not move
        self._safe_wait: Callable[[FloatArray], bool] | None = None
        self.target_cell = self._target()
        self._update_inputs()
        self._prime(progress)

    def _rasterize(self) -> np.ndarray:
        """Static obstacle neurons of the grid (the window's columns only)."""
        static = self._static_geometry
        mask = (self.grid.touched_by(static) if static
                else np.zeros(self.grid.shape, dtype=bool))  # fmt: skip
        goal = self.grid.cell_of(self.grid.p_next)
        if goal is not None:
            # The target is free (the global planner kept it clear): its cell is the target
            # neuron even where a static obstacle touches the cell's far corner.
            mask[goal] = False
        return mask

    def _target(self) -> tuple[int, int]:
        """The target neuron: p_k+1's cell, or the window's stand-in for it (module doc)."""
        goal = self.grid.cell_of(self.grid.p_next)
        self._target_is_goal = goal is not None
        if goal is not None:
            return goal
        n_across, n_along = self.grid.shape
        station = self.grid.to_local(self.grid.centre(0, n_along - 1))[1]
        axis = self.grid.cell_of(self.grid.to_ned(np.array([0.0, station])))  # on the leg
        i_axis = axis[0] if axis is not None else n_across // 2
        for j in range(n_along - 1, -1, -1):
            free = np.flatnonzero(~self._static[:, j])
            if free.size:
                return int(free[np.argmin(np.abs(free - i_axis))]), j
        raise NoPathError("no path: every cell of the local window is an obstacle")

    def _follow(self, position: FloatArray) -> None:
        """Move the window on when ``position`` is past its middle (module docstring)."""
        if not self.windowed:
            return
        n_along = self.grid.shape[1]
        j = self.grid.leg_column(position) - self.grid.j0
        room = self.grid.leg_shape[1] - (self.grid.j0 + n_along)
        if j <= n_along // 2 or room <= 0:
            return
        columns = min(j - n_along // 4, room)
        self.grid = replace(self.grid, columns=(self.grid.j0 + columns, n_along))
        if columns >= n_along:
            # The vessel is past the whole window (cells shorter than its run between two
            # decisions, or a window of 2 columns): nothing of the landscape carries over,
            # so a fresh network is primed on the new window.
            self._static = self._rasterize()
            self._moving = np.zeros(self.grid.shape, dtype=bool)
            self._still = np.zeros(self.grid.shape, dtype=bool)
            self._live = np.zeros(self.grid.shape, dtype=bool)
            self.target_cell = self._target()
            self._close_target()
            self.net = ShuntingNetwork(self.grid.shape, self.grid.cell, self.net.params,
                                       backend=self.net.backend)  # fmt: skip
            self._update_inputs()
            self._prime()
            return
        self._static = self._rasterize()
        self._moving = _shifted(self._moving, columns)  # the marks move with the window
        self._still = _shifted(self._still, columns)
        self._live = _shifted(self._live, columns)
        self.target_cell = self._target()
        self._close_target()
        target = np.zeros(self.grid.shape, dtype=bool)
        target[self.target_cell] = True
        self.net.shift(columns, target, self.obstacle)

    # -- landscape -----------------------------------------------------------------------
    @property
    def moving_present(self) -> bool:
        """Whether any cell is marked by a moving obstacle (or its COLREG zones) now, or a
        moving vessel's zone closes the way into the target (vessels about)."""
        return bool(self._moving.any()) or self._target_closed

    @property
    def obstacle(self) -> np.ndarray:
        """Obstacle neurons now (static and moving), shape (n_across, n_along)."""
        return self._static | self._moving

    def _update_inputs(self) -> None:
        target = np.zeros(self.grid.shape, dtype=bool)
        target[self.target_cell] = True
        self.net.set_inputs(target, self.obstacle)

    def _prime(self, progress: Callable[[int, int], None] | None = None) -> None:
        """Run a fresh network until its activity has reached every cell it can reach."""
        n_across, n_along = self.grid.shape
        limit = 4 * (n_across + n_along) + 50
        total = limit + self.decision_steps
        every = max(1, limit // 100)
        reached = -1
        for k in range(limit):
            self.net.step(1)
            now = int(np.count_nonzero(np.isfinite(self.net.z)))
            if progress is not None and k % every == 0:
                progress(k + 1, total)
            if now == reached:
                break
            reached = now
        self.net.settle(self.decision_steps)  # let the landscape settle around the front
        if progress is not None:
            progress(total, total)

    def set_moving_obstacles(
        self, others: list[MovingObstacle], own_position: FloatArray, own_heading: float, *,
        zones: list | None = None, still: list | None = None, core: float = CORE,
        hold: bool = True, step_aside: bool = True,
        safe_wait: Callable[[FloatArray], bool] | None = None,
    ) -> None:  # fmt: skip
        """Mark the cells of moving obstacles, inflated, with the COLREG zones of each.

        Parameters
        ----------
        others : list of MovingObstacle
            The other vessels now; an empty list clears the moving obstacle neurons.
        own_position : array_like, shape (2,)
            Own ship (north, east) [m]: its cell, like the target's, is never marked.
        own_heading : float
            Own heading [rad], which decides each vessel's COLREG encounter.
        zones : list of shapely Polygons, optional
            The obstacle zones to mark instead of the footprints and
            :func:`~autovoyage.planning.binn.obstacles.colreg_zones` (the rule-keeping zones
            of :func:`autovoyage.colregs.encounter_zones`) [m, NED].
        still : list of shapely Polygons, optional
            The zones of vessels that do not move (moored), marked as ``zones`` are, but
            waiting does not open their cells (``step_aside``) and they never close the way
            into the target.
        core : float, optional
            Share of a cell's length along the leg, about its centre, that a zone of
            ``zones`` or ``still`` must reach into to close the cell (:data:`CORE`; 1:
            anywhere in it; at least ``grid.MIN_SHARE``). A voyage raises it where its
            zones are narrower than the cell's outer parts.
        hold : bool, optional
            Whether :meth:`decide` may hold when the landscape cuts the vessel off from the
            target; False while a vessel closes from astern or would run down an own ship
            that holds here (:func:`autovoyage.colregs.zones.in_the_way`), so the best
            climbing neighbour is taken even then, and where none climbs, the open
            neighbour where holding is safe (:meth:`decide`).
        step_aside : bool, optional
            Whether :meth:`decide` may step straight across the leg (to a neighbour in the
            same column, no nearer the target) from where holding is safe. False: it holds
            instead while a vessel that moves closes a cell of the column ahead (holding
            lets it open them); where only static obstacles and ``still`` zones close them,
            waiting opens nothing, and it steps aside. The path's heading follows its
            tangent, so a side step turns the own ship 90 degrees and back and costs it far
            longer than a passing vessel takes to clear the cells ahead (a speed change,
            COLREG rule 8(e)).
        safe_wait : callable, optional
            ``safe_wait(point) -> bool``: whether the own ship may hold at ``point`` (a cell
            centre [m, NED]) without a vessel that keeps its course coming within the safety
            distance (:func:`autovoyage.colregs.zones.in_the_way` there). Given, a vessel
            cut off from the target does not hold where it is but first closes in on the
            target through the free cells it can still reach, one cell per decision, to the
            cells where holding is safe (:meth:`decide`): waiting for a crosser to pass at
            the edge of its track costs less time than waiting far from it (rule 8).
        """
        if not isinstance(others, list | tuple) or not all(
                isinstance(o, MovingObstacle) for o in others):  # fmt: skip
            raise InputError(f"`others` must be a list of MovingObstacle, got {show(others)}")
        own_position = _finite_point(own_position, "own_position")
        own_heading = real(own_heading, "own_heading")
        if zones is not None and (not isinstance(zones, list | tuple) or not all(
                isinstance(z, shapely.Geometry) for z in zones)):  # fmt: skip
            raise InputError(f"`zones` must be a list of shapely Polygons, got {show(zones)}")
        bad = [k for k, z in enumerate(zones or []) if not z.is_valid]
        if bad:
            raise InputError(f"`zones` [{bad[0]}] is not a valid geometry "
                             f"({shapely.is_valid_reason(zones[bad[0]])})")  # fmt: skip
        if still is not None and (zones is None or not isinstance(still, list | tuple) or not all(
                isinstance(z, Polygon | MultiPolygon) and z.is_valid for z in still)):  # fmt: skip
            raise InputError(f"`still` must be a list of valid shapely Polygons, with `zones`, "
                             f"got {show(still)}")  # fmt: skip
        if not (isinstance(core, int | float | np.floating) and not isinstance(core, bool)
                and MIN_SHARE <= core <= 1):  # fmt: skip
            raise InputError(f"`core` must be a share in [{MIN_SHARE:g}, 1], got {show(core)}")
        if safe_wait is not None and not callable(safe_wait):
            raise InputError(f"`safe_wait` must be callable or None, got {show(safe_wait)}")
        self._may_hold = bool(hold)
        self._step_aside = bool(step_aside)
        self._safe_wait = safe_wait
        shapes = list(zones) if zones is not None else []
        for other in others if zones is None else []:
            shapes.append(other.footprint())
            shapes += colreg_zones(own_position, own_heading, other)
        share = float(core) if zones is not None else 1.0  # (the thesis' footprints: whole cells)
        self._live_shapes = shapes  # (vessels that move: their zones open as they pass)
        self._live = self._touched(shapes, share)
        self._still = self._touched(list(still or []), share)
        self._moving = self._live | self._still
        own = self.grid.cell_of(own_position)
        if own is not None:
            self._moving[own] = False  # the own ship's cell is never its own obstacle
        self._close_target()
        self._update_inputs()

    def _close_target(self) -> None:
        """The target neuron stays open (the landscape's source); a moving vessel's zone
        over any of its cell (p_k+1 need not be the centre) closes the way into it."""
        cell = self.grid.cell_boxes()[self.target_cell]
        overlap = shapely.area(shapely.intersection(np.asarray(self._live_shapes, dtype=object),
                                                    cell))  # fmt: skip
        self._target_closed = bool(np.any(overlap > SLIVER * shapely.area(cell)))
        self._moving[self.target_cell] = False

    def _touched(self, shapes: list, share: float) -> np.ndarray:
        """The cells that moving ``shapes`` close: overlapping the middle ``share`` of a
        cell's length by more than :data:`SLIVER` of that part."""
        if not shapes:
            return np.zeros(self.grid.shape, dtype=bool)
        area = SLIVER * share * self.grid.cell[0] * self.grid.cell[1]
        return self.grid.touched_by(shapes, min_area=area, along_share=share)

    # -- decisions -----------------------------------------------------------------------
    def decide(
        self, position: FloatArray, heading: float,
        accept: Callable[[FloatArray], bool] | None = None,
    ) -> Decision:  # fmt: skip
        """Choose the next waypoint from the cell of ``position``, sailing at ``heading``.

        The open neighbours that climb the landscape are ranked by eq. 6.6, reversals (turns
        above 135 degrees) after all others; the first that ``accept`` accepts is taken. A
        neighbour that is the target cell stands for p_k+1 itself, and so does the vessel's
        own cell once it is the target's: ``accept`` judges p_k+1 there. In the target's
        column, with the cells across to it open, p_k+1 is taken straight away.

        With vessels about (:meth:`set_moving_obstacles`): from where holding is safe
        (``safe_wait``), no candidate where it is not is taken (the own ship holds instead
        of stepping into a vessel's way), nor a side step where ``step_aside`` is False and
        holding lets a vessel open the way ahead; where holding is no safe action
        (``hold=False``) and no candidate is taken, the open neighbours are tried in turn,
        turns back included, those where holding is safe first (:meth:`_escape`); only then
        it holds.

        Parameters
        ----------
        position : array_like, shape (2,)
            Vessel position (north, east) [m].
        heading : float
            Vessel heading theta_n of eq. 6.6 [rad].
        accept : callable, optional
            ``accept(waypoint) -> bool`` for a candidate waypoint, shape (2,) [m, NED]: a cell
            centre, or p_k+1. An ``InputError`` it raises (the path cannot be built to the
            waypoint, as :meth:`~autovoyage.pathgen.StepwisePath.preview` raises for a
            reversal) rejects the candidate too. None (default): every candidate passes.

        Returns
        -------
        Decision
            Whether to move, wait or stop, the waypoint, its cell, the Euler steps spent and
            how many candidates ``accept`` rejected first.

        Raises
        ------
        InputError
            ``position`` outside the local operation area.
        NoPathError
            With only static obstacles around, no activity reaches the vessel's cell (the
            target cannot be reached), or ``accept`` rejects every candidate (the hull cannot
            pass).
        """
        position = _finite_point(position, "position")
        try:
            heading = real(heading, "heading")
        except InputError:
            raise InputError(f"`heading` (theta_n of eq. 6.6) must be a finite angle in rad, got "
                             f"{show(heading)}") from None  # fmt: skip
        if accept is not None and not callable(accept):
            raise InputError(f"`accept` must be callable or None, got {show(accept)}")
        self._follow(position)
        here = self.grid.cell_of(position)
        if here is None:
            raise InputError(
                f"position ({position[0]:g}, {position[1]:g}) is outside the local area"
            )
        if here == self.target_cell and self._target_is_goal:
            if _accepts(accept, self.grid.p_next):
                return Decision("reached", self.grid.p_next.copy(), here, 0)
            return self._blocked(position, here, 0, 1)
        # warm start: the landscape carries over; a settled one needs no more steps
        steps = self.net.settle(self.decision_steps)
        if self.moving_present and self._may_hold and not self._connected(here):
            # Moving obstacles (or the COLREG zones) cut the vessel off from the target: the
            # activity around it is only the decaying remainder of an older landscape, and
            # climbing it leads nowhere (or back). Hold, a speed change (COLREG rule 8), and
            # look again at the next decision; first close in on the target where the cells
            # still reachable allow it and holding there is safe.
            cell = self._approach(here, heading, accept) or self._leave(position, here,
                                                                         heading, accept)
            if cell is not None:
                return Decision("move", self.grid.centre(*cell), cell, steps)
            return Decision("wait", np.asarray(position, float).copy(), here, steps)
        rejected = 0
        # From where holding is safe, no step to where it is not (``safe_wait``: a vessel's
        # way, colregs.zones.in_the_way): the own ship would stand in its way once the next
        # cell closes; holding here lets it pass (rule 8: a speed change)
        safe = self._safe_wait if self.moving_present else None
        stay_safe = safe is not None and safe(position)
        aside = self._step_aside or not self._may_hold or not self._way_ahead(here)
        if (self._target_is_goal and here[1] == self.target_cell[1] and not self._target_closed
                and self._column_open(here)
                and not (stay_safe and not safe(self.grid.p_next))
                and _accepts(accept, self.grid.p_next)):  # fmt: skip
            # in the target's column, the open cells across lead straight to p_k+1: one
            # turn, not a side step per cell (each turns the path 90 degrees and back)
            return Decision("reached", self.grid.p_next.copy(), self.target_cell, steps)
        for cell in self._ranked(here, heading):
            reached = cell == self.target_cell and self._target_is_goal
            if reached and self._target_closed:
                continue  # a vessel's zone over p_k+1: hold until it has passed
            waypoint = self.grid.p_next.copy() if reached else self.grid.centre(*cell)
            if stay_safe and not safe(waypoint):
                continue  # (not ``accept``'s: ``rejected`` counts the hull's refusals)
            if stay_safe and not aside and cell[1] == here[1]:
                continue  # a side step: holding lets the vessel clear the way ahead instead
            if _accepts(accept, waypoint):
                if not reached and self.chain > 1 and not self.moving_present:
                    end, cells = self._chain(here, cell)
                    if cells > 1 and _accepts(accept, self.grid.centre(*end)):
                        return Decision("move", self.grid.centre(*end), end, steps, rejected,
                                        cells)  # fmt: skip
                return Decision("reached" if reached else "move", waypoint, cell, steps, rejected)
            rejected += 1
        if self.moving_present and not stay_safe:  # (where holding is safe, it holds)
            cell = (self._escape(here, heading, accept) if not self._may_hold
                    else self._leave(position, here, heading, accept))  # fmt: skip
            if cell is not None:
                return Decision("move", self.grid.centre(*cell), cell, steps, rejected)
        return self._blocked(position, here, steps, rejected)

    def _leave(self, position: FloatArray, here: tuple[int, int], heading: float,
               accept: Callable[[FloatArray], bool] | None) -> tuple[int, int] | None:
        """Before holding where it is not safe to (``safe_wait``): the first move towards the
        nearest open cell where it is, or None (hold here).

        A hold lasts until the way opens; where a vessel would come (``safe_wait`` looks
        further ahead than the escape lane), the own ship makes for an open cell where
        holding is safe while there is time, not when the vessel is upon it: the one the
        fewest moves away (at most :data:`LEAVE_MOVES`; nearer the target among equals),
        by a first move that ``accept`` passes. None when holding here is safe, or no such
        cell is near.
        """
        safe = self._safe_wait
        if safe is None or safe(position):
            return None
        goal = self.grid.p_next if self._target_is_goal else self.grid.centre(*self.target_cell)
        first: dict[tuple[int, int], tuple[int, int]] = {}  # cell -> first move towards it
        frontier = []
        for nb in self.net.neighbours(here):
            if nb != self.target_cell and _accepts(accept, self.grid.centre(*nb)):
                first[nb] = nb
                frontier.append(nb)
        for _ in range(LEAVE_MOVES):
            spots = [c for c in frontier if safe(self.grid.centre(*c))]
            if spots:
                best = min(spots, key=lambda c: float(np.linalg.norm(self.grid.centre(*c) - goal)))
                return first[best]
            nxt = []
            for cell in frontier:
                for nb in self.net.neighbours(cell):
                    if nb not in first and nb != here and nb != self.target_cell:
                        first[nb] = first[cell]
                        nxt.append(nb)
            frontier = nxt
        return None

    def _escape(self, here: tuple[int, int], heading: float,
                accept: Callable[[FloatArray], bool] | None, *,
                safe_only: bool = False) -> tuple[int, int] | None:  # fmt: skip
        """Where to go when holding here is no safe action and no neighbour climbs, or None.

        A vessel would run an own ship that holds here down (``hold=False``,
        :meth:`set_moving_obstacles`), and no open neighbour climbs the landscape (the
        escape lane out of its way may lead astern, a turn the ranking leaves out while
        vessels move). Any open neighbour will do then, turns back included: first those
        where holding is safe (``safe_wait``), then the others; among equals the higher
        activity, then the smaller turn. The first that ``accept`` passes (the path can
        make it) is taken; None when none (``safe_only``: none where holding is safe).
        """
        safe = self._safe_wait
        logx = self.net.z
        c_here = self.grid.centre(*here)
        options = []
        for i, j in self.net.neighbours(here):
            if (i, j) == self.target_cell:
                continue  # the target is a choice of the ranking, not a way out
            c = self.grid.centre(i, j)
            d = c - c_here
            diff = abs(np.angle(np.exp(1j * (np.arctan2(d[1], d[0]) - heading))))
            unsafe = safe is not None and not safe(c)
            if not (unsafe and safe_only):
                options.append((unsafe, -float(logx[i, j]), diff, (i, j)))
        for *_, cell in sorted(options):
            if _accepts(accept, self.grid.centre(*cell)):
                return cell
        return None

    def _approach(self, here: tuple[int, int], heading: float,
                  accept: Callable[[FloatArray], bool] | None
                  ) -> tuple[int, int] | None:  # fmt: skip
        """Where to close in while cut off: round to the target when it is boxed in, else on.

        The target boxed in by moving zones (its free cells, 8-connected, lie all within one
        cell of it: a vessel's zones cover p_k+1, as when its track runs through the goal):
        :meth:`_approach_round`, the way round to the free cell nearest it where holding is
        safe. Otherwise (a zone across the way): :meth:`_approach_near`, straight on while
        each move brings the own ship nearer.
        """
        free = ~self.obstacle
        free[here] = False
        labels, _ = ndimage_label(free)
        mine = np.argwhere(labels == labels[self.target_cell])
        if np.all(np.abs(mine - np.array(self.target_cell)).max(axis=1) <= 1):
            return self._approach_round(here, heading, accept)
        return self._approach_near(here, heading, accept)

    def _approach_round(self, here: tuple[int, int], heading: float,
                        accept: Callable[[FloatArray], bool] | None
                        ) -> tuple[int, int] | None:  # fmt: skip
        """The next cell towards where the own ship may wait nearest p_k+1, or None (hold).

        Of the free cells the own ship can reach from ``here`` (its moves,
        :meth:`ShuntingNetwork.neighbours`), the one nearest p_k+1 where holding is safe is
        where it waits; the move is the neighbour that is the fewest moves from it, no
        reversal (above 135 degrees from ``heading``), that ``safe_wait`` and ``accept``
        pass. None when ``here`` is that cell already, or no such move exists.
        """
        safe = self._safe_wait
        if safe is None:
            return None
        goal = self.grid.p_next if self._target_is_goal else self.grid.centre(*self.target_cell)
        dist = {here: 0}
        queue = [here]
        for cell in queue:
            for nb in self.net.neighbours(cell):
                if nb not in dist and nb != self.target_cell:
                    dist[nb] = dist[cell] + 1
                    queue.append(nb)

        def gap(cell: tuple[int, int]) -> float:
            return float(np.linalg.norm(self.grid.centre(*cell) - goal))

        spots = sorted(dist, key=lambda c: (gap(c), dist[c]))
        spot = next((c for c in spots if c == here or safe(self.grid.centre(*c))), here)
        if spot == here or gap(spot) > gap(here) - 0.5 * min(self.grid.cell):
            return None
        back = {spot: 0}
        queue = [spot]
        for cell in queue:
            for nb in self.net.neighbours(cell):
                if nb in dist and nb not in back:
                    back[nb] = back[cell] + 1
                    queue.append(nb)
        c_here = self.grid.centre(*here)
        moves = []
        for nb in self.net.neighbours(here):
            if nb not in back or back[nb] >= back.get(here, np.inf):
                continue
            d = self.grid.centre(*nb) - c_here
            diff = abs(np.angle(np.exp(1j * (np.arctan2(d[1], d[0]) - heading))))
            if diff <= 0.75 * np.pi:
                moves.append((back[nb], diff, nb))
        for _, _, cell in sorted(moves):
            waypoint = self.grid.centre(*cell)
            if safe(waypoint) and _accepts(accept, waypoint):
                return cell
        return None

    def _approach_near(self, here: tuple[int, int], heading: float,
                  accept: Callable[[FloatArray], bool] | None
                  ) -> tuple[int, int] | None:  # fmt: skip
        """A free neighbour nearer the target where holding is safe, or None (hold here).

        Only with ``safe_wait`` (:meth:`set_moving_obstacles`). The candidates are the free
        neighbours, no reversal (above 135 degrees from ``heading``), at least half a cell
        nearer p_k+1 than ``here``, that ``safe_wait`` and ``accept`` pass; the nearest to
        p_k+1 wins, the smaller turn among equals.
        """
        safe = self._safe_wait
        if safe is None:
            return None
        goal = self.grid.p_next if self._target_is_goal else self.grid.centre(*self.target_cell)
        c_here = self.grid.centre(*here)
        d_here = float(np.linalg.norm(c_here - goal))
        free = ~self.obstacle
        best = []
        for i, j in self.net.neighbours(here):
            if not free[i, j] or (i, j) == self.target_cell:
                continue
            c = self.grid.centre(i, j)
            d = c - c_here
            diff = abs(np.angle(np.exp(1j * (np.arctan2(d[1], d[0]) - heading))))
            dist = float(np.linalg.norm(c - goal))
            if diff > 0.75 * np.pi or dist > d_here - 0.5 * min(self.grid.cell):
                continue
            best.append((dist, diff, (i, j)))
        for _, _, cell in sorted(best):
            waypoint = self.grid.centre(*cell)
            if safe(waypoint) and _accepts(accept, waypoint):
                return cell
        return None

    def _column_open(self, here: tuple[int, int]) -> bool:
        """Whether the cells of ``here``'s column from it to the target's row are open."""
        lo, hi = sorted((here[0], self.target_cell[0]))
        return not self.obstacle[lo:hi + 1, here[1]].any()

    def _way_ahead(self, here: tuple[int, int]) -> bool:
        """Whether the way on from ``here`` lies ahead, not aside, while vessels that move
        shape the landscape: a cell of the column ahead (towards the target) is a move from
        it, or such a vessel closes one, which holding lets it open. False where only static
        obstacles and ``still`` zones close the moves ahead (the corner rule counted), with
        no vessel that moves marked, and in the target's own column."""
        j_t = self.target_cell[1]
        if j_t == here[1] or not self._live.any():
            return False
        j = here[1] + (1 if j_t > here[1] else -1)
        if any(c[1] == j for c in self.net.neighbours(here)):
            return True
        rows = slice(max(here[0] - 1, 0), min(here[0] + 2, self.grid.shape[0]))
        return bool(np.any(self._live[rows, j] & ~self._static[rows, j]))

    def _connected(self, here: tuple[int, int]) -> bool:
        """Whether free cells (8-connected) join ``here`` to the target neuron."""
        from scipy import ndimage  # here: rarely needed, and 0.1 s to import

        free = ~self.obstacle
        free[here] = True
        labels, _ = ndimage.label(free, structure=np.ones((3, 3), dtype=bool))
        return bool(labels[here] == labels[self.target_cell] != 0)

    def _chain(self, here: tuple[int, int], first: tuple[int, int]) -> tuple[tuple[int, int], int]:
        """The straight run of next-neuron choices from ``first`` on: its last cell, its length."""
        di, dj = first[0] - here[0], first[1] - here[1]
        d = self.grid.centre(*first) - self.grid.centre(*here)
        heading = float(np.arctan2(d[1], d[0]))
        cur, cells = first, 1
        while cells < self.chain:
            ranked = self._ranked(cur, heading)
            if not ranked:
                break
            nxt = ranked[0]
            if (nxt[0] - cur[0], nxt[1] - cur[1]) != (di, dj) or nxt == self.target_cell:
                break
            cur, cells = nxt, cells + 1
        return cur, cells

    def _ranked(self, here: tuple[int, int], heading: float) -> list[tuple[int, int]]:
        """Open neighbours that climb, best eq. 6.6 score first, reversals last."""
        logx = self.net.z  # log x of free cells; -inf at obstacles (log_activity, uncopied)
        ahead, reverse = [], []  # (score, cell); turns above 135 degrees are a last resort
        # the network's own neighbours: free, inside the area, no corner cut past an obstacle
        moving = self.moving_present
        j_t = self.target_cell[1]
        for i, j in self.net.neighbours(here):
            if not np.isfinite(logx[i, j]) or logx[i, j] <= logx[here]:
                continue  # climb only: the path's activity rises strictly, so it cannot cycle
            if moving and self._may_hold and abs(j - j_t) > abs(here[1] - j_t):
                continue  # with another vessel about, no step back along the leg either
            d = self.grid.centre(i, j) - self.grid.centre(*here)
            theta_j = np.arctan2(d[1], d[0])
            diff = abs(np.angle(np.exp(1j * (theta_j - heading))))
            score = logx[i, j] + np.log1p(-self.net.params.lam * diff / np.pi)  # eq. 6.6
            if not score > -np.inf:
                continue  # a zero weight (lambda = 1, a full reversal) is never a choice
            # A reversal makes the C^3 path double back through a cusp; take it only when
            # nothing else is open.
            (reverse if diff > 0.75 * np.pi else ahead).append((score, (i, j)))
        if moving:
            # With another vessel about, turning back is no manoeuvre: hold instead (a speed
            # change, COLREG rule 8) and decide again once the way ahead opens.
            reverse = []
        # stable sorts: among equal scores the first neighbour found wins, as it always has
        return [cell for group in (ahead, reverse)
                for _, cell in sorted(group, key=lambda sc: -sc[0])]  # fmt: skip

    def _blocked(
        self, position: FloatArray, here: tuple[int, int], steps: int, rejected: int
    ) -> Decision:
        """Wait while something moves; otherwise no candidate will ever open: no path."""
        if self.moving_present:
            return Decision("wait", np.asarray(position, float).copy(), here, steps, rejected)
        where = f"({position[0]:g}, {position[1]:g})"
        if rejected:
            raise NoPathError(
                f"no path: the hull cannot pass from {where}: `accept` rejected all "
                f"{rejected} candidate waypoint(s) towards the target p_k+1 around the static "
                "obstacles; reduce the clearance, use smaller cells or move the route"
            )
        raise NoPathError(
            f"no path: the target p_k+1 cannot be reached from {where} around the static "
            "obstacles"
        )

    def plan_static(self, start: FloatArray, heading: float, *, max_waypoints: int = 10_000
                    ) -> FloatArray:  # fmt: skip
        """Return all waypoints from ``start`` to p_k+1 when nothing moves (decisions warm).

        Parameters
        ----------
        start : array_like, shape (2,)
            First waypoint (north, east) [m], inside the local operation area.
        heading : float
            Heading at ``start`` [rad]; after it, each leg's direction.
        max_waypoints : int, optional
            Most decisions before giving up.

        Returns
        -------
        ndarray, shape (n, 2)
            ``start``, the chosen cell centres, then p_k+1 [m, NED].

        Raises
        ------
        InputError
            ``start`` outside the local operation area.
        NoPathError
            The target cannot be reached, the path revisits a cell, or it has not arrived
            after ``max_waypoints`` decisions.
        """
        if not _whole(max_waypoints) or int(max_waypoints) < 1:
            raise InputError(f"`max_waypoints` must be a whole number >= 1, got "
                             f"{show(max_waypoints)}")  # fmt: skip
        points = [_finite_point(start, "start")]
        pos, hdg = points[0], real(heading, "heading")
        visited = set()
        for _ in range(max_waypoints):
            dec = self.decide(pos, hdg)
            if dec.status == "wait":  # pragma: no cover - nothing moves here
                raise NoPathError("the static plan is blocked")
            d = dec.waypoint - pos
            hdg = float(np.arctan2(d[1], d[0]))
            pos = dec.waypoint
            points.append(pos)
            if dec.status == "reached":
                return np.array(points)
            cell = (dec.cell[0], dec.cell[1] + self.grid.j0)  # the leg's index, not the window's
            if cell in visited:
                raise NoPathError(f"the BINN path revisits cell {cell}: no progress")
            visited.add(cell)
        raise NoPathError(f"no arrival after {max_waypoints} waypoints")


def _shifted(marks: np.ndarray, columns: int) -> np.ndarray:
    """``marks`` of a window moved ``columns`` on along the leg (new columns unmarked)."""
    out = np.zeros_like(marks)
    out[:, :-columns] = marks[:, columns:]
    return out


def ndimage_label(free: np.ndarray) -> tuple[np.ndarray, int]:
    """8-connected labels of ``free`` (scipy imported here: rarely needed)."""
    from scipy import ndimage

    return ndimage.label(free, structure=np.ones((3, 3), dtype=bool))


def _whole(value: object) -> bool:
    """An integer (numpy's too), not a bool or a float."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _accepts(accept: Callable[[FloatArray], bool] | None, waypoint: FloatArray) -> bool:
    """``accept(waypoint)``; a candidate the path cannot reach (InputError) is rejected."""
    if accept is None:
        return True
    try:
        return bool(accept(np.array(waypoint, dtype=float)))
    except InputError:
        return False
