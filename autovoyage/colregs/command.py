"""The ``autovoyage encounters`` subcommand: generate, run and report COLREG encounters."""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace
from pathlib import Path

from autovoyage.errors import InputError

__all__ = ["add_parser"]

SAFETY_DISTANCE_MAX = 20.0  # [m] the generator's local area is 20 m wide


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``encounters`` to the command line's subcommands.

    Parameters
    ----------
    sub : argparse subparsers
        The ``autovoyage`` command's subcommands.
    """
    p = sub.add_parser(
        "encounters", help="run generated COLREG encounters and write their table and plot",
        description="Generate encounters (a sweep of relative bearings 0-345 deg in 15 deg "
        "steps x speed ratios 0.5-2 x CPA offsets, and 22 multi-vessel cases after the "
        "Imazu set x --seeds draws; --draw K for a fresh set), run every voyage and write "
        "encounters.csv (situation, rule, least hull-outline distance, side passed, delay), "
        "summary.json (the figures "
        "against issue 13's targets) and polar.png.",
    )  # fmt: skip
    p.add_argument("--out", type=Path, default=Path("out/encounters"), help="results folder")
    p.add_argument("--seeds", type=int, default=7, metavar="N",
                   help="draws per multi-vessel template (default 7; 0: sweep only)")  # fmt: skip
    p.add_argument("--draw", type=int, default=0, metavar="K",
                   help="which set of geometries: 0 (default) the standard set, 1, 2, ... a "
                   "fresh draw of bearings, CPA offsets and seeds (encounters not tuned to)")
    p.add_argument("--every", type=int, default=1, metavar="N",
                   help="run every N-th generated case only (default 1: all)")  # fmt: skip
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes (default: the CPUs)")  # fmt: skip
    p.add_argument("--safety-distance", type=float, default=None, metavar="M",
                   help="safety distance between hull outlines (m; default 1.0)")  # fmt: skip
    p.set_defaults(run=_run)


def _run(args: argparse.Namespace) -> int:
    from autovoyage.colregs.generator import MAX_SEEDS, base_scenario, encounter_set
    from autovoyage.colregs.report import MAX_WORKERS, run_encounters, write_report

    if args.every < 1:
        raise InputError(f"`--every` must be >= 1, got {args.every}")
    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise InputError(f"`--workers` must be in [1, {MAX_WORKERS}], got {args.workers}")
    if args.seeds < 0:
        raise InputError(f"`--seeds` must be >= 0, got {args.seeds}")
    if args.draw < 0:
        raise InputError(f"`--draw` must be >= 0, got {args.draw}")
    if args.seeds > MAX_SEEDS:
        raise InputError(f"`--seeds` must be at most {MAX_SEEDS} (22 cases each), got "
                         f"{args.seeds}")  # fmt: skip
    d = args.safety_distance
    if d is not None and not (math.isfinite(d) and 0 < d <= SAFETY_DISTANCE_MAX):
        raise InputError(f"`--safety-distance` must be in (0, {SAFETY_DISTANCE_MAX:g}] m, "
                         f"got {d!r}")  # fmt: skip
    from autovoyage.outputs import results_folder

    owned = ("encounters.csv", "summary.json", "polar.png")
    with results_folder(args.out, "encounters", owned=owned) as folder:  # checked first
        base = base_scenario()
        if args.safety_distance is not None:
            base = replace(base, colregs=replace(base.colregs,
                                                 safety_distance=args.safety_distance))  # fmt: skip
        cases = encounter_set(args.draw, args.seeds)[:: args.every]
        t0 = time.perf_counter()
        outcomes, reference = run_encounters(cases, base=base, workers=args.workers)
        s = write_report(outcomes, reference, folder.path,
                         safety_distance=base.colregs.safety_distance, draw=args.draw)  # fmt: skip
    print(f"encounters: {s['encounters']} in {time.perf_counter() - t0:.0f} s; contacts "
          f"{s['contacts']}, below {s['safety_distance_m']:g} m {s['below_safety']}, least "
          f"{s['min_distance_m']:.2f} m; rule's side {100 * s['side_share']:.1f} % of "
          f"{s['rule_governed']}; median delay {100 * s['median_delay']:.1f} %; not arrived "
          f"{len(s['not_arrived'])}; wrote {args.out}/encounters.csv, summary.json, polar.png")
    return 0
