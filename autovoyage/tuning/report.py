"""Files of a tuning run: gains.toml, tuning.json and a convergence plot."""

from __future__ import annotations

import json
import shlex
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from autovoyage.control import ObserverGains, write_gains
from autovoyage.errors import InputError
from autovoyage.outputs import json_safe
from autovoyage.tuning.tune import TuningResult

__all__ = ["write_tuning"]


def write_tuning(
    result: TuningResult, out: Path, *, argv: Sequence[str] | None = None,
    sources: Sequence[Mapping[str, object]] | None = None,
) -> None:  # fmt: skip
    """Write ``gains.toml``, ``tuning.json`` and ``convergence.png`` into ``out``.

    ``gains.toml`` is readable by ``autovoyage simulate --gains``. ``tuning.json`` holds what
    reproduces the run: the command line, the scenarios (name, noise seed, horizon, where each
    came from), the gains before and after, and the summed and per-scenario costs.

    Parameters
    ----------
    result : TuningResult
        The run: its tuned gains (with default observer gains) go to ``gains.toml``, its gains,
        costs, counts and cost history to ``tuning.json`` and the plot.
    out : Path
        Output folder, created if missing; files of the same names are overwritten.
    argv : sequence of str, optional
        The command line's arguments after the program name, recorded as ``argv`` and, shell
        quoted, as ``command`` (``autovoyage ...``); null when left out.
    sources : sequence of mapping, optional
        One JSON-serialisable mapping per scenario of ``result.scenarios``, in that order
        (e.g. ``{"file": ..., "sha256": ...}`` or ``{"random_seed": 3}``), merged into that
        scenario's entry.

    Raises
    ------
    InputError
        ``sources`` is not one mapping per scenario.
    """
    if sources is not None and len(sources) != len(result.scenarios):
        raise InputError(f"`sources` has {len(sources)} entries for {len(result.scenarios)} "
                         "scenarios; give one per scenario")  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    write_gains(out / "gains.toml", result.backstepping, result.pid, ObserverGains())
    entries = [asdict(s) for s in result.scenarios]
    for entry, source in zip(entries, sources or [{}] * len(entries), strict=True):
        entry.update(source)
    info = {
        "command": shlex.join(["autovoyage", *argv]) if argv is not None else None,
        "argv": list(argv) if argv is not None else None,
        "law": result.law, "method": result.method, "weights": list(result.weights),
        "cost": "sum over the scenarios of each voyage's J",
        "cost_before": result.cost_before, "cost_after": result.cost_after,
        "gains_before": {"backstepping": result.backstepping_before.to_dict(),
                         "pid": result.pid_before.to_dict()},
        "gains_after": {"backstepping": result.backstepping.to_dict(),
                        "pid": result.pid.to_dict()},
        "scenarios": entries,
        "iterations": result.iterations, "evaluations": result.evaluations,
        "wall_time_s": result.wall_time_s, "history": result.history,
        "surrogate_before": result.surrogate_before, "surrogate_after": result.surrogate_after,
    }  # fmt: skip
    (out / "tuning.json").write_text(json.dumps(json_safe(info), indent=2, allow_nan=False)
                                     + "\n")  # strict JSON: a non-finite cost is null
    _plot(result, out / "convergence.png")


def _plot(result: TuningResult, path: Path) -> None:
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4), width_ratios=(3, 2))
    ax.plot(range(len(result.history)), result.history, "o-")
    ax.set(xlabel="iteration", ylabel="summed voyage cost J",
           title=f"{result.law} tuning by {result.method}, {len(result.scenarios)} scenario(s)")
    ax.grid(True)
    x = np.arange(len(result.scenarios))
    bx.bar(x - 0.2, [s.cost_before for s in result.scenarios], 0.4, label="before")
    bx.bar(x + 0.2, [s.cost_after for s in result.scenarios], 0.4, label="after")
    bx.set_xticks(x, [s.name for s in result.scenarios], rotation=30, ha="right", fontsize=8)
    bx.set(ylabel="voyage cost J", title="per scenario")
    bx.legend()
    bx.grid(True, axis="y")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
