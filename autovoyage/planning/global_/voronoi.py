"""Voronoi roadmap of the free space (thesis ch. 5.1.1).

Generators are the obstacle and boundary outlines densified to a spacing (vertices alone let
the ridges of large obstacles cut through them). Ridges that leave the boundary, or come closer
to an obstacle than the clearance, are removed; what remains runs down the middle of every
passage wide enough for the vessel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy.spatial import Voronoi

from autovoyage.planning.global_.clearance import ClearanceChecker
from autovoyage.planning.global_.maps import Map
from autovoyage.types import FloatArray

__all__ = ["Roadmap", "build_roadmap"]


@dataclass(frozen=True)
class Roadmap:
    """Graph of the free space.

    Parameters
    ----------
    nodes : ndarray, shape (N, 2)
        Voronoi vertices kept [m, NED].
    edges : ndarray of int, shape (E, 2)
        Node index pairs of the ridges kept.
    all_edges : ndarray, shape (E_all, 2, 2)
        Every finite ridge before pruning, as coordinates (for plots).
    """

    nodes: FloatArray
    edges: np.ndarray
    all_edges: FloatArray

    def adjacency(self) -> list[list[tuple[int, float]]]:
        """Return the neighbour lists with Euclidean edge lengths.

        Returns
        -------
        list of lists of (int, float)
            Entry a lists (b, length [m]) for every edge a - b; each edge appears at both ends.
        """
        adj: list[list[tuple[int, float]]] = [[] for _ in range(len(self.nodes))]
        lengths = np.linalg.norm(
            self.nodes[self.edges[:, 0]] - self.nodes[self.edges[:, 1]], axis=1
        )
        for (a, b), w in zip(self.edges.tolist(), lengths.tolist(), strict=True):
            adj[a].append((b, w))
            adj[b].append((a, w))
        return adj


def _generators(world: Map, spacing: float) -> FloatArray:
    rings = [world.boundary.exterior, *world.boundary.interiors]  # holes: islands
    rings += [p.exterior for p in world.obstacles]
    rings += [hole for p in world.obstacles for hole in p.interiors]
    dense = shapely.segmentize(np.array(rings, dtype=object), spacing)
    pts = np.vstack([shapely.get_coordinates(r)[:-1] for r in dense])
    return np.unique(np.round(pts, 9), axis=0)


def build_roadmap(
    world: Map, clearance: float, *, spacing: float | None = None, prune: bool = True
) -> Roadmap:
    """Build the Voronoi roadmap of ``world`` for a vessel that needs ``clearance``.

    Parameters
    ----------
    world : Map
        Boundary and obstacles, whose outlines generate the diagram.
    clearance : float
        Distance [m] the vessel needs from obstacles and the boundary.
    spacing : float, optional
        Largest distance between generators along the outlines [m]; default: the clearance,
        at most 2 % of the map's size.
    prune : bool, optional
        Remove ridges that violate the clearance (True), or only those that leave the
        boundary or cross an obstacle (False, the thesis' roadmap, which then relies on the
        clearance check and re-search).

    Returns
    -------
    Roadmap
        The vertices and ridges kept, re-indexed, with every finite ridge for plots.
    """
    minx, miny, maxx, maxy = world.boundary.bounds
    size = max(maxx - minx, maxy - miny)
    if spacing is None:
        spacing = min(max(clearance, 1e-3 * size), 0.02 * size)
    gens = _generators(world, spacing)
    vor = Voronoi(gens)
    ridges = np.array([r for r in vor.ridge_vertices if -1 not in r], dtype=int).reshape(-1, 2)
    verts = vor.vertices
    segments = verts[ridges]
    checker = ClearanceChecker(world, clearance if prune else 0.0)
    ok = checker.legs_ok(segments[:, 0], segments[:, 1])
    kept = ridges[ok]
    used, inverse = np.unique(kept.ravel(), return_inverse=True)
    return Roadmap(verts[used], inverse.reshape(-1, 2), segments)
