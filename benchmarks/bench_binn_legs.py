"""Long legs on fine BINN cells, end to end: real-time factor, decisions and peak memory.

The set-up of issue 14, as a new user would write it: start (0, 0), ``global = false``,
``acceptance_radius = 0.3``, ``local_area = [10, 2]``, speed 0.2 m/s, nothing else set.

- ``300m``: goal (300, 0), 0.5 m cells;
- ``300m-quarter``: the same with 0.25 m cells;
- ``2km``: goal (2000, 0), 1 m cells (duration 12000 s).

Each leg runs in its own child process (after a 1 s voyage that builds and loads the C), so
its peak resident memory is its own (``os.wait4``). Printed: simulated and wall time, the
real-time factor, the decisions (events ``move``, ``reached``, ``wait``) against the cells
crossed (leg length / cell along), peak RSS.

Run: ``.venv/bin/python benchmarks/bench_binn_legs.py [--legs 300m 2km] [--json FILE]``.
Targets (issue 14): 300m at least 200x real time; decisions at most 1.2x the cells crossed;
2km at least 100x real time within 500 MB.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time

LEGS = {
    "300m": {"goal": 300.0, "cell": 0.5, "duration": 3000.0},
    "300m-quarter": {"goal": 300.0, "cell": 0.25, "duration": 3000.0},
    "2km": {"goal": 2000.0, "cell": 1.0, "duration": 12000.0},
}


def child(name: str) -> None:
    from autovoyage.sim.scenario import scenario_from_dict
    from autovoyage.sim.voyage import simulate_voyage

    leg = LEGS[name]
    scn = scenario_from_dict({
        "voyage": {"start": [0.0, 0.0], "goal": [leg["goal"], 0.0], "speed": 0.2},
        "planner": {"global": False, "cell": [leg["cell"]] * 2, "acceptance_radius": 0.3,
                    "local_area": [10.0, 2.0]},
        "simulation": {"duration": leg["duration"]},
    })  # fmt: skip
    simulate_voyage(dataclasses.replace(scn, duration=1.0), progress=False)  # build, load
    t0 = time.perf_counter()
    res = simulate_voyage(scn, progress=False)
    wall = time.perf_counter() - t0
    decisions = sum(1 for _, kind, _ in res.events if kind in ("move", "reached", "wait"))
    print(json.dumps({"leg": name, "reached": bool(res.reached), "reason": res.reason,
                      "sim_s": float(res.t[-1]), "wall_s": wall, "decisions": decisions,
                      "cells_crossed": leg["goal"] / leg["cell"]}))  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--legs", nargs="+", default=list(LEGS), choices=list(LEGS))
    parser.add_argument("--json", default=None)
    parser.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child)
        return
    rows = []
    for name in args.legs:
        proc = subprocess.Popen([sys.executable, __file__, "--child", name],
                                stdout=subprocess.PIPE, text=True)  # fmt: skip
        out = proc.stdout.read()  # type: ignore[union-attr]
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            print(f"{name}: failed (exit {proc.returncode})")
            continue
        row = json.loads(out.strip().splitlines()[-1])
        row["peak_mb"] = usage.ru_maxrss / 1024
        rows.append(row)
    print(f"{'leg':<14}{'reached':>8}{'sim s':>9}{'wall s':>9}{'x real':>8}{'decisions':>11}"
          f"{'cells':>7}{'dec/cell':>9}{'peak MB':>9}")  # fmt: skip
    for r in rows:
        rtf = r["sim_s"] / r["wall_s"]
        print(f"{r['leg']:<14}{'yes' if r['reached'] else 'NO':>8}{r['sim_s']:>9.1f}"
              f"{r['wall_s']:>9.2f}{rtf:>8.1f}{r['decisions']:>11d}{r['cells_crossed']:>7.0f}"
              f"{r['decisions'] / r['cells_crossed']:>9.3f}{r['peak_mb']:>9.0f}")  # fmt: skip
    for r in rows:
        rtf, ratio = r["sim_s"] / r["wall_s"], r["decisions"] / r["cells_crossed"]
        checks = [f"decisions <= 1.2x cells: {'met' if ratio <= 1.2 else 'MISSED'}"]
        if r["leg"] == "300m":
            checks.append(f">= 200x real time: {'met' if r['reached'] and rtf >= 200 else 'MISSED'}")
        if r["leg"] == "2km":
            checks.append(f">= 100x real time: {'met' if r['reached'] and rtf >= 100 else 'MISSED'}")
            checks.append(f"<= 500 MB: {'met' if r['peak_mb'] <= 500 else 'MISSED'}")
        print(f"  {r['leg']}: " + "; ".join(checks))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
