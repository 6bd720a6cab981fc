"""Run generated encounters and write their table, figures against the targets, polar plot.

``autovoyage encounters --out DIR`` writes

- ``encounters.csv``: one row per encounter and other vessel: case, situation, rule, least
  outline distance, side passed, whether it is the rule's side, delay against the voyage
  without the other vessels, whether the goal was reached;
- ``summary.json``: the figures against the issue's targets (:func:`summarize_outcomes`);
- ``polar.png``: the single-vessel sweep by relative bearing at the start (angle) and least
  outline distance (radius), coloured by situation, crosses where the side was wrong.
"""

from __future__ import annotations

import csv
import json
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np

from autovoyage.colregs.generator import EncounterCase, base_scenario, with_vessels
from autovoyage.colregs.outcome import EncounterOutcome, measure_outcome
from autovoyage.errors import InputError
from autovoyage.outputs import json_safe
from autovoyage.sim.scenario import Scenario

__all__ = ["TARGETS", "run_encounters", "summarize_outcomes", "write_report"]

#: the issue's targets: encounters, share on the rule's side, median delay
TARGETS = {"encounters": 500, "side_share": 0.98, "median_delay": 0.30}
CONTINUITY = 1e-6  # largest joint jump that counts as C^3 (relative) and psi_d (rad)
MAX_WORKERS = 1024  # processes at most (a pool starts them all at once)


def _run(args: tuple[Scenario, EncounterCase, float]) -> EncounterOutcome:
    from autovoyage.sim.voyage import simulate_voyage  # a worker imports it once

    base, case, reference = args
    result = simulate_voyage(with_vessels(base, case), progress=False)
    return measure_outcome(result, case, reference)


def run_encounters(cases: list[EncounterCase], *, base: Scenario | None = None,
                   workers: int | None = None) -> tuple[list[EncounterOutcome], float]:  # fmt: skip
    """Run every case's voyage and measure it.

    Parameters
    ----------
    cases : list of EncounterCase
        The encounters (:mod:`autovoyage.colregs.generator`).
    base : Scenario, optional
        The own voyage (default :func:`~autovoyage.colregs.generator.base_scenario`).
    workers : int, optional
        Processes (default: the CPUs; never more than there are cases), at most
        :data:`MAX_WORKERS`; 1 runs them in this process.

    Returns
    -------
    outcomes : list of EncounterOutcome
        In the order of ``cases``.
    reference : float
        Arrival time of the voyage without other vessels [s].

    Raises
    ------
    InputError
        ``workers`` not in [1, MAX_WORKERS], or the voyage without other vessels does not
        arrive.
    """
    from autovoyage.sim.voyage import simulate_voyage

    base = base or base_scenario()
    n = (os.cpu_count() or 1) if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_WORKERS:
        raise InputError(f"`workers` must be a whole number in [1, {MAX_WORKERS}], got "
                         f"{workers!r}")  # fmt: skip
    ref = simulate_voyage(replace(base, moving_obstacles=()), progress=False)
    if not ref.reached:
        raise InputError(f"the voyage without other vessels does not arrive: {ref.reason}")
    reference = float(ref.t[-1])
    jobs = [(base, c, reference) for c in cases]
    if n == 1 or len(cases) <= 1:
        return [_run(j) for j in jobs], reference
    with ProcessPoolExecutor(max_workers=min(n, len(cases))) as pool:  # no idle process
        return list(pool.map(_run, jobs, chunksize=4)), reference


def summarize_outcomes(outcomes: list[EncounterOutcome], reference: float,
                       safety_distance: float) -> dict[str, object]:  # fmt: skip
    """Return the figures against :data:`TARGETS`.

    Parameters
    ----------
    outcomes : list of EncounterOutcome
        Measured encounters.
    reference : float
        Arrival time without other vessels [s].
    safety_distance : float
        The safety distance between outlines [m].

    Returns
    -------
    dict
        Counts (encounters, vessels, contacts, passes below the safety distance, not
        arrived), the least outline distance, the share of rule-governed vessels passed on
        the rule's side (with the misses named), the median and largest finite delay, the
        largest joint jump, per-situation counts, and ``met`` per target.
    """
    dists = np.array([o.min_distance for o in outcomes])
    governed = [(o.name, v) for o in outcomes for v in o.vessels if v.side_ok is not None]
    wrong = [f"{name} ({v.situation}: {v.side})" for name, v in governed if not v.side_ok]
    delays = np.array([o.delay for o in outcomes])
    share = 1.0 - len(wrong) / len(governed) if governed else 1.0
    median = float(np.median(delays)) if outcomes else float("nan")
    situations: dict[str, int] = {}
    for o in outcomes:
        for v in o.vessels:
            situations[v.situation] = situations.get(v.situation, 0) + 1
    below = [o.name for o in outcomes if o.min_distance < safety_distance]
    continuity = max((o.continuity for o in outcomes), default=0.0)
    return {
        "encounters": len(outcomes),
        "vessels": int(sum(len(o.vessels) for o in outcomes)),
        "reference_arrival_s": reference,
        "safety_distance_m": safety_distance,
        "contacts": int(np.sum(dists <= 0.0)),
        "below_safety": len(below),
        "below_safety_cases": below,
        "min_distance_m": float(dists.min()) if outcomes else None,
        "rule_governed": len(governed),
        "side_share": share,
        "side_misses": wrong,
        "median_delay": median,
        "max_finite_delay": float(np.max(delays[np.isfinite(delays)], initial=0.0)),
        "not_arrived": [o.name for o in outcomes if not o.reached],
        "max_joint_jump": continuity,
        "situations": situations,
        "met": {
            # the target: none below the safety distance, over >= 500 encounters
            "no_contact_or_pass_below_safety_in_500":
                len(outcomes) >= TARGETS["encounters"] and not below,
            "side_share": share >= TARGETS["side_share"],
            "median_delay": median <= TARGETS["median_delay"],
            "c3_and_psi_d": continuity <= CONTINUITY,
        },
    }  # fmt: skip


def _polar(outcomes: list[EncounterOutcome], path: Path, safety: float) -> None:
    import matplotlib.pyplot as plt

    colours = {"head-on": "tab:red", "crossing-give-way": "tab:blue",
               "crossing-stand-on": "tab:green", "overtaking": "tab:orange",
               "overtaken": "tab:purple", "no risk": "tab:gray"}  # fmt: skip
    fig = plt.figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)  # bearings clockwise from the bow, as on a compass
    seen = set()
    for o in outcomes:
        if o.group != "sweep":
            continue
        v = o.vessels[0]
        jitter = 0.04 * (o.speed_ratio - 1.25)
        label = v.situation if v.situation not in seen else None
        seen.add(v.situation)
        ax.scatter(np.deg2rad(o.bearing) + jitter, v.min_distance, s=14,
                   c=colours.get(v.situation, "k"), marker="x" if v.side_ok is False else "o",
                   label=label)  # fmt: skip
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(t, np.full_like(t, safety), "k--", lw=1, label=f"safety {safety:g} m")
    ax.set_title("Sweep: least outline distance (m) by relative bearing at the start\n"
                 "(x: not the rule's side)", fontsize=10)  # fmt: skip
    ax.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.15), fontsize=8)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def write_report(outcomes: list[EncounterOutcome], reference: float, out: Path, *,
                 safety_distance: float, draw: int | None = None) -> dict[str, object]:  # fmt: skip
    """Write ``encounters.csv``, ``summary.json`` and ``polar.png`` into ``out``.

    Parameters
    ----------
    outcomes : list of EncounterOutcome
        Measured encounters.
    reference : float
        Arrival time without other vessels [s].
    out : Path
        Folder, created if missing.
    safety_distance : float
        The safety distance between outlines [m].
    draw : int, optional
        Which set of geometries the cases are
        (:func:`~autovoyage.colregs.generator.encounter_set`): recorded in the summary as
        ``draw``.

    Returns
    -------
    dict
        The summary (:func:`summarize_outcomes`), with ``draw`` where given.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "encounters.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "group", "bearing_deg", "speed_ratio", "cpa_offset_m", "vessel",
                    "situation", "rule", "min_outline_distance_m", "t_min_s", "side",
                    "side_ok", "delay", "reached"])  # fmt: skip
        for o in outcomes:
            for j, v in enumerate(o.vessels, start=1):
                w.writerow([o.name, o.group, f"{o.bearing:g}", f"{o.speed_ratio:g}",
                            f"{o.cpa_offset:g}", j, v.situation, v.rule,
                            f"{v.min_distance:.3f}", f"{v.t_min:.1f}", v.side,
                            "" if v.side_ok is None else int(v.side_ok), f"{o.delay:.3f}",
                            int(o.reached)])  # fmt: skip
    summary = summarize_outcomes(outcomes, reference, safety_distance)
    if draw is not None:
        summary["draw"] = int(draw)
    (out / "summary.json").write_text(json.dumps(json_safe(summary), indent=2,
                                                 allow_nan=False) + "\n")  # strict JSON
    _polar(outcomes, out / "polar.png", safety_distance)
    return summary
