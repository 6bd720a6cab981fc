"""The default voyage, generated C against the CasADi reference backend, side by side.

Both backends run the same closed loop (planners in Python at events; per step: guidance,
backstepping, observer, allocation, CSAD with current). The C backend runs whole stretches in
the generated C; the casadi backend calls the CasADi step function from Python once per step.

Run: ``.venv/bin/python benchmarks/bench_voyage.py [--scenario FILE] [--casadi-seconds S]``.
The casadi backend is run on the first ``S`` simulated seconds (default: the whole voyage).
Targets (issue 8): C at least 100x faster than casadi per simulated second, and the whole
voyage, planning included, at least 2000x faster than real time.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

from autovoyage.sim.scenario import load_scenario
from autovoyage.sim.voyage import simulate_voyage


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="scenarios/complete_fig9_7.toml")
    parser.add_argument("--casadi-seconds", type=float, default=None)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    scn = load_scenario(args.scenario)
    simulate_voyage(dataclasses.replace(scn, duration=1.0))  # build and load the C once
    walls = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        c = simulate_voyage(scn, backend="c")
        walls.append(time.perf_counter() - t0)
    wall_c = min(walls)
    ref_scn = scn if args.casadi_seconds is None else dataclasses.replace(
        scn, duration=args.casadi_seconds
    )  # fmt: skip
    t0 = time.perf_counter()
    ref = simulate_voyage(ref_scn, backend="casadi")
    wall_ref = time.perf_counter() - t0
    n = ref.X.shape[1]
    diff = float(np.max(np.abs(c.X[:, :n] - ref.X)))
    sim_c, sim_ref = c.t[-1], ref.t[-1]
    print(f"scenario {scn.name}: {'reached' if c.reached else c.reason}, {sim_c:.1f} s simulated,"
          f" {c.X.shape[1] - 1} steps of {scn.dt} s\n")  # fmt: skip
    print(f"{'backend':<8}{'sim s':>9}{'wall s':>9}{'us/step':>9}{'x real time':>13}")
    for name, sim, wall in (("c", sim_c, wall_c), ("casadi", sim_ref, wall_ref)):
        print(f"{name:<8}{sim:>9.1f}{wall:>9.3f}{wall / (sim / scn.dt) * 1e6:>9.2f}"
              f"{sim / wall:>13,.0f}")  # fmt: skip
    ratio = (wall_ref / sim_ref) / (wall_c / sim_c)
    print(f"\nC vs casadi per simulated second: {ratio:,.0f}x (target >= 100x): "
          f"{'met' if ratio >= 100 else 'MISSED'}")  # fmt: skip
    rtf = sim_c / wall_c
    print(f"whole voyage with planning: {rtf:,.0f}x real time (target >= 2000x): "
          f"{'met' if rtf >= 2000 else 'MISSED'}")  # fmt: skip
    print(f"largest state difference over the common {sim_ref:.0f} s: {diff:.2e}")


if __name__ == "__main__":
    main()
