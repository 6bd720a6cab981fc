"""Which local waypoint a voyage takes: the BINN's choice, judged by the path it would make.

The BINN ranks the neighbour cells by eq. 6.6 and treats the vessel as a point among
obstacles grown by half its beam. The voyage judges each candidate by the path segment that
reaching it would add (``StepwisePath.preview``) and takes the best-ranked one that

1. keeps the whole hull outline, swept along that segment at the path's heading, at least
   ``hull_clearance`` from every static obstacle (issue 12, item 5), and
2. has a speed profile within the hull's limits (``slack <= max_slack``), so the turn it
   makes is one the thrusters can fly.

If no candidate passes both, the rules are relaxed in tiers (:data:`TIERS`): first the
dynamic rule is dropped (a slow, hard turn beats stopping), then the clearance is halved, then
only contact is refused. The BINN offers only cells whose activity climbs, often one, so
without the tiers a tight passage would end the voyage (offering the cells that do not climb
as well was tried: the vessel then cycles between two cells); the tier taken is returned, so
the voyage logs every relaxation. A candidate the path cannot make at all (a cusp) is rejected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from autovoyage.errors import NoPathError
from autovoyage.pathgen import StepwisePath, hull_clearance
from autovoyage.planning.binn import LocalPlanner
from autovoyage.planning.binn.planner import Decision
from autovoyage.types import FloatArray

__all__ = ["TIERS", "ChoiceRules", "choose_waypoint"]

# (slack allowed (None: the rules'), fraction of the hull clearance required), in order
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
        The vessel's estimated position [m].
    heading : float
        Its estimated heading [rad].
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

    def rule(max_slack: float, clearance: float):  # noqa: ANN202
        def accept(q: FloatArray) -> bool:
            if np.linalg.norm(q - path.waypoints[-1]) <= 1e-9:
                return True  # already the path's end: nothing to add
            seg = path.preview(q, replan_from=replan_from)  # an InputError (cusp): rejected
            if seg.slack > max_slack:
                return False
            if static is None or rules.hull_clearance <= 0:
                return True
            d = hull_clearance(seg, static, backend=path.backend)
            return d >= clearance if clearance > 0 else d > 0

        return accept

    error: NoPathError | None = None
    for tier, (slack, share) in enumerate(TIERS):
        accept = rule(rules.max_slack if slack is None else slack, share * rules.hull_clearance)
        try:
            dec = local.decide(position, heading, accept=accept)
        except NoPathError as exc:
            error = exc
            continue
        if dec.status != "wait" or dec.rejected == 0 or tier == len(TIERS) - 1:
            return dec, tier
    assert error is not None
    raise error
