"""Sweeps on Dask (issue 18): throughput against simulate_voyage in a loop, and resumption.

The batch is Fig. 9.7's voyage (the default scenario) with a uniform random current in
[-0.02, 0.02]^2 m/s and position noise 0 or 0.01 m, a fresh noise seed per run
(``scenarios/sweeps/current_noise.toml`` with ``samples = N / 2``). Side by side on this
machine, the same N runs:

- ``loop``: ``simulate_voyage`` + ``summarize`` called in a loop (the reference);
- ``inproc``: ``run_sweep`` without a client (the bookkeeping: tasks, rows.jsonl, fsync);
- ``dask-1`` / ``dask-2``: ``run_sweep`` on a LocalCluster of 1 and 2 worker processes,
  started once before the rounds (start-up reported apart; loading the libraries on the
  workers is inside the first round's time).

The runs are split into ``--rounds`` parts and every mode runs each part in turn, so a load
that drifts on a shared machine falls on every mode alike. The overhead of the sweep is
also measured within each run: wall time x workers against the voyages' own time
(``task_wall_s``, simulate_voyage + summarize timed in the worker).

Then ``--resume``: ``autovoyage sweep --workers 0`` in a child process is interrupted
(SIGKILL) after some rows are written and started again with the same --out; the rows the
first call had written must all be reused, and the table must have every run once.

    .venv/bin/python benchmarks/bench_sweep.py [--voyages 200] [--rounds 5] [--resume 8]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "scenarios" / "sweeps" / "current_noise.toml"


def _spec(voyages: int):
    from autovoyage.sweep import sweep_from_dict

    data = tomllib.loads(SPEC.read_text())
    data["sweep"]["samples"] = max(1, voyages // 2)
    return sweep_from_dict(data, SPEC.parent, name="bench")


def _loop(spec) -> dict:
    from autovoyage.sim.report import summarize
    from autovoyage.sim.voyage import simulate_voyage

    t0, c0 = time.perf_counter(), time.process_time()
    for run in spec.runs:
        summarize(simulate_voyage(spec.scenario(run), progress=False))
    return {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}


def _cluster(workers: int):
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address="127.0.0.1:0")  # fmt: skip
    return cluster, Client(cluster), time.perf_counter() - t0


def _sweep(spec, client, out: Path) -> dict:
    from autovoyage.sweep import run_sweep

    shutil.rmtree(out, ignore_errors=True)
    o = run_sweep(spec, out, client=client, progress=False)
    return {"wall_s": o.wall_time_s, "tasks": o.tasks, "failed": o.failed,
            "voyage_s": sum(r.get("task_wall_s", 0.0) for r in o.rows),
            "cpu_s": sum(r.get("task_cpu_s", 0.0) for r in o.rows)}  # fmt: skip


def _resume(voyages: int, tmp: Path) -> dict:
    """Interrupt a sweep after some rows, run it again, count what was kept."""
    data = tomllib.loads(SPEC.read_text())
    data["sweep"]["samples"] = max(1, voyages // 2)
    data["sweep"]["scenario"] = str(SPEC.parent / data["sweep"]["scenario"])
    import tomli_w

    spec_file = tmp / "resume.toml"
    spec_file.write_text(tomli_w.dumps(data))
    out = tmp / "resume"
    cmd = [sys.executable, "-m", "autovoyage.cli", "sweep", str(spec_file), "--out", str(out),
           "--workers", "0", "--task-size", "1", "--no-plots"]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    rows = out / "rows.jsonl"
    want = max(2, voyages // 4)
    while proc.poll() is None:
        if rows.is_file() and len(rows.read_text().splitlines()) >= want:
            proc.send_signal(signal.SIGKILL)  # killed outright: no handler, no clean-up
            break
        time.sleep(0.2)
    proc.wait(timeout=120)
    before = {json.loads(line)["fingerprint"] for line in rows.read_text().splitlines()}
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
    import pyarrow.parquet as pq

    table = pq.read_table(out / "results.parquet").to_pylist()
    kept = sum(r["fingerprint"] in before for r in table)
    return {"rows_before_interrupt": len(before), "kept_after_restart": kept,
            "table_rows": len(table), "distinct_runs": len({r["run"] for r in table}),
            "voyages": voyages, "second_call": again.stdout.strip()}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--voyages", type=int, default=200)
    ap.add_argument("--modes", default="loop,inproc,dask-1,dask-2")
    ap.add_argument("--rounds", type=int, default=5,
                    help="the runs in R parts, every mode on each part in turn, so a load "
                    "that drifts (a shared machine) falls on every mode alike")
    ap.add_argument("--resume", type=int, default=0, metavar="N",
                    help="also the interruption check on N voyages (0: skip)")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    spec = _spec(args.voyages)
    n = len(spec.runs)
    modes = args.modes.split(",")
    res: dict = {"voyages": n, "rounds": args.rounds, "cpus": os.cpu_count(),
                 "load_avg": os.getloadavg(), "modes": {}}  # fmt: skip
    clusters = {}
    for mode in modes:
        if mode.startswith("dask-"):
            clusters[mode] = _cluster(int(mode.split("-")[1]))
            print(f"{mode}: cluster started in {clusters[mode][2]:.1f} s", flush=True)
        elif mode not in ("loop", "inproc"):
            raise SystemExit(f"unknown mode {mode}")
    from dataclasses import replace

    bounds = [round(i * n / args.rounds) for i in range(args.rounds + 1)]
    total = {m: {"wall_s": 0.0, "voyage_s": 0.0, "cpu_s": 0.0, "tasks": 0, "failed": 0}
             for m in modes}  # fmt: skip
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for k in range(args.rounds):
                part = replace(spec, runs=spec.runs[bounds[k] : bounds[k + 1]])
                for mode in modes:
                    if mode == "loop":
                        r = _loop(part)
                    else:
                        client = clusters[mode][1] if mode in clusters else None
                        r = _sweep(part, client, Path(tmp) / f"{mode}-{k}")
                    for key, v in r.items():
                        total[mode][key] += v
                    print(f"round {k + 1}/{args.rounds} {mode:>7}: {len(part.runs)} voyages "
                          f"in {r['wall_s']:6.1f} s", flush=True)  # fmt: skip
            if args.resume:
                res["resume"] = _resume(args.resume, Path(tmp))
    finally:
        for cluster, client, _ in clusters.values():
            client.close()
            cluster.close()
    for mode in modes:
        t = total[mode]
        t["voyages_per_s"] = n / t["wall_s"]
        if mode in clusters:
            t["startup_s"] = clusters[mode][2]
        res["modes"][mode] = t
        line = f"{mode:>7}: {n} voyages in {t['wall_s']:7.1f} s = {t['voyages_per_s']:.3f}/s"
        if t["voyage_s"]:
            over = t["wall_s"] / t["voyage_s"] * int(mode.split("-")[1] if "-" in mode else 1)
            line += (f"; voyages themselves {t['voyage_s']:.1f} s, wall x workers / that = "
                     f"{over:.3f}, {(t['wall_s'] - t['voyage_s'] / int(mode.split('-')[1] if '-' in mode else 1)) / max(t['tasks'], 1) * 1e3:.1f} ms per task of {n / max(t['tasks'], 1):.1f} voyages")
        if t["cpu_s"]:  # a voyage's CPU time over its wall time: below 1, the CPU was shared
            own = t["voyage_s"] or t["wall_s"]
            line += f"; CPU {t['cpu_s']:.1f} s = {t['cpu_s'] / own:.2f} of the voyages' wall"
        print(line)
    if "loop" in total:
        base = total["loop"]["wall_s"]
        for mode in modes:
            if mode != "loop":
                w = total[mode]["wall_s"]
                print(f"{mode:>7} / loop: {w / base:.3f} of the loop's wall time "
                      f"({(w - base) / n * 1e3:+.1f} ms per voyage)")
    if "dask-1" in total and "dask-2" in total:
        sp = total["dask-1"]["wall_s"] / total["dask-2"]["wall_s"]
        res["speedup_2_over_1"] = sp
        print(f"2 workers over 1: {sp:.2f}x (target >= 1.7x)")
    if "loop" in total and "dask-2" in total:
        res["speedup_2_over_loop"] = total["loop"]["wall_s"] / total["dask-2"]["wall_s"]
        print(f"2 workers over the loop: {res['speedup_2_over_loop']:.2f}x")
    if args.resume:
        print(f"resume: {res['resume']}")
    res["load_avg_end"] = os.getloadavg()
    print(f"load average at start {res['load_avg']}, at end {res['load_avg_end']}")
    if args.json:
        args.json.write_text(json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    main()
