"""Files of a tuning run: gains.toml, tuning.json and a convergence plot."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt

from autovoyage.control import ObserverGains, write_gains
from autovoyage.tuning.tune import TuningResult

__all__ = ["write_tuning"]


def write_tuning(result: TuningResult, out: Path) -> None:
    """Write ``gains.toml``, ``tuning.json`` and ``convergence.png`` into ``out``.

    ``gains.toml`` is readable by ``autovoyage simulate --gains``.

    Parameters
    ----------
    result : TuningResult
        The run: its tuned gains (with default observer gains) go to ``gains.toml``, its costs,
        counts and cost history to ``tuning.json`` and the plot.
    out : Path
        Output folder, created if missing; files of the same names are overwritten.
    """
    out.mkdir(parents=True, exist_ok=True)
    write_gains(out / "gains.toml", result.backstepping, result.pid, ObserverGains())
    info = {
        "law": result.law, "method": result.method, "cost_before": result.cost_before,
        "cost_after": result.cost_after, "iterations": result.iterations,
        "evaluations": result.evaluations, "wall_time_s": result.wall_time_s,
        "history": result.history, "surrogate_before": result.surrogate_before,
        "surrogate_after": result.surrogate_after,
    }  # fmt: skip
    (out / "tuning.json").write_text(json.dumps(info, indent=2) + "\n")
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(range(len(result.history)), result.history, "o-")
    ax.set(xlabel="iteration", ylabel="voyage cost J",
           title=f"{result.law} tuning by {result.method}")  # fmt: skip
    ax.grid(True)
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=100)
    plt.close(fig)
