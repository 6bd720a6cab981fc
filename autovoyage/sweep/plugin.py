"""The Dask worker plugin that loads the generated libraries once per worker process."""

from __future__ import annotations

from distributed.diagnostics.plugin import WorkerPlugin

from autovoyage.sweep.worker import warm

__all__ = ["WarmLibraries"]


class WarmLibraries(WorkerPlugin):
    """Load the voyage's generated libraries when a worker starts, before any task.

    Registered with ``client.register_plugin``, it also runs on workers that join later (a
    cluster scaled out, dask-jobqueue's jobs). Libraries are built into the worker's
    ``$AUTOVOYAGE_CACHE`` if missing (an atomic rename, so workers sharing a cache never see
    half a library) and stay loaded for every voyage the process runs.

    Parameters
    ----------
    variants : tuple of (law, damping, allocator)
        The closed-loop variants the sweep uses (:func:`~autovoyage.sweep.worker.warm`).
    """

    name = "autovoyage-warm-libraries"

    def __init__(self, variants: tuple[tuple[str, str, str], ...]) -> None:
        self.variants = variants

    def setup(self, worker: object) -> None:
        """Load the libraries on ``worker``.

        Parameters
        ----------
        worker : distributed.Worker
            The worker starting.
        """
        warm(self.variants)
