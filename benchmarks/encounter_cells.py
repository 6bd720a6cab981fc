"""Issue 13's figures against the BINN cell: the same encounters with other cell sizes.

Every N-th case of one draw of the encounter generator, run with the base voyage's cell
(along x across the leg) replaced, each against the same voyage without the other vessels
at that cell: the median arrival delay, the passes below 1.0 m between hull outlines, the
least distance, the rule's side and the voyages that did not arrive. Several ``--cell``
values are run one after another in the same process pool, so the figures are side by side.

Measured at be0f095 (``--every 3``, 2 workers): draw 0, 4 x 1 m (the default) 34.9 %, 0 below,
side 180/181; 2 x 1 m 31.9 %, 0 below, side 178/181; 3 x 1 m 35.1 %, 3 below, side 171/181;
1 x 1 m 41.2 %, 4 below; 2 x 0.5 m 44.5 %, 4 below. Draw 5: 4 x 1 m 35.4 %, 2 x 1 m 31.7 %,
both 0 below. The dependence is not monotone (the sweep, the gap and the decision radius
follow the cell), so the default is left as it is.

Run: ``.venv/bin/python benchmarks/encounter_cells.py [--draw K] [--every N] [--workers N]
--cell 4 1 --cell 2 1``.
"""

from __future__ import annotations

import argparse
import statistics
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace


def _run(job: tuple) -> tuple[float, float, list, bool]:
    """(delay, least outline distance [m], side_ok per vessel, reached) of one case."""
    from autovoyage.colregs.generator import base_scenario, with_vessels
    from autovoyage.colregs.outcome import measure_outcome
    from autovoyage.sim.voyage import simulate_voyage

    case, cell, reference = job
    r = simulate_voyage(with_vessels(replace(base_scenario(), cell=cell), case), progress=False)
    o = measure_outcome(r, case, reference)
    return o.delay, min(v.min_distance for v in o.vessels), [v.side_ok for v in o.vessels], \
        r.reached


def main() -> None:
    from autovoyage.colregs.generator import base_scenario, encounter_set
    from autovoyage.sim.voyage import simulate_voyage

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draw", type=int, default=0)
    ap.add_argument("--every", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cell", type=float, nargs=2, action="append", metavar=("ALONG", "ACROSS"),
                    help="a BINN cell [m]; repeat for several (default: 4 1 and 2 1)")
    args = ap.parse_args()
    cells = [tuple(c) for c in (args.cell or [(4.0, 1.0), (2.0, 1.0)])]
    cases = encounter_set(args.draw)[:: args.every]
    print(f"draw {args.draw}, every {args.every}: {len(cases)} cases\n")
    print(f"{'cell m':<12}{'reference s':>12}{'median delay':>14}{'below 1 m':>11}"
          f"{'least m':>9}{'side':>10}{'not arrived':>13}")
    with ProcessPoolExecutor(args.workers) as pool:
        for cell in cells:
            ref = float(simulate_voyage(replace(base_scenario(), cell=cell), progress=False).t[-1])
            rows = list(pool.map(_run, [(c, cell, ref) for c in cases]))
            least = [r[1] for r in rows]
            sides = [s for r in rows for s in r[2] if s is not None]
            print(f"{f'{cell[0]:g} x {cell[1]:g}':<12}{ref:>12.1f}"
                  f"{statistics.median(r[0] for r in rows):>14.1%}"
                  f"{sum(d < 1.0 for d in least):>11}{min(least):>9.2f}"
                  f"{f'{sum(sides)}/{len(sides)}':>10}{sum(not r[3] for r in rows):>13}")


if __name__ == "__main__":
    main()
