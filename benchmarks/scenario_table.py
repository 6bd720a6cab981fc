"""The scenario table: the committed voyages and random obstacle maps against issue 12's targets.

Runs every voyage in ``scenarios/*.toml`` and ``--random N`` random voyages
(``autovoyage.sim.random_voyages.random_voyage(seed)``, seeds 0 to N - 1, default 20) with the C
backend, and prints a markdown table: the README's columns and the six figures of
``autovoyage.sim.metrics.guidance_metrics`` (heading and position errors after the first 30 s,
commanded |tau| over capacity, saturated steps, hull to static obstacles, time to goal over
L / u_d with L the arc length of the generated path), a target row, the missed figures in bold,
and for the random set its worst and median rows.

Run: ``.venv/bin/python benchmarks/scenario_table.py [--random N] [--local N]
[--damping {brorby,clarke}] [--json FILE] [--before FILE.json] [--per-seed] [--readme [FILE]]``.
``--local N`` gives each random voyage N obstacles only the local planner sees, near its route
(``random_voyage(seed, n_local=N)``); ``--damping`` sets the
vessel's damping set (``Scenario.damping``: plant and design models) in every voyage, the
committed scenarios' own choice by default; ``--json`` saves every figure,
``--before`` adds the six figures of a saved run as "before" columns, ``--readme`` rewrites
the table between ``<!-- scenario-table:start -->`` and ``<!-- scenario-table:end -->`` in
README.md (or FILE).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

import autovoyage
from autovoyage.sim.metrics import GuidanceTargets, check_targets, guidance_metrics, tau_capacity
from autovoyage.sim.random_voyages import random_voyage
from autovoyage.sim.report import summarize
from autovoyage.sim.scenario import Scenario, load_scenario
from autovoyage.sim.voyage import simulate_voyage

ROOT = Path(__file__).resolve().parents[1]
START, END = "<!-- scenario-table:start -->", "<!-- scenario-table:end -->"
SETTLE = 30.0  # [s]

# (key, header, digits, target bound field or None, worst: "max" or "min")
COLUMNS = (
    ("reached", "reached", None, None, "min"),
    ("sim_time_s", "sim time (s)", 0, None, "max"),
    ("path_length_m", "path L (m)", 1, None, "max"),
    ("local_waypoints", "local waypoints", 0, None, "max"),
    ("min_obstacle_distance_m", "hull to static obstacles (m)", 2, "min_obstacle_distance", "min"),
    ("min_moving_obstacle_distance_m", "hull to moving obstacle (m)", 2, None, "min"),
    ("max_cross_track_error_m", "max cross-track (m)", 2, None, "max"),
    ("rms_heading_error_rad", "rms heading error after 30 s (rad)", 3, "max_rms_heading_error",
     "max"),
    ("max_position_error_m", "max \\|p - p_d\\| after 30 s (m)", 2, "max_position_error", "max"),
    ("max_tau_ratio", "max \\|tau\\| / capacity", 1, "max_tau_ratio", "max"),
    ("saturated_percent", "saturated steps (%)", 1, "max_saturated_fraction", "max"),
    ("time_ratio", "time / (L / u_d)", 2, "max_time_ratio", "max"),
    ("real_time_factor", "x real time", 0, None, "min"),
)  # fmt: skip
TARGET_KEYS = [c[0] for c in COLUMNS if c[3] is not None]


def _git(*args: str) -> str:
    try:
        out = subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True,
                             timeout=30, check=True)  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return ""
    return out.stdout.strip()


def run_voyage(scn: Scenario, targets: GuidanceTargets) -> dict[str, object]:
    """Simulate one voyage; return its figures (summary columns and guidance figures)."""
    r = simulate_voyage(scn)
    s = summarize(r)
    m = guidance_metrics(r, settle=SETTLE)
    rec = {"name": scn.name, "seed": scn.extra.get("seed"), "damping": scn.damping}
    rec.update({k: s[k] for k in ("reached", "reason", "sim_time_s", "local_waypoints",
                                  "min_moving_obstacle_distance_m", "max_cross_track_error_m",
                                  "real_time_factor")})  # fmt: skip
    rec.update(m)
    rec["saturated_percent"] = 100 * m["saturated_fraction"]
    rec["missed"] = check_targets(m, targets)
    return rec


def _value(rec: dict, key: str) -> float:
    """The figure as a number for worst and median. None is inf: for a distance no obstacle
    (the best side of a lower bound), for the time ratio a goal not reached (the worst side)."""
    v = rec.get(key)
    if key == "reached":
        return float(bool(v))
    return np.inf if v is None else float(v)


def summarize_set(recs: list[dict]) -> dict[str, dict[str, float | None]]:
    """Worst and median of every column over a set of voyages (JSON: None for inf)."""
    out: dict[str, dict[str, float | None]] = {"worst": {}, "median": {}}
    for key, _, _, _, worst in COLUMNS:
        vals = np.array([_value(r, key) for r in recs])
        if key == "reached":
            out["worst"][key] = float(np.sum(vals))  # count reached
            out["median"][key] = None
            continue
        w = float(np.max(vals) if worst == "max" else np.min(vals)) if len(vals) else np.inf
        med = float(np.median(vals)) if len(vals) else np.inf
        out["worst"][key] = w if np.isfinite(w) else None
        out["median"][key] = med if np.isfinite(med) else None
    return out


def _cell(key: str, v: object, digits: int | None, bound: float | None, upper: bool) -> str:
    if key == "reached":
        return v if isinstance(v, str) else "" if v is None else "yes" if v else "no"
    if v is None:
        return "not reached" if key == "time_ratio" else "-"
    text = f"{v:,.{digits}f}"
    if bound is not None and (v > bound if upper else v < bound):
        text = f"**{text}**"  # missed
    return text


def _bounds(targets: GuidanceTargets) -> dict[str, tuple[float, bool]]:
    b = {}
    for key, _, _, field, worst in COLUMNS:
        if field is not None:
            value = getattr(targets, field)
            b[key] = (100 * value if key == "saturated_percent" else value, worst == "max")
    return b


def markdown(rows: list[tuple[str, dict]], targets: GuidanceTargets,
             before: dict[str, dict] | None = None) -> str:  # fmt: skip
    """The table: a target row, then one row per (label, figures); with ``before``, the six
    figures of the saved run of the same label as extra columns."""
    bounds = _bounds(targets)
    heads = [c[1] for c in COLUMNS]
    if before is not None:
        heads += [f"before: {c[1]}" for c in COLUMNS if c[0] in TARGET_KEYS]
    lines = ["| scenario | " + " | ".join(heads) + " |", "| --- " * (len(heads) + 1) + "|"]
    target_cells = []
    for key, *_ in COLUMNS:
        if key in bounds:
            value, upper = bounds[key]
            target_cells.append(f"{'<=' if upper else '>='} {value:g}")
        else:
            target_cells.append("yes" if key == "reached" else "")
    if before is not None:
        target_cells += [c for c, (k, *_) in zip(target_cells, COLUMNS, strict=True)
                         if k in TARGET_KEYS]  # fmt: skip
    lines.append("| target (issue 12) | " + " | ".join(target_cells) + " |")
    for label, rec in rows:
        cells = []
        for key, _, digits, _, _ in COLUMNS:
            bound, upper = bounds.get(key, (None, True))
            cells.append(_cell(key, rec.get(key), digits, bound, upper))
        if before is not None:
            old = before.get(label, {})
            for key, _, digits, _, _ in COLUMNS:
                if key in TARGET_KEYS:
                    bound, upper = bounds[key]
                    cells.append(_cell(key, old.get(key), digits, bound, upper) if old else "")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def table_rows(results: dict, *, per_seed: bool) -> list[tuple[str, dict]]:
    """(label, figures) rows of a saved or fresh run: scenarios, then the random set."""
    rows = [(f"`{r['name']}`", r) for r in results["scenarios"]]
    if per_seed:
        rows += [(f"`{r['name']}`", r) for r in results["random"]]
    n = len(results["random"])
    if n:
        worst = dict(results["random_summary"]["worst"])
        worst["reached"] = f"{int(worst['reached'])}/{n}"
        rows.append((f"random ({n}): worst", worst))
        rows.append((f"random ({n}): median", results["random_summary"]["median"]))
    return rows


def _label_map(results: dict) -> dict[str, dict]:
    return dict(table_rows(results, per_seed=True))


def rewrite_readme(path: Path, table: str, note: str) -> None:
    """Replace the text between the scenario-table markers in ``path``."""
    text = path.read_text()
    pattern = re.compile(re.escape(START) + r".*?" + re.escape(END), re.S)
    if not pattern.search(text):
        sys.exit(f"{path}: no {START} ... {END} markers")
    text = pattern.sub(lambda _: f"{START}\n{table}\n\n{note}\n{END}", text, count=1)
    path.write_text(text)


def _order(path: Path) -> tuple[float, str]:
    # thesis figure order (fig9_5 before fig9_6 ...), then the name
    m = re.search(r"fig(\d+)_(\d+)$", path.stem)
    return (float(f"{m[1]}.{int(m[2]):03d}") if m else np.inf, path.stem)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=20, metavar="N",
                        help="random voyages, seeds 0 to N - 1 (default 20)")  # fmt: skip
    parser.add_argument("--local", type=int, default=0, metavar="N",
                        help="local obstacles near the route of each random voyage (default 0)")
    parser.add_argument("--damping", choices=("brorby", "clarke"),
                        help="damping set of every voyage (default: each scenario's own)")
    parser.add_argument("--json", type=Path, metavar="FILE", help="save every figure")
    parser.add_argument("--before", type=Path, metavar="FILE.json",
                        help="add the six figures of a saved run as 'before' columns")  # fmt: skip
    parser.add_argument("--per-seed", action="store_true", help="one row per random voyage")
    parser.add_argument("--readme", type=Path, nargs="?", const=ROOT / "README.md",
                        metavar="FILE", help="rewrite README.md's (or FILE's) table")  # fmt: skip
    args = parser.parse_args()
    targets = GuidanceTargets()
    print(f"autovoyage from {Path(autovoyage.__file__).parent}", file=sys.stderr)
    files = sorted((ROOT / "scenarios").glob("*.toml"), key=_order)

    def damped(scn: Scenario) -> Scenario:
        return scn if args.damping is None else dataclasses.replace(scn, damping=args.damping)

    scenarios = []
    for f in files:
        scenarios.append(run_voyage(damped(load_scenario(f)), targets))
        print(f"{f.stem}: {scenarios[-1]['missed'] or 'all targets met'}", file=sys.stderr)
    randoms = []
    for seed in range(args.random):
        randoms.append(run_voyage(damped(random_voyage(seed, n_local=args.local)), targets))
        print(f"{randoms[-1]['name']}: {randoms[-1]['missed'] or 'all targets met'}",
              file=sys.stderr)  # fmt: skip
    results = {
        "commit": _git("rev-parse", "HEAD"),
        "tracked_changes": bool(_git("status", "--porcelain", "--untracked-files=no")),
        "package": str(Path(autovoyage.__file__).parent),
        "settle_s": SETTLE,
        "damping": args.damping or "each scenario's own",
        "random_local_obstacles": args.local,
        "targets": dataclasses.asdict(targets),
        "capacity": dict(zip(("X_max_N", "Y_max_N", "N_max_Nm"), tau_capacity(), strict=True)),
        "path_length": "arc length of the generated C^3 path (result.path.sample)",
        "scenarios": scenarios,
        "random": randoms,
        "random_summary": summarize_set(randoms),
    }
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results, indent=1) + "\n")
    before = _label_map(json.loads(args.before.read_text())) if args.before else None
    table = markdown(table_rows(results, per_seed=args.per_seed), targets, before)
    print(table)
    if args.readme:
        commit = results["commit"][:7] or "this checkout"
        if results["tracked_changes"]:
            commit += " with uncommitted changes"
        note = (f"Measured at {commit} with `.venv/bin/python benchmarks/scenario_table.py"
                " --readme` (C backend; wall time includes planning and loading the library "
                f"once). Heading and position errors count after the first {SETTLE:g} s; "
                "`max |tau| / capacity` is the largest commanded force or moment over the intact "
                "thrusters' capacity on that axis (`ThrustAllocator().capacity()`), worst axis; "
                "L is the arc length of the generated path; missed targets are in bold. The "
                f"random set is `random_voyage(seed)` for seeds 0-{args.random - 1} "
                "(`autovoyage/sim/random_voyages.py`: 30 m x 30 m, 8 obstacles 1-4 m across, "
                "start to goal 15-25 m, the planner settings of `complete_fig9_7`)."
                + (f" Each random voyage also has {args.local} obstacles only the local "
                   f"planner sees, near its route (`--local {args.local}`)." if args.local
                   else "")
                + (f" Every voyage with `--damping {args.damping}`." if args.damping
                   else ""))  # fmt: skip
        rewrite_readme(args.readme, table, textwrap.fill(note, width=95))


if __name__ == "__main__":
    main()
