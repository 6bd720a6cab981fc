"""Encounter sweeps: the COLREG encounter generator's cases as the runs of a sweep.

A sweep file with ``[sweep] encounters = {...}`` instead of ``scenario`` runs the cases of
:mod:`autovoyage.colregs.generator` through the sweep machinery (tasks on Dask, resumable
rows, one results table):

.. code-block:: toml

    [sweep]
    encounters = { seeds = 2, every = 5 }   # the generator's cases, every 5th
    [sweep.grid]                            # optional: every case at every grid point
    "colregs.safety_distance" = [1.0, 1.5]

``encounters`` takes ``single`` (the single-vessel sweep of relative bearings, speed ratios
and CPA offsets: 375 cases; default true), ``seeds`` (draws per multi-vessel template, 22
templates after the Imazu set; default 0), ``every`` (every N-th case, as ``autovoyage
encounters --every``; default 1), ``draw`` (0: the standard geometries; K >= 1 a fresh
draw, as ``autovoyage encounters --draw``; default 0) and ``duration`` (each voyage's time
limit [s]; default 1500). The own voyage is the generator's
(:func:`~autovoyage.colregs.generator.base_scenario`)
as a scenario document, with the case's vessels as ``[[moving_obstacles]]``; uniform, grid
and derived keys apply on top. Each run's variables ``case``, ``group``, ``bearing`` [deg],
``speed_ratio`` and ``cpa_offset`` [m] are columns (and names for ``[sweep.derived]``).

Each row holds the voyage's summary figures and the encounter's outcome
(:func:`~autovoyage.colregs.outcome.measure_outcome`): ``encounter.min_distance_m`` (least
hull-outline distance to any vessel), ``encounter.delay`` (against the voyage without the
vessels, which each worker simulates once per distinct own voyage), ``encounter.side_ok``
(all rule-governed vessels passed on the rule's side; null where no rule governs) and per
vessel ``encounter.vessel[j].situation``, ``.rule``, ``.min_distance_m``, ``.t_min_s``,
``.side`` and ``.side_ok``. ``summary.json`` adds the generator's figures against issue 13's
targets (:func:`~autovoyage.colregs.report.summarize_outcomes`) under ``encounters``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

from autovoyage.errors import InputError
from autovoyage.inputs import real, show
from autovoyage.outputs import json_safe

__all__ = ["ENCOUNTER_VARIABLES", "EncounterSet", "encounter_cases", "encounter_document",
           "encounter_set", "encounter_summary", "measure_encounter"]

#: The variables an encounter sweep gives each run (columns, names for derived expressions).
ENCOUNTER_VARIABLES = ("case", "group", "bearing", "speed_ratio", "cpa_offset")
_KEYS = {"single", "seeds", "every", "draw", "duration"}


@dataclass(frozen=True)
class EncounterSet:
    """Which generated encounters a sweep runs (the module docstring).

    Parameters
    ----------
    single : bool
        Include the single-vessel sweep.
    seeds : int
        Draws per multi-vessel template.
    every : int
        Every N-th case of the generated list.
    duration : float
        Time limit of each voyage [s].
    draw : int
        Which geometries: 0 the standard set, K >= 1 a fresh draw
        (:func:`autovoyage.colregs.generator.encounter_set`).
    """

    single: bool = True
    seeds: int = 0
    every: int = 1
    duration: float = 1500.0
    draw: int = 0


def _whole(value: Any, where: str, low: int, high: int | None = None) -> int:
    try:
        x = real(value, where)  # a number, finite as a float (10**400 is not)
    except InputError:
        x = math.nan
    if not (x == int(x) if math.isfinite(x) else False) or x < low \
            or (high is not None and x > high):  # fmt: skip
        bound = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise InputError(f"`{where}` must be a whole number {bound}, got {show(value)}")
    return int(x)


def encounter_set(value: Any) -> EncounterSet:
    """Validate ``[sweep] encounters``.

    Parameters
    ----------
    value : Any
        The parsed value: an inline table.

    Returns
    -------
    EncounterSet

    Raises
    ------
    InputError
        Not a table, an unknown key or a bad value, naming ``sweep.encounters.<key>``; a set
        without any case.

    Examples
    --------
    >>> encounter_set({"seeds": 2, "every": 5})
    EncounterSet(single=True, seeds=2, every=5, duration=1500.0, draw=0)
    """
    if not isinstance(value, dict):
        raise InputError(f"`sweep.encounters` must be a table such as {{ seeds = 2, every = 5 "
                         f"}}, got {value!r}")  # fmt: skip
    unknown = sorted(set(value) - _KEYS)
    if unknown:
        raise InputError(f"unknown key `sweep.encounters.{unknown[0]}`; it takes {sorted(_KEYS)}")
    single = value.get("single", True)
    if not isinstance(single, bool):
        raise InputError(f"`sweep.encounters.single` must be true or false, got {single!r}")
    from autovoyage.colregs.generator import MAX_SEEDS  # here: the generator imports casadi

    seeds = _whole(value.get("seeds", 0), "sweep.encounters.seeds", 0, MAX_SEEDS)
    every = _whole(value.get("every", 1), "sweep.encounters.every", 1)
    draw = _whole(value.get("draw", 0), "sweep.encounters.draw", 0)
    duration = value.get("duration", 1500.0)
    try:
        duration = real(duration, "sweep.encounters.duration", lo=0, lo_open=True)
    except InputError:
        raise InputError(f"`sweep.encounters.duration` must be a positive number of seconds, "
                         f"got {show(duration)}") from None  # fmt: skip
    if not single and seeds == 0:
        raise InputError("`sweep.encounters` selects no case: single = false and seeds = 0")
    return EncounterSet(single, seeds, every, float(duration), draw)


def encounter_cases(config: EncounterSet) -> list:
    """Return the generated cases of ``config``, in the order of ``autovoyage encounters``.

    Parameters
    ----------
    config : EncounterSet

    Returns
    -------
    list of EncounterCase
    """
    from autovoyage.colregs.generator import encounter_set as generated

    return generated(config.draw, config.seeds, single=config.single)[:: config.every]


def encounter_document(case: Any, duration: float) -> dict[str, Any]:
    """Return the scenario document of one case: the generator's own voyage and its vessels.

    Parameters
    ----------
    case : EncounterCase
        The encounter.
    duration : float
        Time limit [s].

    Returns
    -------
    dict
        The TOML document whose scenario is ``with_vessels(base_scenario(duration=...), case)``.
    """
    from autovoyage.colregs.generator import base_scenario

    base = base_scenario(duration=duration)
    return {
        "voyage": {"start": list(base.start), "goal": list(base.goal), "heading": base.heading,
                   "speed": base.speed},
        "planner": {"global": base.use_global},
        "simulation": {"duration": base.duration},
        "moving_obstacles": [{"start": list(v.start), "heading": v.heading, "speed": v.speed,
                              "size": list(v.size), "inflate": v.inflate}
                             for v in case.vessels],
    }  # fmt: skip


def case_values(case: Any) -> dict[str, Any]:
    """The run's variables of a case (:data:`ENCOUNTER_VARIABLES`).

    Parameters
    ----------
    case : EncounterCase

    Returns
    -------
    dict
    """
    return {"case": case.name, "group": case.group, "bearing": case.bearing,
            "speed_ratio": case.speed_ratio, "cpa_offset": case.cpa_offset}  # fmt: skip


_REFERENCES: dict[str, float] = {}  # arrival time without vessels, per own voyage and process


@dataclass(frozen=True)
class _Case:
    name: str
    group: str
    bearing: float
    speed_ratio: float
    cpa_offset: float


def _reference(scenario: Any, gains: dict | None) -> float:
    from dataclasses import replace

    from autovoyage.sim.voyage import simulate_voyage

    alone = replace(scenario, moving_obstacles=(), name="reference")
    key = json.dumps([repr(alone), repr(sorted((gains or {}).items()))])
    if key not in _REFERENCES:
        ref = simulate_voyage(alone, progress=False, **(gains or {}))
        if not ref.reached:
            raise InputError(f"the voyage without other vessels does not arrive: {ref.reason}")
        _REFERENCES[key] = float(ref.t[-1])
    return _REFERENCES[key]


def measure_encounter(result: Any, values: dict[str, Any], gains: dict | None) -> dict[str, Any]:
    """Return the encounter columns of a finished voyage (the module docstring).

    Parameters
    ----------
    result : VoyageResult
        The voyage with the case's vessels.
    values : dict
        The run's values (its :data:`ENCOUNTER_VARIABLES`).
    gains : dict, optional
        The run's gains (the reference voyage uses them too).

    Returns
    -------
    dict
        ``encounter.*`` columns.
    """
    from autovoyage.colregs.outcome import measure_outcome

    case = _Case(*(values[k] for k in ENCOUNTER_VARIABLES))
    reference = _reference(result.scenario, gains)
    o = measure_outcome(result, case, reference)
    governed = [bool(v.side_ok) for v in o.vessels if v.side_ok is not None]
    row: dict[str, Any] = {
        "encounter.min_distance_m": float(o.min_distance),
        "encounter.delay": float(o.delay) if math.isfinite(o.delay) else None,
        "encounter.side_ok": all(governed) if governed else None,
        "encounter.reached": bool(o.reached), "encounter.duration_s": float(o.duration),
        "encounter.reference_s": reference, "encounter.continuity": float(o.continuity),
        "encounter.safety_distance_m": float(result.scenario.colregs.safety_distance),
        "encounter.vessels": len(o.vessels),
    }  # fmt: skip
    for j, v in enumerate(o.vessels):
        p = f"encounter.vessel[{j}]"
        row.update({f"{p}.situation": v.situation, f"{p}.rule": v.rule,
                    f"{p}.min_distance_m": float(v.min_distance), f"{p}.t_min_s": float(v.t_min),
                    f"{p}.side": v.side,
                    f"{p}.side_ok": None if v.side_ok is None else bool(v.side_ok)})  # fmt: skip
    return row


def encounter_summary(rows: list[dict[str, Any]]) -> dict[str, Any] | None:
    """Return the generator's figures over the measured rows, or None (no encounter rows).

    Parameters
    ----------
    rows : list of dict
        A sweep's rows.

    Returns
    -------
    dict or None
        :func:`~autovoyage.colregs.report.summarize_outcomes` over the rows that ran, with
        the safety distance and reference of the first (``mixed`` lists the values where the
        rows differ: a grid over the safety distance or the own voyage), or None.
    """
    from autovoyage.colregs.outcome import EncounterOutcome, VesselOutcome
    from autovoyage.colregs.report import summarize_outcomes

    measured = [r for r in rows if r.get("status") == "ok" and "encounter.vessels" in r]
    if not measured:
        return None
    outcomes = []
    for r in measured:
        vessels = tuple(
            VesselOutcome(r[f"encounter.vessel[{j}].situation"], r[f"encounter.vessel[{j}].rule"],
                          r[f"encounter.vessel[{j}].min_distance_m"],
                          r[f"encounter.vessel[{j}].t_min_s"], r[f"encounter.vessel[{j}].side"],
                          r[f"encounter.vessel[{j}].side_ok"])
            for j in range(r["encounter.vessels"])
        )  # fmt: skip
        delay = r["encounter.delay"]
        outcomes.append(EncounterOutcome(
            r["case"], r["group"], r["bearing"], r["speed_ratio"], r["cpa_offset"], vessels,
            r["encounter.reached"], r.get("reason", ""), r["encounter.duration_s"],
            float("inf") if delay is None else delay, r["encounter.continuity"]))  # fmt: skip
    first = measured[0]
    summary = summarize_outcomes(outcomes, first["encounter.reference_s"],
                                 first["encounter.safety_distance_m"])  # fmt: skip
    mixed = {k: sorted({r[f"encounter.{k}"] for r in measured})
             for k in ("reference_s", "safety_distance_m")}  # fmt: skip
    summary["mixed"] = {k: v for k, v in mixed.items() if len(v) > 1}
    return json_safe(summary)
