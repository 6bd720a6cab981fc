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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from autovoyage.errors import InputError, NoPathError
from autovoyage.pathgen import StepwisePath, hull_clearance
from autovoyage.planning.binn import LocalPlanner
from autovoyage.planning.binn.planner import Decision
from autovoyage.types import FloatArray

__all__ = ["TIERS", "ChoiceRules", "choose_waypoint", "leg_end"]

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
