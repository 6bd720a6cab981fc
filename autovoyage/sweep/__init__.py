"""Batches of voyages: a sweep specification, its runs on Dask, one results table.

``load_sweep`` reads a sweep TOML (a base scenario and the keys to vary: uniform draws, a
grid, derived values), ``run_sweep`` runs its voyages grouped into tasks on a
``distributed.Client`` (or in this process), resumably, and ``write_results`` writes
``results.parquet``, ``results.csv``, ``summary.json`` and the plots. Dask and pyarrow are
the ``sweep`` extra (``pip install 'autovoyage[sweep]'``); only running on a client and
writing the table need them.
"""

from autovoyage.sweep.results import varied_columns, write_results
from autovoyage.sweep.runner import SweepOutcome, run_sweep
from autovoyage.sweep.spec import SweepRun, SweepSpec, load_sweep, sweep_from_dict

__all__ = ["SweepOutcome", "SweepRun", "SweepSpec", "load_sweep", "run_sweep", "sweep_from_dict",
           "varied_columns", "write_results"]
