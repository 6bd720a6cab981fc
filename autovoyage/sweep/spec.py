"""Sweep specifications (TOML): a base scenario and the parameters to vary, validated key by key.

.. code-block:: toml

    [sweep]
    scenario = "../complete_fig9_7.toml"   # the base, relative to this file
    samples = 40                           # random draws per grid point (default 1)
    seed = 1                               # of the draws (default 0)
    gains = "gains.toml"                   # optional: one gains file for every run
    [sweep.uniform]                        # drawn uniformly per run: [low, high]
    "environment.current" = [[-0.02, -0.02], [0.02, 0.02]]   # element-wise for vectors
    current_direction = [0.0, 6.283]       # a bare name: a variable for [sweep.derived]
    [sweep.grid]                           # every combination of the listed values
    "sensors.position_noise" = [0.0, 0.01]
    "moving_obstacles[0].heading" = [3.0, 3.14159]
    gains = ["a.toml", "b.toml"]           # a gains file per run
    [sweep.derived]                        # expressions of the variables, run and sample
    "sensors.seed" = "run"
    "voyage.heading" = "current_direction / 2"

Instead of ``scenario``, ``encounters = { seeds = 2, every = 5 }`` runs the COLREG encounter
generator's cases (:mod:`autovoyage.sweep.encounters`) and ``tracking = { waypoints = ...,
... }`` the path-following validation of the laws (:mod:`autovoyage.sweep.tracking`); the
uniform, grid and derived keys apply on top of either.

Runs are the grid's combinations (in the order of the keys) times ``samples``; run ``i`` is
grid point ``i // samples``, sample ``i % samples``. A sample's draws depend only on (seed,
grid point, sample), so raising ``samples`` keeps the earlier runs. Every run's scenario is
built by :func:`~autovoyage.sim.scenario.scenario_from_dict` when the spec is loaded, so a
bad key or value is a one-line :class:`~autovoyage.errors.InputError` naming the key before
any voyage runs.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from autovoyage.errors import InputError
from autovoyage.inputs import load_toml, read_text, real, show
from autovoyage.sim.scenario import Scenario, scenario_from_dict
from autovoyage.sweep.encounters import (
    ENCOUNTER_VARIABLES,
    EncounterSet,
    case_values,
    encounter_cases,
    encounter_document,
    encounter_set,
)
from autovoyage.sweep.expr import evaluate, names_in
from autovoyage.sweep.keys import is_variable, parse_key, set_key

__all__ = ["SweepRun", "SweepSpec", "load_sweep", "sweep_from_dict"]

#: The most runs one sweep file may expand to (each is validated when the file is loaded).
MAX_RUNS = 100_000
_SWEEP_KEYS = {"scenario", "encounters", "tracking", "samples", "seed", "gains", "uniform", "grid",
               "derived", "name"}
_RESERVED = {"run", "sample", "pi", "gains"}  # names a variable may not take (gains: grid only)


@dataclass(frozen=True)
class SweepRun:
    """One voyage of a sweep.

    Parameters
    ----------
    index : int
        Position in the sweep (grid point x samples + sample).
    grid_point : int
        Index of its combination of the grid's values.
    sample : int
        Index of its draw at that grid point.
    values : dict
        The varied keys (uniform, grid, derived, variables included) and their values, in
        the spec's order; ``gains`` is the gains file's path where the grid varies it.
    document : dict
        Its scenario document (the base with the values set).
    gains : Path, optional
        Its gains file.
    fingerprint : str
        Hash of ``document`` and the gains file's content: a finished row is reused on a
        resumed sweep when its fingerprint is unchanged.
    """

    index: int
    grid_point: int
    sample: int
    values: dict[str, Any]
    document: dict[str, Any]
    gains: Path | None
    fingerprint: str


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep (see the module docstring).

    Parameters
    ----------
    name : str
        Name of the sweep (the file's stem unless ``[sweep] name``).
    scenario_path : Path
        The base scenario file.
    base : dict
        Its parsed document.
    samples : int
        Draws per grid point.
    seed : int
        Seed of the draws.
    uniform : tuple of (key, low, high)
        Uniform ranges; ``low`` and ``high`` are floats or tuples (element-wise).
    grid : tuple of (key, values)
        The grid's keys and their values.
    derived : tuple of (key, expression)
        Derived keys, evaluated in this order.
    gains : Path, optional
        Gains file of every run (unless the grid varies ``gains``).
    runs : tuple of SweepRun
        Every run, validated.
    encounters : EncounterSet, optional
        For an encounter sweep (``[sweep] encounters``), which generated cases it runs; then
        ``scenario_path`` is the sweep file itself and ``base`` the first case's document
        (:mod:`autovoyage.sweep.encounters`).
    tracking : bool
        A tracking sweep (``[sweep] tracking``: :mod:`autovoyage.sweep.tracking`): each
        run's document is ``{"tracking": {...}}``, not a scenario.
    """

    name: str
    scenario_path: Path
    base: dict[str, Any]
    samples: int
    seed: int
    uniform: tuple[tuple[str, Any, Any], ...]
    grid: tuple[tuple[str, tuple[Any, ...]], ...]
    derived: tuple[tuple[str, str], ...]
    gains: Path | None
    runs: tuple[SweepRun, ...]
    encounters: EncounterSet | None = None
    tracking: bool = False

    @property
    def varied(self) -> tuple[str, ...]:
        """The varied keys and variables, in the order of the results' columns."""
        cases = ENCOUNTER_VARIABLES if self.encounters is not None else ()
        return (*cases, *(k for k, _, _ in self.uniform), *(k for k, _ in self.grid),
                *(k for k, _ in self.derived))  # fmt: skip

    def scenario(self, run: SweepRun) -> Scenario:
        """Return the validated scenario of ``run``.

        Parameters
        ----------
        run : SweepRun

        Returns
        -------
        Scenario

        Raises
        ------
        InputError
            A tracking sweep, whose runs are not voyages.
        """
        if self.tracking:
            raise InputError(f"sweep {self.name} is a tracking sweep: its runs are "
                             "path-following runs, not scenarios")  # fmt: skip
        return build_scenario(run.document, str(self.scenario_path.parent),
                              f"{self.name}-{run.index:05d}")  # fmt: skip


def build_scenario(document: dict[str, Any], base_dir: str, name: str) -> Scenario:
    """Validate a run's document into a :class:`~autovoyage.sim.scenario.Scenario`.

    Parameters
    ----------
    document : dict
        The scenario document.
    base_dir : str
        Folder of the base scenario (``map.file`` is relative to it).
    name : str
        The run's name.

    Returns
    -------
    Scenario
    """
    return scenario_from_dict(document, base=Path(base_dir), name=name)


def _number(value: Any, where: str) -> float:
    return real(value, where)  # a huge integer too is refused in one line, not a traceback


def _uniform(key: str, value: Any) -> tuple[Any, Any]:
    where = f'sweep.uniform."{key}"'
    if not isinstance(value, list) or len(value) != 2:
        raise InputError(f"`{where}` must be [low, high], got {value!r}")
    low, high = value
    if isinstance(low, list) or isinstance(high, list):
        if not (isinstance(low, list) and isinstance(high, list) and len(low) == len(high)):
            raise InputError(f"`{where}` must be [[low, ...], [high, ...]] of equal lengths, "
                             f"got {value!r}")  # fmt: skip
        lo = tuple(_number(v, f"{where}[0][{i}]") for i, v in enumerate(low))
        hi = tuple(_number(v, f"{where}[1][{i}]") for i, v in enumerate(high))
        if any(b < a for a, b in zip(lo, hi, strict=True)):
            raise InputError(f"`{where}` must have low <= high element-wise, got {value!r}")
        return lo, hi
    lo, hi = _number(low, f"{where}[0]"), _number(high, f"{where}[1]")
    if hi < lo:
        raise InputError(f"`{where}` must have low <= high, got {value!r}")
    return lo, hi


def _check_key(key: str, table: str) -> None:
    if is_variable(key):
        if key in _RESERVED and not (key == "gains" and table == "sweep.grid"):
            raise InputError(f'`{table}` key "{key}" is reserved ({sorted(_RESERVED)})')
        return
    parse_key(key, table)


def _fingerprint(document: dict[str, Any], gains: Path | None) -> str:
    text = json.dumps({"scenario": document,
                       "gains": read_text(gains, "gains file") if gains is not None else None},
                      sort_keys=True)  # fmt: skip
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _gains_path(value: Any, folder: Path, where: str) -> Path:
    if not isinstance(value, str):
        raise InputError(f"`{where}` must be a path string, got {value!r}")
    path = (folder / value).resolve()
    if not path.is_file():
        raise InputError(f"`{where}`: no gains file {path}")
    return path


def sweep_from_dict(data: dict[str, Any], folder: Path, name: str = "sweep") -> SweepSpec:
    """Validate a parsed sweep TOML document and expand its runs.

    Parameters
    ----------
    data : dict
        The document (a ``[sweep]`` table).
    folder : Path
        Folder the relative paths in it are relative to (the sweep file's).
    name : str, optional
        Name of the sweep.

    Returns
    -------
    SweepSpec

    Raises
    ------
    InputError
        An unknown key, a bad value, or a run whose scenario is invalid: one line naming the
        key (and the run).
    """
    unknown = sorted(set(data) - {"sweep"})
    if unknown:
        raise InputError(f"unknown table or key `{unknown[0]}`; a sweep file has one [sweep] "
                         "table")  # fmt: skip
    sw = data.get("sweep")
    if not isinstance(sw, dict):
        raise InputError("a sweep file needs a [sweep] table")
    unknown = sorted(set(sw) - _SWEEP_KEYS)
    if unknown:
        raise InputError(f"unknown key `sweep.{unknown[0]}`; [sweep] takes {sorted(_SWEEP_KEYS)}")
    encounters = cases = None
    tracking = "tracking" in sw
    given = [k for k in ("scenario", "encounters", "tracking") if k in sw]
    if len(given) > 1:
        raise InputError(f"`sweep.{given[0]}` and `sweep.{given[1]}` exclude each other: a "
                         "sweep runs a scenario, the encounter generator's cases or a "
                         "tracking validation")  # fmt: skip
    if tracking:
        if not isinstance(sw["tracking"], dict):
            raise InputError(f"`sweep.tracking` must be a table, got {sw['tracking']!r}")
        scenario_path = folder / f"{name}.toml"
        base = {"tracking": sw["tracking"]}
    elif "encounters" in sw:
        if "scenario" in sw:
            raise InputError("`sweep.scenario` and `sweep.encounters` exclude each other: an "
                             "encounter sweep's own voyage is the generator's")  # fmt: skip
        encounters = encounter_set(sw["encounters"])
        cases = encounter_cases(encounters)
        if not cases:
            raise InputError(f"`sweep.encounters` = {sw['encounters']!r} selects no case")
        scenario_path = folder / f"{name}.toml"  # the sweep file: relative paths from there
        base = encounter_document(cases[0], encounters.duration)
    else:
        if "scenario" not in sw or not isinstance(sw["scenario"], str):
            raise InputError("`sweep.scenario` must name the base scenario file (or give "
                             "`sweep.encounters` for the encounter generator's cases)")
        scenario_path = (folder / sw["scenario"]).resolve()
        base = load_toml(scenario_path, "`sweep.scenario`")  # one-line errors
    samples = _number(sw.get("samples", 1), "sweep.samples")
    if samples != int(samples) or samples < 1:
        raise InputError(f"`sweep.samples` must be a whole number >= 1, got {sw['samples']!r}")
    seed = _number(sw.get("seed", 0), "sweep.seed")
    if seed != int(seed) or seed < 0:
        raise InputError(f"`sweep.seed` must be a whole number >= 0, got {sw['seed']!r}")
    name = sw.get("name", name)
    if not isinstance(name, str) or not name:
        raise InputError(f"`sweep.name` must be a non-empty string, got {name!r}")
    tables = {}
    for t in ("uniform", "grid", "derived"):
        tables[t] = sw.get(t, {})
        if not isinstance(tables[t], dict):
            raise InputError(f"[sweep.{t}] must be a table of \"key\" = value")
    seen: dict[str, str] = {}
    for t, table in tables.items():
        for key in table:
            _check_key(key, f"sweep.{t}")
            if encounters is not None and key in ENCOUNTER_VARIABLES:
                raise InputError(f'`sweep.{t}` key "{key}" is reserved in an encounter sweep '
                                 f"({list(ENCOUNTER_VARIABLES)})")  # fmt: skip
            if key in seen:
                raise InputError(f'key "{key}" is in both [sweep.{seen[key]}] and [sweep.{t}]')
            seen[key] = t
    uniform = tuple((k, *_uniform(k, v)) for k, v in tables["uniform"].items())
    grid = []
    for key, values in tables["grid"].items():
        if not isinstance(values, list) or not values:
            raise InputError(f'`sweep.grid."{key}"` must be a non-empty list of values, got '
                             f"{values!r}")  # fmt: skip
        if key == "gains":
            values = [_gains_path(v, folder, f"sweep.grid.gains[{i}]")
                      for i, v in enumerate(values)]  # fmt: skip
        grid.append((key, tuple(values)))
    known = {k for k in seen if is_variable(k)} | {"run", "sample"}
    if encounters is not None:
        known |= set(ENCOUNTER_VARIABLES)
    derived = []
    for key, text in tables["derived"].items():
        missing = names_in(text, key) - known - {"pi"}
        if missing:
            raise InputError(f"`sweep.derived.{key}`: unknown name `{sorted(missing)[0]}`; "
                             f"known: {sorted(known | {'pi'})}")  # fmt: skip
        derived.append((key, text))
    gains = _gains_path(sw["gains"], folder, "sweep.gains") if "gains" in sw else None
    if gains is not None and "gains" in tables["grid"]:
        raise InputError("`sweep.gains` and `sweep.grid.gains` exclude each other")
    per_point = int(samples) * (len(cases) if cases else 1)
    total = per_point * math.prod(len(values) for _, values in grid)
    if total > MAX_RUNS:
        what = f"`sweep.samples` = {int(samples)}" + (f" x {len(cases)} cases" if cases else "")
        raise InputError(f"the sweep has {total} runs ({what} x {total // per_point} grid "
                         f"points), more than {MAX_RUNS}; split it into several sweep files")
    runs = _expand(base, scenario_path, int(samples), int(seed), uniform, tuple(grid),
                   tuple(derived), gains, name, cases, encounters)  # fmt: skip
    return SweepSpec(name, scenario_path, base, int(samples), int(seed), uniform, tuple(grid),
                     tuple(derived), gains, runs, encounters, tracking)  # fmt: skip


def _plain(value: Any) -> Any:
    """numpy scalars and tuples to plain Python (JSON and TOML types)."""
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray | np.generic):
        return value.tolist()
    return value


def _expand(base: dict[str, Any], scenario_path: Path, samples: int, seed: int,
            uniform: tuple, grid: tuple, derived: tuple, gains: Path | None,
            name: str, cases: list | None = None,
            encounters: EncounterSet | None = None) -> tuple[SweepRun, ...]:  # fmt: skip
    runs = []
    combos = list(itertools.product(*(values for _, values in grid))) if grid else [()]
    index = 0
    for g, combo in enumerate(combos):
        for c, case in enumerate(cases or [None]):
            if case is not None and encounters is not None:
                base = encounter_document(case, encounters.duration)
            for s in range(samples):
                key = [seed, g, s] if case is None else [seed, g, c, s]
                runs.append(_run(index, g, s, np.random.default_rng(key), base, scenario_path,
                                 uniform, grid, combo, derived, gains, name, case))  # fmt: skip
                index += 1
    return tuple(runs)


def _run(index: int, g: int, s: int, rng: np.random.Generator, base: dict[str, Any],
         scenario_path: Path, uniform: tuple, grid: tuple, combo: tuple, derived: tuple,
         gains: Path | None, name: str, case: Any) -> SweepRun:  # fmt: skip
    values: dict[str, Any] = case_values(case) if case is not None else {}
    for key, lo, hi in uniform:
        draw = rng.uniform(lo, hi)
        values[key] = _plain(draw)
    run_gains = gains
    for (key, _), value in zip(grid, combo, strict=True):
        if key == "gains":
            run_gains = value
            values[key] = str(value)
        else:
            values[key] = value
    variables = {k: v for k, v in values.items() if is_variable(k)}
    variables.update(run=index, sample=s)
    for key, text in derived:
        values[key] = _plain(evaluate(text, variables, key))
        if is_variable(key):
            variables[key] = values[key]
    for key, value in values.items():
        if not _column_value(value):  # checked before any voyage: results.* take it
            raise InputError(f"run {index}: `{_table_of(key, uniform, grid)}` \"{key}\" = "
                             f"{show(value)} cannot be a results column: give a finite number "
                             f"(integers within +-2**63), true or false, a string, or a list "
                             f"of them")  # fmt: skip
    doc = base
    for key, value in values.items():
        if not is_variable(key):
            table = _table_of(key, uniform, grid)
            doc = set_key(doc, key, value, table)
    try:
        if "tracking" in doc:
            from autovoyage.sweep.tracking import tracking_setup
            from autovoyage.sweep.worker import gains_of

            tracking_setup(doc, gains_of(run_gains))
        else:
            build_scenario(doc, str(scenario_path.parent), f"{name}-{index:05d}")
    except InputError as exc:
        varied = ", ".join(f"{k} = {v!r}" for k, v in values.items())
        raise InputError(f"run {index} ({varied}): {exc}") from None
    return SweepRun(index, g, s, values, doc, run_gains, _fingerprint(doc, run_gains))


def _column_value(value: Any) -> bool:
    """Whether ``value`` can be a results column (JSON, CSV and Arrow alike)."""
    if isinstance(value, list):
        return all(_column_value(v) for v in value)
    if isinstance(value, bool | str):
        return True
    if isinstance(value, int):
        return -(2**63) <= value < 2**63
    return isinstance(value, float) and math.isfinite(value)


def _table_of(key: str, uniform: tuple, grid: tuple) -> str:
    """The sweep table a varied key is in (for error messages)."""
    if any(k == key for k, _, _ in uniform):
        return "sweep.uniform"
    if any(k == key for k, _ in grid):
        return "sweep.grid"
    return "sweep.derived"


def load_sweep(path: Path | str) -> SweepSpec:
    """Read and validate a sweep TOML file (see the module docstring).

    Parameters
    ----------
    path : path-like
        The sweep file; its ``scenario`` and gains files are relative to its folder.

    Returns
    -------
    SweepSpec

    Raises
    ------
    InputError
        The file cannot be read, is not TOML, or a key or a run's scenario is invalid.
    """
    path = Path(path)
    data = load_toml(path, "sweep")  # UTF-8, TOML, size and file kind checked
    return sweep_from_dict(data, path.resolve().parent, name=path.stem)
