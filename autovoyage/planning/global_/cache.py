"""Roadmap cache: built once per (map content, clearance), kept in memory and on disk.

The key is a SHA-256 of the map's polygons (WKB, in order), the clearance, the pruning
switch and :data:`FORMAT`, so an edited map or a new planner version never meets a stale
entry (as the generated libraries are named by a hash of their source). On disk an entry is
one ``.npz`` under ``$AUTOVOYAGE_CACHE/roadmaps/`` (default ``~/.cache/autovoyage``), written
to a temporary name and renamed, so a reader never sees half a file.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections import OrderedDict
from pathlib import Path

import numpy as np
import shapely

from autovoyage.planning.global_.maps import Map
from autovoyage.planning.global_.visibility import FreeSpace
from autovoyage.planning.global_.voronoi import Roadmap

__all__ = ["FORMAT", "cached_roadmap", "roadmap_key"]

FORMAT = "roadmap-v5"  # bump when the roadmap or the free space is built differently
MEMORY_ENTRIES = 8  # maps kept in memory, least recently used dropped first
_MEMORY: OrderedDict[str, tuple[Roadmap, FreeSpace]] = OrderedDict()


def roadmap_key(world: Map, clearance: float, prune: bool) -> str:
    """Return the cache key of a roadmap.

    Parameters
    ----------
    world : Map
        The map; only its polygons count (the projection does not change the roadmap).
    clearance : float
        c [m].
    prune : bool
        The roadmap's pruning switch.

    Returns
    -------
    str
        Hex SHA-256 digest.
    """
    h = hashlib.sha256(f"{FORMAT}|{float(clearance)!r}|{bool(prune)}".encode())
    polys = np.array([world.boundary, *world.obstacles], dtype=object)
    for blob in shapely.to_wkb(polys, byte_order=1):
        h.update(len(blob).to_bytes(8, "little"))
        h.update(blob)
    return h.hexdigest()


def _disk_dir() -> Path:
    from autovoyage.codegen.build import cache_dir  # the one cache location of the package

    return cache_dir() / "roadmaps"


def _save(path: Path, roadmap: Roadmap, free: FreeSpace) -> None:
    # a cache that cannot be written (read-only, full, a file in the way) only costs the next
    # query a rebuild: the roadmap is an optimisation (the generated libraries, which need
    # the cache, say so in one line)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz.tmp")
    except OSError:
        return
    os.close(fd)
    try:
        with open(tmp, "wb") as fh:
            np.savez(
                fh, nodes=roadmap.nodes, edges=roadmap.edges, all_edges=roadmap.all_edges,
                vertices=free.vertices, before=free.before, after=free.after,
                land_grid=free.land_grid, grid_origin=free.grid_origin,
                grid_cell=np.array(free.grid_cell),
            )  # fmt: skip
        os.replace(tmp, path)
    except OSError:
        Path(tmp).unlink(missing_ok=True)


def _load(path: Path) -> tuple[Roadmap, FreeSpace] | None:
    try:
        with np.load(path) as z:
            roadmap = Roadmap(z["nodes"], z["edges"], z["all_edges"])
            free = FreeSpace(z["vertices"], z["before"], z["after"], z["land_grid"],
                             z["grid_origin"], float(z["grid_cell"]))  # fmt: skip
    except (OSError, KeyError, ValueError):
        return None  # unreadable or from another format: rebuilt and written again
    return roadmap, free


def cached_roadmap(
    world: Map, clearance: float, prune: bool, build, *, disk: bool = True  # noqa: ANN001
) -> tuple[Roadmap, FreeSpace, str]:
    """Return the roadmap and free space of ``world``, building them only on a miss.

    Parameters
    ----------
    world : Map
        The map.
    clearance : float
        c [m].
    prune : bool
        The roadmap's pruning switch.
    build : callable
        ``build() -> (Roadmap, FreeSpace)``, called on a miss.
    disk : bool, optional
        Also look on disk, and write there after a build (default); False: memory only.

    Returns
    -------
    roadmap : Roadmap
        From memory, disk or ``build``.
    free : FreeSpace
        Likewise.
    source : str
        ``"memory"``, ``"disk"`` or ``"built"``.
    """
    key = roadmap_key(world, clearance, prune)
    if key in _MEMORY:
        _MEMORY.move_to_end(key)
        return (*_MEMORY[key], "memory")
    path = _disk_dir() / f"{key}.npz" if disk else None
    entry = _load(path) if path is not None and path.exists() else None
    source = "disk"
    if entry is None:
        entry, source = build(), "built"
        if path is not None:
            _save(path, *entry)
    _MEMORY[key] = entry
    while len(_MEMORY) > MEMORY_ENTRIES:
        _MEMORY.popitem(last=False)
    return (*entry, source)
