"""What happened in one encounter voyage: closest approach, side passed, delay, path quality.

For each other vessel j the outline distance (own hull outline to its L x B rectangle) is
evaluated along the voyage; at its minimum the side is read off:

- **head-on** (rule 14) requires port to port: the other vessel on the own port side at the
  closest approach;
- **crossing, give-way** (rules 15, 16) requires passing astern: wherever the own ship crosses
  the other's track line, the other vessel is already past (the own ship lies behind its
  stern's side of the beam line, ``a < 0`` in its frame);
- **crossing, stand-on** (rule 17(c)) requires no turn to port for a vessel on the port side:
  from the first assessment that asks the own ship to act until the closest approach, while
  the other vessel bears to port, the own ship moves less than ``PORT_TOLERANCE`` to port
  of where it was;
- overtaking and being overtaken (rule 13) allow either side.

The situation is the one the voyage latched when the vessel first became a risk
(:class:`~autovoyage.colregs.situation.EncounterMemory`); a vessel that never became a risk is
"no risk" and governs no side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from autovoyage.colregs.cpa import rectangle_outline
from autovoyage.vessel.outline import hull_outline

__all__ = ["PORT_TOLERANCE", "EncounterOutcome", "VesselOutcome", "measure_outcome"]

PORT_TOLERANCE = 0.75  # [m] sideways move to port that still counts as "no turn to port"
EVERY = 5  # steps between the samples of the outline distance


@dataclass(frozen=True)
class VesselOutcome:
    """One other vessel's encounter.

    Parameters
    ----------
    situation : str
        The latched situation, or ``"no risk"``.
    rule : str
        The rules that govern it ("" for no risk).
    min_distance : float
        Least outline distance [m].
    t_min : float
        When it occurs [s].
    side : str
        ``"port"`` or ``"starboard"`` (where the other vessel was at the closest approach),
        with ``", astern"`` or ``", ahead"`` when the own ship crossed its track.
    side_ok : bool or None
        Whether that is the side the rule asks for; None where no rule asks for one.
    """

    situation: str
    rule: str
    min_distance: float
    t_min: float
    side: str
    side_ok: bool | None


@dataclass(frozen=True)
class EncounterOutcome:
    """The outcome of one generated encounter.

    Parameters
    ----------
    name, group : str
        The case (:class:`~autovoyage.colregs.generator.EncounterCase`).
    bearing, speed_ratio, cpa_offset : float
        The first vessel's geometry [deg], [-], [m].
    vessels : tuple of VesselOutcome
        One per other vessel.
    reached : bool
        Whether the own ship reached the goal.
    reason : str
        Why the voyage ended.
    duration : float
        Arrival time, or the time the voyage ended [s].
    delay : float
        ``duration / reference - 1`` against the voyage without the other vessels (inf when
        the goal was not reached).
    continuity : float
        Largest jump of p ... p''' (relative) and psi_d [rad] at the path's joints.
    """

    name: str
    group: str
    bearing: float
    speed_ratio: float
    cpa_offset: float
    vessels: tuple[VesselOutcome, ...]
    reached: bool
    reason: str
    duration: float
    delay: float
    continuity: float

    @property
    def min_distance(self) -> float:
        """Least outline distance to any other vessel [m]."""
        return min(v.min_distance for v in self.vessels)


def _situation(result: object, j: int) -> tuple[str, str, float | None]:
    """Latched situation of vessel j, its rule, and when the own ship first had to act."""
    first, act = None, None
    for t, enc in result.encounters:  # type: ignore[attr-defined]
        if enc.index != j or not enc.risk:
            continue
        if first is None:
            first = enc
        if enc.act and act is None:
            act = t
    if first is None:
        return "no risk", "", None
    return first.situation, first.rule, act


def measure_outcome(result: object, case: object, reference: float) -> EncounterOutcome:
    """Measure a finished encounter voyage (the module docstring).

    Parameters
    ----------
    result : VoyageResult
        The voyage with the case's vessels.
    case : EncounterCase
        The encounter.
    reference : float
        Arrival time of the same voyage without the other vessels [s].

    Returns
    -------
    EncounterOutcome
    """
    r = result
    k = np.arange(0, r.X.shape[1], EVERY)
    eta = r.eta[:, k]
    t = r.t[k]
    hulls = shapely.polygons(hull_outline(eta).transpose(2, 1, 0))
    vessels = []
    for j, spec in enumerate(r.scenario.moving_obstacles):
        ring = rectangle_outline((0.0, 0.0), spec.heading, spec.size)
        pos = r.moving[j, k]
        others = shapely.polygons(ring[None] + pos[:, None, :])
        dist = shapely.distance(hulls, others)
        i = int(np.argmin(dist))
        d = pos[i] - eta[:2, i]
        bearing = np.angle(np.exp(1j * (np.arctan2(d[1], d[0]) - eta[2, i])))
        side = "starboard" if bearing > 0 else "port"
        f = np.array([np.cos(spec.heading), np.sin(spec.heading)])
        rel = eta[:2].T - pos  # own relative to the other, (n, 2)
        a, b = rel @ f, rel[:, 0] * -f[1] + rel[:, 1] * f[0]
        crossed = np.flatnonzero(np.sign(b[1:]) != np.sign(b[:-1]))
        if crossed.size:
            side += ", astern" if np.all(a[crossed] < 0) else ", ahead"
        situation, rule, t_act = _situation(r, j)
        ok: bool | None = None
        if situation == "head-on":
            ok = bool(bearing < 0)
        elif situation == "crossing-give-way":
            ok = bool(np.all(a[crossed] < 0))
        elif situation == "crossing-stand-on":
            if t_act is None:
                ok = True  # it never had to act: course and speed kept
            else:
                rel_b = np.angle(np.exp(1j * (np.arctan2(-rel[:, 1], -rel[:, 0]) - eta[2])))
                window = (t >= t_act) & (t <= max(t[i], t_act)) & (rel_b < 0)
                left = eta[:2].T @ np.array([np.sin(eta[2, 0]), -np.cos(eta[2, 0])])
                start = left[np.argmax(t >= t_act)]
                ok = bool(np.all(left[window] - start <= PORT_TOLERANCE))
        vessels.append(VesselOutcome(situation, rule, float(dist[i]), float(t[i]), side, ok))
    duration = float(r.t[-1])
    delay = duration / reference - 1.0 if r.reached else float("inf")
    jumps = r.path.joint_jumps() if len(r.path.segments) > 1 else np.zeros(5)
    return EncounterOutcome(case.name, case.group, case.bearing, case.speed_ratio,
                            case.cpa_offset, tuple(vessels), bool(r.reached), r.reason,
                            duration, delay, float(np.max(jumps)))  # fmt: skip
