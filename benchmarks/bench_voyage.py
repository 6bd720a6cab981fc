"""The default voyage: generated C against the CasADi reference backend, and against a baseline.

Figures (issue 19's targets):

* ``step``: the generated closed-loop step alone, one C call per step, timed call by call from
  C (``benchmarks/c/time_generated.c``) on the inputs the voyage gave each of its steps;
  median and p99 [us] (target: median <= 1 us);
* ``loop``: the closed loop as the voyage runs it, wall time inside ``LoopRunner.run`` per
  step [us] (C and the Python around each stretch);
* ``voyage``: the whole default voyage with planning, best of ``--repeat``, as a real-time
  factor (target >= 10,000x);
* ``ratio``: wall time per simulated second, casadi backend over C (target >= 100x), for
  the whole voyage and for the time inside ``LoopRunner.run`` only (the planners aside).

``--before DIR`` runs the same measurements on another checkout (for example
``git worktree add /tmp/base <commit>``) in a subprocess of this run and prints both side by
side; timings taken on a shared machine are noisy, so compare within one run.

Run: ``.venv/bin/python benchmarks/bench_voyage.py [--scenario FILE] [--casadi-seconds S]
[--repeat N] [--before DIR] [--json FILE]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _record_voyage(scn: object, backend: str = "c", keep: bool = True
                   ) -> tuple[object, list, float]:  # fmt: skip
    """Run the voyage once, recording each stretch's inputs and outputs (``keep``) and the
    wall time spent inside ``LoopRunner.run``."""
    from autovoyage.sim import loop
    from autovoyage.sim.voyage import simulate_voyage

    calls, spent = [], [0.0]
    original = loop.LoopRunner.run

    def run(self, X0, noise, valid, in_service, consts, **kw):  # noqa: ANN001, ANN202
        t0 = time.perf_counter()
        Xs, logs = original(self, X0, noise, valid, in_service, consts, **kw)
        spent[0] += time.perf_counter() - t0
        if not keep:
            return Xs, logs
        calls.append((np.array(X0, dtype=float), np.array(noise, dtype=float),
                      np.array(valid, dtype=float), np.array(in_service, dtype=float),
                      [np.array(c, dtype=float) for c in consts], np.array(Xs),
                      np.array(logs)))  # fmt: skip
        return Xs, logs

    loop.LoopRunner.run = run
    try:
        result = simulate_voyage(scn, backend=backend)
    finally:
        loop.LoopRunner.run = original
    return result, calls, spent[0]


def _step_rows(calls: list) -> np.ndarray:
    """One row of the step's inputs per step the voyage kept (up to each stretch's event)."""
    from autovoyage.symbolic.layout import LOG

    rows = []
    for X0, noise, valid, ins, consts, Xs, logs in calls:
        hit = np.flatnonzero(LOG.get(logs, "event") > 0.5)
        m = int(hit[0]) + 1 if hit.size else Xs.shape[1]
        flat = np.concatenate([np.asarray(c, float).ravel(order="F") for c in consts])
        for j in range(m):
            x = X0 if j == 0 else Xs[:, j - 1]
            rows.append(np.concatenate([x, noise[:, j], valid[:, j], ins[:, j], flat]))
    return np.array(rows)


def _time_step(rows: np.ndarray) -> np.ndarray:
    """Per-call times [us] of the generated step, called once per row from C."""
    sys.path.insert(0, str(HERE))
    from c_timing import time_in_c

    from autovoyage.codegen.generate import generate_function
    from autovoyage.symbolic import closed_loop
    from autovoyage.symbolic.layout import LOG, STATE

    f = closed_loop.step(closed_loop.LoopOptions())
    with tempfile.TemporaryDirectory(prefix="bench-step-") as tmp:
        generate_function(f, tmp)
        _, times = time_in_c(f.name(), rows, STATE.size + LOG.size, generated_dir=tmp)
    return times


def measure(scenario: str, repeat: int, casadi_seconds: float | None) -> dict:
    """Every figure of this checkout (the one ``autovoyage`` is imported from)."""
    from autovoyage.sim.scenario import load_scenario
    from autovoyage.sim.voyage import simulate_voyage

    scn = load_scenario(scenario)
    simulate_voyage(dataclasses.replace(scn, duration=1.0))  # build and load the C once
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        c = simulate_voyage(scn, backend="c")
        walls.append(time.perf_counter() - t0)
    wall_c = min(walls)
    _, calls, loop_wall = _record_voyage(scn)
    rows = _step_rows(calls)
    times = _time_step(rows)
    ref_scn = scn if casadi_seconds is None else dataclasses.replace(scn, duration=casadi_seconds)
    t0 = time.perf_counter()
    ref, _, loop_ref = _record_voyage(ref_scn, "casadi", keep=False)
    wall_ref = time.perf_counter() - t0
    n = ref.X.shape[1]
    sim_c, sim_ref = float(c.t[-1]), float(ref.t[-1])
    return {
        "scenario": scn.name, "reached": bool(c.reached), "sim_s": sim_c,
        "steps": int(c.X.shape[1] - 1), "dt": scn.dt,
        "step_median_us": float(np.median(times)), "step_p99_us": float(np.percentile(times, 99)),
        "step_mean_us": float(np.mean(times)), "step_count": len(times),
        "loop_us_per_step": loop_wall / len(rows) * 1e6,
        "voyage_wall_s": wall_c, "rtf": sim_c / wall_c,
        "casadi_wall_s": wall_ref, "casadi_sim_s": sim_ref,
        "ratio": (wall_ref / sim_ref) / (wall_c / sim_c),
        "loop_ratio": (loop_ref / sim_ref) / (loop_wall / sim_c),
        "max_state_diff": float(np.max(np.abs(c.X[:, :n] - ref.X))),
    }  # fmt: skip


ROWS = (  # key, label, format, target, better
    ("step_median_us", "step, median [us] (C harness)", "{:.2f}", 1.0, "low"),
    ("step_p99_us", "step, p99 [us]", "{:.2f}", None, "low"),
    ("step_mean_us", "step, mean [us]", "{:.2f}", None, "low"),
    ("loop_us_per_step", "loop in the voyage [us/step]", "{:.2f}", None, "low"),
    ("voyage_wall_s", "voyage wall, planning incl. [s]", "{:.3f}", None, "low"),
    ("rtf", "voyage x real time", "{:,.0f}", 10_000, "high"),
    ("ratio", "C vs casadi per sim. second", "{:,.0f}x", 100, "high"),
    ("loop_ratio", "  the same, closed loop only", "{:,.0f}x", None, "high"),
    ("max_state_diff", "max |X_c - X_casadi|", "{:.1e}", 1e-9, "low"),
)


def _verdict(value: float, target: float | None, better: str) -> str:
    if target is None:
        return ""
    ok = value <= target if better == "low" else value >= target
    return "met" if ok else "MISSED"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="scenarios/complete_fig9_7.toml")
    parser.add_argument("--casadi-seconds", type=float, default=None)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--before", type=Path, default=None,
                        help="another checkout, measured in a subprocess of this run")
    parser.add_argument("--json", type=Path, default=None, help="write the figures here")
    parser.add_argument("--measure-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    scenario = str(Path(args.scenario).resolve())
    if args.measure_only:  # the subprocess for --before: figures as JSON on stdout
        print(json.dumps(measure(scenario, args.repeat, args.casadi_seconds)))
        return
    before = None
    if args.before is not None:
        env = dict(os.environ, PYTHONPATH=str(args.before.resolve()))
        cmd = [sys.executable, str(Path(__file__).resolve()), "--measure-only", "--scenario",
               scenario, "--repeat", str(args.repeat)]  # fmt: skip
        if args.casadi_seconds is not None:
            cmd += ["--casadi-seconds", str(args.casadi_seconds)]
        out = subprocess.run(cmd, env=env, cwd=args.before, check=True, capture_output=True,
                             text=True).stdout  # fmt: skip
        before = json.loads(out.strip().splitlines()[-1])
    after = measure(scenario, args.repeat, args.casadi_seconds)
    print(f"scenario {after['scenario']}: {'reached' if after['reached'] else 'not reached'}, "
          f"{after['sim_s']:.1f} s simulated, {after['steps']} steps of {after['dt']} s; "
          f"{after['step_count']} steps timed\n")  # fmt: skip
    head = f"{'figure':<34}" + (f"{'before':>12}" if before else "") + f"{'after':>12}"
    print(head + f"{'target':>10}  verdict")
    for key, label, fmt, target, better in ROWS:
        line = f"{label:<34}"
        if before:
            line += f"{fmt.format(before[key]):>12}"
        tgt = "" if target is None else ("<= " if better == "low" else ">= ") + f"{target:g}"
        line += f"{fmt.format(after[key]):>12}{tgt:>10}  {_verdict(after[key], target, better)}"
        print(line)
    if before:
        print(f"\nstep median {before['step_median_us'] / after['step_median_us']:.1f}x faster, "
              f"voyage {after['rtf'] / before['rtf']:.1f}x faster (same run, same machine)")
    if args.json:
        args.json.write_text(json.dumps({"before": before, "after": after}, indent=2) + "\n")


if __name__ == "__main__":
    main()
