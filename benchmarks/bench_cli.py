"""The command line's wall time: ``autovoyage --help`` and a warm ``simulate`` of the default voyage.

Figures (issue 19's targets), each the median of ``--repeat`` runs of a fresh process:

* ``help``: ``autovoyage --help`` [s] (target <= 0.3 s);
* ``simulate``: ``autovoyage simulate scenarios/complete_fig9_7.toml --out DIR``, warm (the
  generated libraries built, the roadmap cached), with plots [s] (target <= 1.5 s); also with
  ``--no-plots`` and ``--format npz`` where the checkout has those options.

``--before DIR`` times another checkout (for example ``git worktree add /tmp/base <commit>``)
in the same run, alternating with this one, and prints both side by side: a shared machine is
noisy, so compare within one run.

Run: ``.venv/bin/python benchmarks/bench_cli.py [--repeat N] [--before DIR] [--json FILE]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = "scenarios/complete_fig9_7.toml"


def _time(checkout: Path, args: list[str]) -> float:
    """Wall time of ``autovoyage ARGS`` in a fresh process importing ``checkout``'s package."""
    env = {**os.environ, "PYTHONPATH": str(checkout), "MPLBACKEND": "Agg"}
    cmd = [sys.executable, "-c", "import sys; from autovoyage.cli import main; "
           "sys.exit(main(sys.argv[1:]))", *args]  # fmt: skip
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=checkout, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{checkout}: autovoyage {' '.join(args)} failed:\n{proc.stderr}")
    return wall


def _cases(checkout: Path, out: Path) -> dict[str, list[str]]:
    cases = {"help": ["--help"], "simulate": ["simulate", SCENARIO, "--out", str(out / "a")]}
    helptext = subprocess.run([sys.executable, "-m", "autovoyage.cli", "simulate", "--help"],
                              cwd=checkout, capture_output=True, text=True,
                              env={**os.environ, "PYTHONPATH": str(checkout)}).stdout  # fmt: skip
    if "--no-plots" in helptext:
        cases["simulate --no-plots"] = [*cases["simulate"], "--no-plots"]
        cases["simulate --no-plots --format npz"] = [*cases["simulate"], "--no-plots",
                                                     "--format", "npz"]  # fmt: skip
    return cases


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--before", type=Path, default=None, help="another checkout to compare")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    checkouts = {"this": ROOT} if args.before is None else {"before": args.before, "this": ROOT}
    figures: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        cases = {name: _cases(path, Path(tmp) / name) for name, path in checkouts.items()}
        for name, path in checkouts.items():  # warm: libraries built, roadmap cached
            _time(path, cases[name]["simulate"])
        samples: dict[tuple[str, str], list[float]] = {}
        for _ in range(args.repeat):  # alternate, so both see the same load
            for name, path in checkouts.items():
                for case, argv in cases[name].items():
                    samples.setdefault((name, case), []).append(_time(path, argv))
    for (name, case), s in samples.items():
        figures.setdefault(case, {})[name] = statistics.median(s)
    targets = {"help": 0.3, "simulate": 1.5}
    print(f"{'case':34s} " + " ".join(f"{n:>9s}" for n in checkouts) + "   target")
    for case, by in figures.items():
        cells = " ".join(f"{by[n]:8.2f}s" if n in by else f"{'-':>9s}" for n in checkouts)
        target = targets.get(case)
        mark = "" if target is None else (" met" if by["this"] <= target else " missed")
        print(f"{case:34s} {cells}   {'' if target is None else f'<= {target} s'}{mark}")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2) + "\n")


if __name__ == "__main__":
    main()
