"""Check gain sets on voyages not used in tuning, against every target of issue 12.

The validation set: the four thesis scenarios over their whole duration (tuning saw their
first 300 s) and the random voyages ``random_voyage(seed)`` of seeds 100-119 (tuning used
seeds 0-7). Each gain set is
simulated on every voyage with the law given (it replaces each scenario's own), measured with
``guidance_metrics`` and checked with ``check_targets`` (``GuidanceTargets()``).

Usage (from the repository root)::

    .venv/bin/python tuning/validate.py --law backstepping \
        --gains old=old new=defaults --json validation.json

A gain set ``defaults`` is the dataclasses' defaults, ``old`` the defaults before issue 12,
item 4 (thesis backstepping gains, PID by ``PIDGains.from_bandwidth(0.2)``); a path is a
``gains.toml`` (its ``[backstepping]`` and ``[pid]`` tables, the observer's defaults).
``--extra`` adds scenario files, listed per voyage but left out of the summary; ``--seeds 0 8``
checks the tuning set instead (used to choose the cost weights, never to validate). Prints
one markdown table per gain set and a side-by-side summary.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from autovoyage.control import BacksteppingGains, PIDGains
from autovoyage.sim.metrics import GuidanceTargets, check_targets, guidance_metrics
from autovoyage.sim.random_voyages import random_voyage
from autovoyage.sim.scenario import load_scenario
from autovoyage.sim.voyage import simulate_voyage
from autovoyage.symbolic.backstepping import kappa0_margin

THESIS = (
    "scenarios/obstacle_course_fig9_5.toml",
    "scenarios/head_on_fig9_6.toml",
    "scenarios/complete_fig9_7.toml",
    "scenarios/complete_fig9_8.toml",
)
SEEDS = range(100, 120)
FIGURES = (
    ("rms_heading_error_rad", "rms psi err [rad]", "max_rms_heading_error", max),
    ("max_position_error_m", "max pos err [m]", "max_position_error", max),
    ("max_tau_ratio", "tau/capacity", "max_tau_ratio", max),
    ("saturated_fraction", "saturated", "max_saturated_fraction", max),
    ("min_obstacle_distance_m", "min dist [m]", "min_obstacle_distance", min),
    ("time_ratio", "time ratio", "max_time_ratio", max),
)


def gain_set(spec: str) -> tuple[BacksteppingGains, PIDGains]:
    """Gains named ``defaults`` or ``old`` or read from a ``gains.toml``."""
    if spec == "defaults":
        return BacksteppingGains(), PIDGains()
    if spec == "old":  # the defaults before issue 12, item 4
        return BacksteppingGains(K1=(0.05, 0.05, 0.035), K2=(99.6, 99.6, 24.9), mu=0.2), \
            PIDGains.from_bandwidth(0.2)
    return BacksteppingGains.from_toml(spec), PIDGains.from_toml(spec)


def voyages(law: str, extra: tuple = (), seeds: range = SEEDS) -> list:
    """The validation voyages with ``law``, then the ``extra`` scenario files."""
    scns = [replace(load_scenario(p), law=law) for p in THESIS]
    scns += [random_voyage(s, law=law) for s in seeds]
    return scns + [replace(load_scenario(p), law=law) for p in extra]


def evaluate(law: str, bs: BacksteppingGains, pid: PIDGains, scns: list) -> list[dict]:
    """Figures and missed targets of every voyage."""
    rows = []
    for s in scns:
        m = guidance_metrics(simulate_voyage(s, backstepping=bs, pid=pid, progress=False))
        rows.append({"name": s.name, "metrics": m, "missed": check_targets(m)})
    return rows


def _fmt(v: object) -> str:
    return "-" if v is None else f"{v:.3g}"


def summary(rows: list[dict]) -> dict:
    """Worst value of each figure over a set of voyages, and how many miss each target."""
    t = GuidanceTargets()
    out = {}
    for key, _, bound, worst in FIGURES:
        vals = [r["metrics"][key] for r in rows if r["metrics"][key] is not None]
        missed = sum(any(m.startswith(key) for m in r["missed"]) for r in rows)
        out[key] = {"worst": worst(vals) if vals else None, "bound": getattr(t, bound),
                    "missed": missed}
    out["voyages_missing_any"] = sum(bool(r["missed"]) for r in rows)
    out["n"] = len(rows)
    return out


def main() -> None:
    """Run the validation and print the tables."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--law", choices=("backstepping", "pid"), required=True)
    ap.add_argument("--gains", nargs="+", required=True, metavar="NAME=SPEC")
    ap.add_argument("--extra", nargs="*", default=(), metavar="SCENARIO.toml",
                    help="more scenario files, reported per voyage but not in the summary")
    ap.add_argument("--seeds", type=int, nargs=2, default=(SEEDS.start, SEEDS.stop),
                    metavar=("FIRST", "STOP"), help="random_voyage seeds FIRST..STOP-1 "
                    "(default 100 120; 0 8 is the tuning set, for choosing weights)")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    seeds = range(*args.seeds)
    n_main = len(THESIS) + len(seeds)
    scns = voyages(args.law, tuple(args.extra), seeds)
    results = {}
    for item in args.gains:
        name, spec = item.split("=", 1)
        bs, pid = gain_set(spec)
        rows = evaluate(args.law, bs, pid, scns)
        results[name] = {"spec": spec, "backstepping": asdict(bs), "pid": asdict(pid),
                         "kappa0_margin": kappa0_margin(np.array(bs.K1), np.array(bs.K2)),
                         "rows": rows, "summary": summary(rows[:n_main])}
        print(f"\n### {name} ({spec}), law {args.law}\n")
        print("| voyage | " + " | ".join(f[1] for f in FIGURES) + " | missed |")
        print("|---" * (len(FIGURES) + 2) + "|")
        for r in rows:
            cells = [_fmt(r["metrics"][f[0]]) for f in FIGURES]
            print(f"| {r['name']} | " + " | ".join(cells) + f" | {len(r['missed'])} |")
    print(f"\n### Worst over the {n_main} voyages (voyages missing the target)\n")
    names = list(results)
    print("| figure | bound | " + " | ".join(names) + " |")
    print("|---" * (len(names) + 2) + "|")
    for key, label, _, _ in FIGURES:
        sums = [results[n]["summary"][key] for n in names]
        cells = [f"{_fmt(x['worst'])} ({x['missed']})" for x in sums]
        print(f"| {label} | {sums[0]['bound']:g} | " + " | ".join(cells) + " |")
    print("| voyages missing any | | " + " | ".join(
        str(results[n]["summary"]["voyages_missing_any"]) for n in names) + " |")
    if args.law == "backstepping":
        print("| kappa0 margin | > 0 | " + " | ".join(
            f"{results[n]['kappa0_margin']:.4g}" for n in names) + " |")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()
