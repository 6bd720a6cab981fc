"""Where issue 13's arrival delay goes: holding, extra path and slower sailing, by situation.

For every case of one draw of the encounter generator (every N-th), the voyage's delay
against the voyage without the other vessels is split into

* ``hold``: the time the own ship held for moving vessels (its "wait" decisions, one
  stretch of ``STRETCH_STEPS`` steps each);
* ``extra path``: how much longer its track is, and the time that length takes at u_d;
* ``slow``: the rest, sailing slower than u_d (turns the speed profile slows for, side steps,
  starts from rest).

Printed: the medians per situation of the first vessel (the one the case is built around)
and over all cases [s, m].

Run: ``.venv/bin/python benchmarks/encounter_delay.py [--draw K] [--every N] [--workers N]``.
"""

from __future__ import annotations

import argparse
import collections
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np


def _track(result: object) -> float:
    return float(np.sum(np.hypot(*np.diff(result.X[:2], axis=1))))


def _measure(case: object) -> tuple[str, float, float, float]:
    """(situation, arrival [s], holding [s], track length [m]) of one case's voyage."""
    from autovoyage.colregs.generator import base_scenario, with_vessels
    from autovoyage.colregs.outcome import measure_outcome
    from autovoyage.codegen.targets import STRETCH_STEPS  # one hold: a stretch of these
    from autovoyage.sim.voyage import simulate_voyage

    scn = with_vessels(base_scenario(), case)
    r = simulate_voyage(scn, progress=False)
    hold = sum(1 for e in r.events if e[1] == "wait") * STRETCH_STEPS * scn.dt
    situation = measure_outcome(r, case, float(r.t[-1])).vessels[0].situation
    return situation, float(r.t[-1]), hold, _track(r)


def main() -> None:
    from autovoyage.colregs.generator import base_scenario, encounter_set
    from autovoyage.sim.voyage import simulate_voyage

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draw", type=int, default=0)
    ap.add_argument("--every", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    base = base_scenario()
    ref = simulate_voyage(replace(base, moving_obstacles=()), progress=False)
    t_ref, l_ref = float(ref.t[-1]), _track(ref)
    cases = encounter_set(args.draw)[:: args.every]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_measure, cases))
    by = collections.defaultdict(list)
    for situation, t, hold, length in rows:
        extra = length - l_ref
        parts = (t - t_ref, hold, extra, t - t_ref - hold - extra / base.speed)
        by[situation].append(parts)
        by["all"].append(parts)
    print(f"draw {args.draw}, every {args.every}: {len(cases)} cases; reference {t_ref:.1f} s, "
          f"{l_ref:.2f} m\n")  # fmt: skip
    print(f"{'situation':<20}{'cases':>6}{'delay s':>10}{'hold s':>9}{'extra m':>9}{'slow s':>9}")
    for situation, parts in sorted(by.items(), key=lambda kv: kv[0] == "all"):
        med = np.median(np.array(parts), axis=0)
        print(f"{situation:<20}{len(parts):>6}{med[0]:>10.1f}{med[1]:>9.1f}{med[2]:>9.2f}"
              f"{med[3]:>9.1f}")


if __name__ == "__main__":
    main()
