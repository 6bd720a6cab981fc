"""Which local waypoint a voyage takes: the BINN's choice, judged by the path it would make.

The BINN ranks the neighbour cells by eq. 6.6 and treats the vessel as a point among
obstacles grown by half its beam. The voyage judges each candidate by the path segment that
reaching it would add (``StepwisePath.preview``) and takes the best-ranked one that

1. keeps the whole hull outline, swept along that segment at the path's heading, at least
   ``hull_clearance`` from every static obstacle (issue 12, item 5), and
2. has a speed profile within the hull's limits (``slack <= max_slack``), so the turn it
   makes is one the thrusters can fly.

If no candidate passes both, the rules are relaxed in tiers (:data:`TIERS`): first the
dynamic rule is dropped and, of the candidates that keep the clearance, the one whose speed
plan breaks the limits least is taken (a slow, hard turn beats stopping; the least hard one
beats the BINN's favourite); then the clearance is halved, then only contact is refused. The BINN offers only cells whose activity climbs, often one, so
without the tiers a tight passage would end the voyage (offering the cells that do not climb
as well was tried: the vessel then cycles between two cells); the tier taken is returned, so
the voyage logs every relaxation. A candidate the path cannot make at all (a cusp) is rejected.

When decisions are made (the decision rule). The next local waypoint is decided once the
vessel's estimated position enters the decision circle of the waypoint being approached, of
radius ``max(acceptance_radius, decision_distance)`` (eq. 6.5 with a larger circle, so the
speed plan can slow down before a turn), and it is decided *from that waypoint* (the path's
end), not from the vessel. One decision hands the path a chain of up to
:func:`chain_cells` cells along a straight run (one segment), so a decision is made at most
once per chain, i.e. at most once per cell crossed. A waypoint that already lies inside the
decision circle when it is decided would end the next stretch at its first step and trigger
another decision at once (a decision storm): :func:`check_decision_radius` refuses, before the
voyage starts, a decision radius that is not smaller than the distance one decision moves the
path's end along the leg.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from autovoyage.errors import InputError, NoPathError
from autovoyage.pathgen import StepwisePath, hull_clearance
from autovoyage.planning.binn import LocalPlanner
from autovoyage.planning.binn.planner import Decision
from autovoyage.types import FloatArray

__all__ = ["TIERS", "ChoiceRules", "chain_cells", "check_decision_radius", "choose_waypoint",
           "leg_end"]

# (None: the BINN's order within the slack rule, inf: the least slack; fraction of the hull
# clearance required), tried in order
TIERS = ((None, 1.0), (np.inf, 1.0), (np.inf, 0.5), (np.inf, 0.0))


@dataclass(frozen=True)
class ChoiceRules:
    """How the voyage judges a candidate waypoint.

    Parameters
    ----------
    hull_clearance : float
        Smallest distance from the swept hull outline to a static obstacle [m]; 0 turns the
        hull rule off.
    max_slack : float
        Largest slack of the candidate's speed profile (by how much it breaks the speed
        limits, as a fraction of u_d) that counts as flyable.
    """

    hull_clearance: float = 0.3
    max_slack: float = 0.05


def chain_cells(chain_length: float, along: float) -> int:
    """Return how many cells one decision may hand over: ``max(1, floor(chain_length / along))``.

    Parameters
    ----------
    chain_length : float
        Longest straight run per decision [m] (scenario key ``planner.chain_length``).
    along : float
        Cell size along the leg [m].

    Returns
    -------
    int
        Cells per decision, at least 1.

    Examples
    --------
    >>> chain_cells(2.0, 0.5), chain_cells(2.0, 4.0)
    (4, 1)
    """
    return max(1, int(np.floor(chain_length / along + 1e-9)))


def check_decision_radius(radius: float, cell: tuple[float, float], chain: int) -> None:
    """Refuse a decision circle that a chain of cells does not leave (a decision storm).

    Parameters
    ----------
    radius : float
        Radius of the circle in which the next waypoint is decided [m]:
        ``max(acceptance_radius, decision_distance)``.
    cell : (float, float)
        BINN cell (along, across) the leg [m].
    chain : int
        Cells one decision hands over along the leg (:func:`chain_cells`).

    Raises
    ------
    InputError
        ``radius`` not smaller than ``chain`` cells along the leg: each waypoint would lie in
        the circle as soon as it is decided.

    Examples
    --------
    >>> check_decision_radius(1.0, (0.5, 0.5), 4)  # 2 m per decision: fine
    >>> check_decision_radius(1.0, (0.5, 0.5), 1)
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: decision radius 1 m ...
    """
    step = chain * cell[0]
    if radius >= step:
        raise InputError(
            f"decision radius {radius:g} m (max of `planner.acceptance_radius` and "
            f"`planner.decision_distance`) is not smaller than the {step:g} m one decision "
            f"moves along the leg ({chain} cell(s) of {cell[0]:g} m): every waypoint would be "
            "inside the circle when it is decided; raise `planner.chain_length` or lower "
            "`planner.decision_distance`"
        )


def choose_waypoint(local: LocalPlanner, path: StepwisePath, position: FloatArray,
                    heading: float, static: object, rules: ChoiceRules, *,
                    replan_from: float | None = None) -> tuple[Decision, int]:  # fmt: skip
    """Return the BINN's decision among the candidates that pass ``rules``.

    Parameters
    ----------
    local : LocalPlanner
        The leg's BINN.
    path : StepwisePath
        The path so far; candidates are judged by the segment they would add.
    position : (2,)
        Where the decision is made from [m]: the waypoint being approached (the path's
        end), or the vessel's estimated position before the path has a segment.
    heading : float
        The heading there [rad]: the path's at its end, or the vessel's estimate.
    static : shapely geometry or None
        The static obstacles as they are (not grown) [m].
    rules : ChoiceRules
        The clearance and the slack allowed.
    replan_from : float, optional
        Where the path point is on the last segment (theta), for the joint speed plan of
        :meth:`StepwisePath.preview`.

    Returns
    -------
    Decision
        As :meth:`LocalPlanner.decide`.
    tier : int
        Index in :data:`TIERS` of the rules it passed (0: all of them).

    Raises
    ------
    NoPathError
        Every candidate would put the hull on an obstacle (or the target cannot be reached).
    """

    judged: dict[tuple[float, float], tuple[float, float] | None] = {}

    def judge(q: FloatArray) -> tuple[float, float] | None:
        """(slack, hull clearance) of the segment to q; None if the path cannot make it."""
        key = (float(q[0]), float(q[1]))
        if key not in judged:
            if np.linalg.norm(q - path.waypoints[-1]) <= 1e-9:
                judged[key] = (0.0, np.inf)  # already the path's end: nothing to add
            else:
                try:
                    seg = path.preview(q, replan_from=replan_from)
                except InputError:  # a cusp: the path cannot turn there
                    judged[key] = None
                else:
                    clear = (np.inf if static is None or rules.hull_clearance <= 0
                             else hull_clearance(seg, static, backend=path.backend))
                    judged[key] = (seg.slack, clear)
        return judged[key]

    def clear_enough(j: tuple[float, float] | None, share: float) -> bool:
        if j is None:
            return False
        return j[1] >= share * rules.hull_clearance if share > 0 else j[1] > 0

    error: NoPathError | None = None
    for tier, (slack, share) in enumerate(TIERS):
        if slack is None:  # the BINN's own order, among the candidates that pass both rules
            def accept(q: FloatArray) -> bool:
                j = judge(q)
                return clear_enough(j, share) and j[0] <= rules.max_slack  # type: ignore[index]
        else:  # of the candidates clear enough, the one whose speed plan breaks least
            seen: list[FloatArray] = []

            def record(q: FloatArray) -> bool:
                seen.append(q)
                return False  # refuse all: this pass only lists the BINN's candidates

            try:
                local.decide(position, heading, accept=record)
            except NoPathError as exc:
                error = exc
            passing = [q for q in seen if clear_enough(judge(q), share)]
            if not passing:
                continue
            best = min(passing, key=lambda q: judge(q)[0])  # type: ignore[index]

            def accept(q: FloatArray, best: FloatArray = best) -> bool:
                return bool(np.all(q == best))
        try:
            dec = local.decide(position, heading, accept=accept)
        except NoPathError as exc:
            error = exc
            continue
        if dec.status != "wait" or dec.rejected == 0 or tier == len(TIERS) - 1:
            return dec, tier
    if local.moving_present:
        # Every candidate fails the rules while another vessel (or its COLREG zones) is in
        # the grid: that changes as it moves, so hold and look again (rule 8: a speed change)
        # rather than end the voyage.
        here = local.grid.cell_of(position) or (0, 0)
        return Decision("wait", np.asarray(position, float).copy(), here, 0), len(TIERS) - 1
    if error is None:
        error = NoPathError("no candidate waypoint keeps the hull off the obstacles")
    raise error


def leg_end(path: StepwisePath, p_next: FloatArray, within: float) -> FloatArray:
    """Where a leg ends: p_k+1, or the path's end when p_k+1 lies behind it, close by.

    The BINN moves between cell centres and p_k+1 is rarely one: the last centre before the
    target cell can lie past p_k+1 (as seen along the path). Going back to p_k+1 and then on
    along the next leg is a double reversal the hull cannot fly (two turns of 110-160
    degrees within a cell), so when p_k+1 is within ``within`` of the path's end and more
    than 90 degrees off its heading there, the leg ends at the path's end instead.

    Parameters
    ----------
    path : StepwisePath
        The path so far.
    p_next : (2,)
        The leg's end waypoint p_k+1 [m].
    within : float
        How close p_k+1 must be for the path's end to stand for it [m] (a cell's length).

    Returns
    -------
    ndarray (2,)
        p_k+1, or the path's last waypoint.
    """
    if not path.segments:
        return np.asarray(p_next, float)
    end = path.waypoints[-1]
    d = np.asarray(p_next, float) - end
    if np.linalg.norm(d) > within or np.linalg.norm(d) <= 1e-9:
        return np.asarray(p_next, float)
    psi = float(path.reference(path.s_max).eta_d[2])
    behind = d[0] * np.cos(psi) + d[1] * np.sin(psi) < 0.0
    return end.copy() if behind else np.asarray(p_next, float)
