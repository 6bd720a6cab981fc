"""Batches of voyages: a sweep specification, its runs on Dask, one results table.

``load_sweep`` reads a sweep TOML (a base scenario and the keys to vary: uniform draws, a
grid, derived values), ``run_sweep`` runs its voyages grouped into tasks on a
``distributed.Client`` (or in this process), resumably, and ``write_results`` writes
``results.parquet``, ``results.csv``, ``summary.json`` and the plots. Dask and pyarrow are
the ``sweep`` extra (``pip install 'autovoyage[sweep]'``); only running on a client and
writing the table need them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from autovoyage._lazy import lazy_exports

# loaded on first use, so that the `sweep` subcommand's parser imports nothing heavy
_LAZY = {
    "varied_columns": "autovoyage.sweep.results",
    "write_results": "autovoyage.sweep.results",
    "SweepOutcome": "autovoyage.sweep.runner",
    "run_sweep": "autovoyage.sweep.runner",
    "SweepRun": "autovoyage.sweep.spec",
    "SweepSpec": "autovoyage.sweep.spec",
    "load_sweep": "autovoyage.sweep.spec",
    "sweep_from_dict": "autovoyage.sweep.spec",
}
__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())

if TYPE_CHECKING:
    from autovoyage.sweep.results import varied_columns as varied_columns
    from autovoyage.sweep.results import write_results as write_results
    from autovoyage.sweep.runner import SweepOutcome as SweepOutcome
    from autovoyage.sweep.runner import run_sweep as run_sweep
    from autovoyage.sweep.spec import SweepRun as SweepRun
    from autovoyage.sweep.spec import SweepSpec as SweepSpec
    from autovoyage.sweep.spec import load_sweep as load_sweep
    from autovoyage.sweep.spec import sweep_from_dict as sweep_from_dict

__all__ = ["SweepOutcome", "SweepRun", "SweepSpec", "load_sweep", "run_sweep", "sweep_from_dict",
           "varied_columns", "write_results"]
