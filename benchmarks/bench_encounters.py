"""Issue 13's encounter figures: every generated encounter run, measured against the targets.

The sweep (relative bearings 0-345 deg in 15 deg steps x speed ratios 0.5, 0.75, 1, 1.5, 2 x
CPA offsets -1 ... 1 m, both roots for the slower vessels: 375 cases) and the 22 multi-vessel
templates after the Imazu set x 7 seeded draws (154 cases): 529 voyages of the issue's own
voyage (0, 0) -> (40, 0) at 0.1 m/s with the default BINN, each against the same voyage
without the other vessels. Other vessels keep their course and speed; they never give way.

Printed: wall time, and the figures of :func:`autovoyage.colregs.report.summarize_outcomes`
(contacts, passes below the 1.0 m safety distance between hull outlines, the share of
rule-governed vessels passed on the rule's side, the median arrival delay, the largest jump at
the path's joints) with each target met or missed; the table, summary and polar plot go to
``--out``.

Run: ``.venv/bin/python benchmarks/bench_encounters.py [--out out/bench_encounters]
[--every N] [--seeds N] [--draw K] [--workers N]`` (the same as ``autovoyage
encounters``; ``--draw K`` for a fresh set of geometries,
:func:`autovoyage.colregs.generator.encounter_set`; all 529
took 565 s on 2 otherwise idle cores at 2d99a30, and 2022 s at 786aca8 on the same 2 cores
shared with other jobs, load 6-13; 128 s at e74714a with ``--workers 2``, load 1.7-2.4, the
generated C at -O2 since 5e670b6).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path


def main() -> None:
    from autovoyage.colregs.generator import encounter_set
    from autovoyage.colregs.report import run_encounters, write_report

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("out/bench_encounters"))
    ap.add_argument("--every", type=int, default=1)
    ap.add_argument("--seeds", type=int, default=7)
    ap.add_argument("--draw", type=int, default=0,
                    help="0: the standard set; K > 0: a fresh draw (encounter_set)")
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    cases = encounter_set(args.draw, args.seeds)[:: args.every]
    t0 = time.perf_counter()
    outcomes, reference = run_encounters(cases, workers=args.workers)
    s = write_report(outcomes, reference, args.out, safety_distance=1.0, draw=args.draw)
    wall = time.perf_counter() - t0
    print(f"{len(cases)} encounters in {wall:.0f} s ({wall / max(len(cases), 1):.2f} s each)")
    keys = ("draw", "encounters", "vessels", "reference_arrival_s", "contacts", "below_safety",
            "min_distance_m", "rule_governed", "side_share", "median_delay",
            "max_finite_delay", "max_joint_jump", "situations", "met")  # fmt: skip
    print(json.dumps({k: s[k] for k in keys}, indent=1))
    print("below safety:", s["below_safety_cases"])
    print("wrong side:", s["side_misses"])
    print("not arrived:", s["not_arrived"])


if __name__ == "__main__":
    main()
