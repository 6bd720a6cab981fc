"""Voronoi roadmap of the free space (thesis ch. 5.1.1).

Generators are the obstacle and boundary outlines densified to a spacing (vertices alone let
the ridges of large obstacles cut through them). Ridges that leave the boundary, or come closer
to an obstacle than the clearance, are removed; what remains runs down the middle of every
passage wide enough for the vessel.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely

from autovoyage.errors import InputError
from autovoyage.planning.global_.clearance import ClearanceChecker
from autovoyage.planning.global_.maps import Map
from autovoyage.types import FloatArray

__all__ = ["MAX_GENERATORS", "Roadmap", "build_roadmap", "check_size", "default_spacing",
           "generator_bound"]

#: The most Voronoi generators a roadmap is built from. The 10,000-polygon chart of
#: ``benchmarks/bench_chart.py`` has 110,000 (its roadmap: seconds); a million takes minutes
#: and gigabytes, so a map beyond is refused before the work starts.
MAX_GENERATORS = 1_000_000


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

    @cached_property
    def neighbours(self) -> list[list[tuple[int, float]]]:
        """:meth:`adjacency`, built once per roadmap (shared by every planner of a cached
        roadmap: 0.05-0.15 s on a coastline); read it, do not modify it."""
        return self.adjacency()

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


def _rings(world: Map) -> np.ndarray:
    rings = [world.boundary.exterior, *world.boundary.interiors]  # holes: islands
    rings += [p.exterior for p in world.obstacles]
    rings += [hole for p in world.obstacles for hole in p.interiors]
    return np.array(rings, dtype=object)


def generator_bound(world: Map, spacing: float) -> int:
    """An upper bound of the generators :func:`build_roadmap` makes at ``spacing``, cheap to
    get: every outline vertex, and a point per ``spacing`` of outline length.

    Parameters
    ----------
    world : Map
        The map.
    spacing : float
        Largest distance between generators along the outlines [m].

    Returns
    -------
    int
        At least the number of generators.
    """
    rings = _rings(world)
    return int(np.sum(shapely.get_num_coordinates(rings))
               + np.sum(np.ceil(shapely.length(rings) / spacing)))  # fmt: skip


def default_spacing(world: Map, clearance: float) -> float:
    """The generators' spacing along the outlines: the clearance, within 0.1-2 % of the map.

    Parameters
    ----------
    world : Map
        The map; its size is the larger side of the boundary's bounding box.
    clearance : float
        c [m].

    Returns
    -------
    float
        The spacing [m].
    """
    minx, miny, maxx, maxy = world.boundary.bounds
    size = max(maxx - minx, maxy - miny)
    return min(max(clearance, 1e-3 * size), 0.02 * size)


def check_size(world: Map, spacing: float) -> None:
    """Refuse a map whose roadmap would have more than :data:`MAX_GENERATORS` generators.

    Parameters
    ----------
    world : Map
        The map.
    spacing : float
        Largest distance between generators along the outlines [m].

    Raises
    ------
    InputError
        Naming the map's vertices and generators, before any work.
    """
    bound = generator_bound(world, spacing)
    if bound > MAX_GENERATORS:
        vertices = int(np.sum(shapely.get_num_coordinates(_rings(world))))
        raise InputError(
            f"the map is too detailed for a roadmap: its outlines ({vertices:,} vertices) make "
            f"up to {bound:,} Voronoi generators at a spacing of {spacing:g} m, more than "
            f"{MAX_GENERATORS:,} (minutes of work): simplify the outlines, or plan with a "
            f"larger clearance (the spacing follows it)"
        )  # fmt: skip


def _generators(world: Map, spacing: float) -> FloatArray:
    dense = shapely.segmentize(_rings(world), spacing)
    pts = np.vstack([shapely.get_coordinates(r)[:-1] for r in dense])
    return np.unique(np.round(pts, 9), axis=0)


def _voronoi(gens: FloatArray) -> tuple[FloatArray, np.ndarray, np.ndarray]:
    """The finite Voronoi diagram of ``gens`` as the dual of their Delaunay triangulation.

    Voronoi vertices are the triangles' circumcentres, and a finite ridge joins the centres
    of two triangles that share an edge: the diagram of scipy's ``Voronoi`` (both are qhull)
    without its ridge tables, 2.5-4 times faster on 10^5 generators. Co-circular generators
    (a densified square's) give two triangles with one centre: a ridge of zero length.

    Returns
    -------
    vertices : ndarray, shape (T, 2)
        One per triangle [m]; inf for a flat one.
    ridges : ndarray of int, shape (E, 2)
        Vertex index pairs, each finite ridge once.
    sites : ndarray of int, shape (E,)
        One of the two generators each ridge is equidistant from (the shared edge's).
    """
    from scipy.spatial import Delaunay, QhullError  # here: a cached roadmap never needs it

    try:
        tri = Delaunay(gens)
    except QhullError:  # fewer than 3 distinct generators, or all on one line
        n = len(np.unique(np.round(gens, 12), axis=0))
        raise InputError(f"the map gives {n} distinct roadmap generator point(s), all on one "
                         "line or too few for a Voronoi roadmap: is it smaller than the cells "
                         "of its outline (a boundary of nearly zero size)?") from None  # fmt: skip
    a, b, c = (gens[tri.simplices[:, k]] for k in range(3))
    # circumcentre relative to a, u = b - a, v = c - a, d = 2 (u x v)
    u, v = b - a, c - a
    d = 2.0 * (u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    uu, vv = np.sum(u * u, axis=1), np.sum(v * v, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        cx = (v[:, 1] * uu - u[:, 1] * vv) / d
        cy = (u[:, 0] * vv - v[:, 0] * uu) / d
    centres = a + np.stack([cx, cy], axis=1)
    centres[~np.isfinite(centres).all(axis=1)] = np.inf
    t = np.repeat(np.arange(len(tri.simplices)), 3)
    nb = tri.neighbors.ravel()
    keep = nb > t  # each shared edge once; -1: a hull edge, whose ridge is unbounded
    j = np.tile(np.arange(3), len(tri.simplices))  # neighbour j lies opposite vertex j
    sites = tri.simplices[t[keep], (j[keep] + 1) % 3]
    return centres, np.stack([t[keep], nb[keep]], axis=1), sites


def _point_segment_distance(p: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distances [m] from points ``p[k]`` to segments ``a[k] -> b[k]``, shape (K,)."""
    ab, ap = b - a, p - a
    den = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    t = np.clip(np.sum(ap * ab, axis=1) / den, 0.0, 1.0)
    return np.linalg.norm(ap - t[:, None] * ab, axis=1)


def build_roadmap(
    world: Map, clearance: float, *, spacing: float | None = None, prune: bool = True,
    checker: ClearanceChecker | None = None,
) -> Roadmap:  # fmt: skip
    """Build the Voronoi roadmap of ``world`` for a vessel that needs ``clearance``.

    Parameters
    ----------
    world : Map
        Boundary and obstacles, whose outlines generate the diagram.
    clearance : float
        Distance [m] the vessel needs from obstacles and the boundary.
    spacing : float, optional
        Largest distance between generators along the outlines [m]; default: the clearance,
        within 0.1 % and 2 % of the map's size (:func:`default_spacing`).
    prune : bool, optional
        Remove ridges that violate the clearance (True), or only those that leave the
        boundary or cross an obstacle (False, the thesis' roadmap, which then relies on the
        clearance check and re-search).
    checker : ClearanceChecker, optional
        The map's checker at the pruning clearance (``clearance``, or 0 without pruning),
        when the caller has one; else one is built.

    Returns
    -------
    Roadmap
        The vertices and ridges kept, re-indexed, with every finite ridge for plots.

    Raises
    ------
    InputError
        A map too detailed to build a roadmap of (:func:`check_size`), or one so small or
        flat that its generators span no triangle.
    """
    spacing = default_spacing(world, clearance) if spacing is None else spacing
    check_size(world, spacing)
    gens = _generators(world, spacing)
    verts, ridges, sites = _voronoi(gens)
    segments = verts[ridges]
    c_prune = clearance if prune else 0.0
    if checker is None or checker.world is not world or checker.clearance != c_prune:
        checker = ClearanceChecker(world, c_prune)
    ok = np.isfinite(segments).all(axis=(1, 2))  # a flat triangle's centre is at infinity
    exact = ok.copy()
    if c_prune > 0:
        # Most ridges are decided by their distance m to their own generators, without the
        # outlines: every point of a ridge has those two as its nearest generators, and the
        # generators lie on the outlines at most `spacing` s apart, so a ridge's distance
        # to the outlines lies in [sqrt(m^2 - s^2 / 4), m]. Below c it violates the
        # clearance; above it, it keeps it where its start lies in the water.
        m = np.full(len(ridges), np.inf)
        m[ok] = _point_segment_distance(gens[sites[ok]], segments[ok, 0], segments[ok, 1])
        low = np.sqrt(np.maximum(m**2 - 0.25 * spacing**2, 0.0))
        ok &= ~(m < c_prune * (1 - 1e-6))  # margin for the generators' rounding to 1e-9 m
        far = ok & (low > c_prune * (1 + 1e-6))
        exact = ok & ~far
        if np.any(far):
            ok[far] = checker.points_in_water(segments[far, 0])
    ok[exact] = checker.legs_ok(segments[exact, 0], segments[exact, 1])
    kept = ridges[ok]
    used, inverse = np.unique(kept.ravel(), return_inverse=True)
    return Roadmap(verts[used], inverse.reshape(-1, 2), segments)
