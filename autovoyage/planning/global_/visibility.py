"""Visibility refinement: the shortest route among the clearance-inflated land corners.

The free space F is the boundary shrunk by r and less every land polygon grown by r, with
corners drawn as octagon arcs (``quad_segs=2``) and r = c / cos(pi / 8), grown further where
GEOS's arcs cut closer (r is raised until every offset ring is measured at least c from its
land): every edge of F is at least c from the land, so every leg inside F keeps the clearance
exactly (F lies inside the true clearance-c free space). The shortest path in a polygonal domain
bends only at reflex vertices of F (Lee and Preparata 1984), so an A* over the visibility
graph of those vertices, built lazily, finds the shortest route inside F.

Two cuts keep a query short and lose nothing:

* the ellipse: a vertex v lies on a route no longer than L only if
  ``|p0 - v| + |v - pt| <= L``; with L the roadmap's route, every vertex outside is dropped;
* tangency: a shortest path bends at v only where both ring neighbours of v lie on one side
  of the incoming leg, so other legs are not even checked.

What it costs against the circles of the exact clearance: an octagon's side is
tan(pi/8) / (pi/8) = 1.055 times its arc, so the route is longer than the clearance-optimal
one by at most 5.5 % of c per radian it turns around land (0.2 % on a 700 m route that turns
3 rad at c = 10 m).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from autovoyage.geometry import union_all
from autovoyage.planning.global_.maps import Map
from autovoyage.types import FloatArray

__all__ = ["FINE_QUAD_SEGS", "FreeSpace", "build_free_space", "free_parts", "shortest_visible_path"]

QUAD_SEGS = 2  # octagon corners: 8 vertices per full turn
GROWTH = 1.0 / np.cos(np.pi / (4 * QUAD_SEGS)) * (1 + 1e-9)  # r / c: chords reach c exactly
# The search's last resort where F closes a passage between 2c and 2r wide: corners of 128
# vertices per turn, r = 1.0003 c (built only when the roadmap and F both find nothing)
FINE_QUAD_SEGS = 32
MAX_CANDIDATES = 4000  # vertices one query may search; the nearest to the route are kept
TURN_MIN = 1e-6  # rad: vertices that turn less are straight, not corners
GRID_CELLS = 1000  # cells of the land grid along the map's longer side, at most
COARSE_SAMPLES = 16  # points per leg of the land grid's first look


@dataclass(frozen=True)
class FreeSpace:
    """Reflex vertices of the clearance-c free space F, and a grid of its land.

    Parameters
    ----------
    vertices : ndarray, shape (V, 2)
        Reflex vertices of F (where F's interior angle exceeds pi) [m, NED].
    before, after : ndarray, shape (V, 2)
        Each vertex's ring neighbours (the tangency test).
    land_grid : ndarray of bool, shape (nx, ny)
        Cells of a grid over the map that lie wholly on land: a leg with a point in one
        crosses land, so it is refused before the exact test (most long legs of a
        visibility graph are, and are refused for a few array look-ups).
    grid_origin : ndarray, shape (2,)
        Corner (min north, min east) of cell (0, 0) [m].
    grid_cell : float
        Side of a cell [m].
    """

    vertices: FloatArray
    before: FloatArray
    after: FloatArray
    land_grid: np.ndarray
    grid_origin: FloatArray
    grid_cell: float

    def blocked(self, starts: FloatArray, ends: FloatArray) -> np.ndarray:
        """Return which legs certainly cross land, from the land grid alone.

        Parameters
        ----------
        starts, ends : array_like, shape (K, 2)
            Leg ends [m, NED].

        Returns
        -------
        ndarray of bool, shape (K,)
            True where a point of the leg, sampled at half a cell, lies in a land cell;
            False says nothing (the exact test decides).
        """
        a, b = np.atleast_2d(starts), np.atleast_2d(ends)
        out = self._blocked(a, b, COARSE_SAMPLES)  # most blocked legs show in a few samples
        rest = np.flatnonzero(~out)
        if rest.size:
            n = np.max(np.linalg.norm(b[rest] - a[rest], axis=1), initial=0.0)
            out[rest] = self._blocked(a[rest], b[rest], int(np.ceil(n / (0.5 * self.grid_cell))))
        return out

    def _blocked(self, a: FloatArray, b: FloatArray, n: int) -> np.ndarray:
        t = np.linspace(0.0, 1.0, max(n, 1) + 1)
        pts = a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]
        ij = np.floor((pts - self.grid_origin) / self.grid_cell).astype(np.int64)
        nx, ny = self.land_grid.shape
        np.clip(ij[..., 0], 0, nx - 1, out=ij[..., 0])  # outside the grid: edge cells, and
        np.clip(ij[..., 1], 0, ny - 1, out=ij[..., 1])  # legs stay inside the boundary
        return self.land_grid[ij[..., 0], ij[..., 1]].any(axis=1)


def _reflex(ring: shapely.LinearRing, region_left: bool) -> tuple[FloatArray, ...]:
    xy = np.asarray(ring.coords)[:-1]
    prev, nxt = np.roll(xy, 1, axis=0), np.roll(xy, -1, axis=0)
    u, v = xy - prev, nxt - xy
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    norm = np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1)
    turn = cross / np.maximum(norm, 1e-300)
    # the region on the left of the ring: a right turn (cross < 0) is a reflex vertex of it
    mask = turn < -TURN_MIN if region_left else turn > TURN_MIN
    return xy[mask], prev[mask], nxt[mask]


def build_free_space(world: Map, clearance: float, *, quad_segs: int = QUAD_SEGS) -> FreeSpace:
    """Build F for ``world`` and clearance c (see the module docstring).

    Parameters
    ----------
    world : Map
        Boundary (holes included) and obstacles.
    clearance : float
        c [m], >= 0.
    quad_segs : int, optional
        Segments per quarter turn of F's corners: r = c / cos(pi / (4 quad_segs)), so F
        closes passages narrower than 2 r (2.16 c at the default 2, 2.0006 c at
        :data:`FINE_QUAD_SEGS`), for 4 quad_segs reflex vertices per turn.

    Returns
    -------
    FreeSpace
        F's reflex vertices with their ring neighbours, and the land grid.
    """
    land = np.array(world.land(), dtype=object)
    outer = Polygon(world.boundary.exterior)
    water, grown = outer, land
    r = clearance / np.cos(np.pi / (4 * quad_segs)) * (1 + 1e-9)  # chords reach c exactly
    for _ in range(3):
        if r <= 0:
            break
        water = shapely.buffer(outer, -r, quad_segs=quad_segs)
        grown = shapely.buffer(land, r, quad_segs=quad_segs)
        # GEOS may take fillet steps wider than pi / (2 quad_segs) (up to ~56 deg measured):
        # measure how close each offset ring comes and grow r until it is at least c
        near = [shapely.distance(land, shapely.get_exterior_ring(grown))] if len(land) else []
        if not water.is_empty:
            near.append(np.atleast_1d(shapely.distance(outer.exterior, shapely.boundary(water))))
        closest = float(np.min(np.concatenate(near))) if near else np.inf
        if closest >= clearance * (1 + 1e-12):
            break
        r *= clearance / closest * (1 + 1e-9)
    # F's reflex vertices without F itself (a union of 10^4 polygons costs seconds): the
    # convex corners of each grown polygon (F on their right), and the reflex corners of the
    # shrunk water (F on its left), less those inside another grown polygon or outside the
    # water. Corners where two grown polygons cross are concave for F: no shortest path
    # bends there, so none is lost.
    verts, before, after, owner = [], [], [], []
    for k, poly in enumerate(getattr(grown, "tolist", lambda: list(grown))()):
        if r <= 0 or poly.is_empty:
            continue
        for part in getattr(poly, "geoms", [poly]):
            part = shapely.geometry.polygon.orient(part, 1.0)
            for ring in (part.exterior, *part.interiors):
                v, bf, af = _reflex(ring, region_left=False)
                verts.append(v), before.append(bf), after.append(af)
                owner.append(np.full(len(v), k))
    for part in getattr(water, "geoms", [water]):
        if part.is_empty:
            continue
        part = shapely.geometry.polygon.orient(part, 1.0)
        for ring in (part.exterior, *part.interiors):
            v, bf, af = _reflex(ring, region_left=True)
            verts.append(v), before.append(bf), after.append(af)
            owner.append(np.full(len(v), -1))
    cat = (lambda arrs: np.vstack(arrs) if arrs else np.zeros((0, 2)))  # noqa: E731
    V, B, A = cat(verts), cat(before), cat(after)
    own = np.concatenate(owner) if owner else np.zeros(0, dtype=int)
    keep = shapely.covers(water, shapely.points(V)) if len(V) else np.zeros(0, dtype=bool)
    if len(V) and r > 0 and len(grown):
        hits = shapely.STRtree(grown).query(shapely.points(V), predicate="within")
        inside = hits[0][hits[1] != own[hits[0]]]
        keep[inside] = False
    grid, origin, cell = _land_grid(world, clearance)
    return FreeSpace(V[keep], B[keep], A[keep], grid, origin, cell)


def free_parts(world: Map, clearance: float, *, quad_segs: int = FINE_QUAD_SEGS) -> list:
    """Return the connected parts of F (grown as :func:`build_free_space` grows it) as polygons.

    F's union costs seconds on 10^4 polygons, so it is built only to answer whether two
    points share a part before a search that would otherwise visit a whole part of F.

    Parameters
    ----------
    world : Map
        Boundary (holes included) and obstacles.
    clearance : float
        c [m], > 0.
    quad_segs : int, optional
        Segments per quarter turn of the corners.

    Returns
    -------
    list of shapely.Polygon
        The parts [m, NED]; empty where F is.
    """
    r = clearance / np.cos(np.pi / (4 * quad_segs)) * (1 + 1e-9)
    water = shapely.buffer(Polygon(world.boundary.exterior), -r, quad_segs=quad_segs)
    land = world.land()
    if land:
        grown = shapely.buffer(np.array(land, dtype=object), r, quad_segs=quad_segs)
        water = water.difference(union_all(grown))
    return [g for g in getattr(water, "geoms", [water]) if not g.is_empty]


def _land_grid(world: Map, clearance: float) -> tuple[np.ndarray, FloatArray, float]:
    minx, miny, maxx, maxy = world.boundary.bounds
    size = max(maxx - minx, maxy - miny, 1e-9)
    cell = max(clearance, size / GRID_CELLS)
    nx, ny = int(np.ceil((maxx - minx) / cell)) + 1, int(np.ceil((maxy - miny) / cell)) + 1
    origin = np.array([minx, miny])
    land = world.land()
    if not land:
        return np.zeros((nx, ny), dtype=bool), origin, cell
    # a cell lies wholly on land when its centre lies in the land shrunk by half its
    # diagonal; each polygon is tested only on the cells of its own box (no union)
    grid = np.zeros((nx, ny), dtype=bool)
    core = shapely.buffer(np.array(land, dtype=object), -cell * 0.7072)
    for poly in core[~shapely.is_empty(core)]:
        x0, y0, x1, y1 = poly.bounds
        i0, j0 = max(int((x0 - minx) // cell), 0), max(int((y0 - miny) // cell), 0)
        i1, j1 = min(int((x1 - minx) // cell) + 1, nx), min(int((y1 - miny) // cell) + 1, ny)
        if i1 <= i0 or j1 <= j0:
            continue
        X, Y = np.meshgrid(minx + (np.arange(i0, i1) + 0.5) * cell,
                           miny + (np.arange(j0, j1) + 0.5) * cell, indexing="ij")  # fmt: skip
        grid[i0:i1, j0:j1] |= shapely.contains_xy(poly, X, Y)
    return grid, origin, cell


def shortest_visible_path(
    free: FreeSpace, p0: FloatArray, pt: FloatArray, *, bound: float, exact,  # noqa: ANN001
    near: FloatArray | None = None,
) -> FloatArray | None:  # fmt: skip
    """Shortest path from p0 to pt inside F bending only at F's reflex vertices (A*).

    Parameters
    ----------
    free : FreeSpace
        F and its vertices.
    p0, pt : array_like, shape (2,)
        Start and goal [m, NED], each keeping the clearance (they may lie between F's
        octagons and the clearance circles).
    bound : float
        Length [m] of a known route: vertices outside the ellipse ``|p0-v|+|v-pt| < bound``
        are dropped, and a route is returned only when shorter.
    exact : callable
        ``exact(starts, ends) -> bool array``, the exact clearance test of each leg
        (:meth:`ClearanceChecker.legs_ok`). Every leg inside F passes it; it also passes
        legs between F's octagons and the clearance circles, as those from p0 and to pt.
    near : array_like, shape (n, 2), optional
        The known route: when more than :data:`MAX_CANDIDATES` vertices remain, those
        nearest to it are kept.

    Returns
    -------
    ndarray, shape (k, 2) or None
        The waypoints from p0 to pt, or None when no route in F is shorter than ``bound``.
    """
    p0, pt = np.asarray(p0, float), np.asarray(pt, float)
    V = free.vertices
    if len(V):
        h_all = np.linalg.norm(V - pt, axis=1)
        keep = np.linalg.norm(V - p0, axis=1) + h_all < bound
        idx = np.flatnonzero(keep)
        if len(idx) > MAX_CANDIDATES and near is not None:
            line = shapely.LineString(np.asarray(near, float))
            d = shapely.distance(shapely.points(V[idx]), line)
            idx = idx[np.argsort(d)[:MAX_CANDIDATES]]
    else:
        idx = np.zeros(0, dtype=int)
    nodes = np.vstack([V[idx], p0, pt])
    before = np.vstack([free.before[idx], p0, pt])
    after = np.vstack([free.after[idx], p0, pt])
    n = len(nodes)
    start, goal = n - 2, n - 1
    h = np.linalg.norm(nodes - pt, axis=1)
    g = np.full(n, np.inf)
    g[start] = 0.0
    parent = np.full(n, -1)
    closed = np.zeros(n, dtype=bool)
    heap = [(h[start], start)]
    best = bound
    while heap:
        f, u = heapq.heappop(heap)
        if f >= best or u == goal:
            break  # h is consistent: nothing left on the heap can beat the goal's g
        if closed[u]:
            continue
        closed[u] = True
        pu = nodes[u]
        d = np.linalg.norm(nodes - pu, axis=1)
        cand = (~closed) & (g[u] + d < g) & (g[u] + d + h < best)
        cand[u] = False
        ids = np.flatnonzero(cand)
        if ids.size == 0:
            continue
        # tangency at v (the goal needs none): both ring neighbours on one side of u -> v
        w = nodes[ids] - pu
        s1 = w[:, 0] * (before[ids, 1] - pu[1]) - w[:, 1] * (before[ids, 0] - pu[0])
        s2 = w[:, 0] * (after[ids, 1] - pu[1]) - w[:, 1] * (after[ids, 0] - pu[0])
        tangent = (s1 * s2 >= 0) | (ids == goal)
        ids = ids[tangent]
        if ids.size == 0:
            continue
        starts = np.repeat(pu[None], len(ids), axis=0)
        ok = ~free.blocked(starts, nodes[ids])
        if np.any(ok):
            ok[ok] = exact(starts[ok], nodes[ids[ok]])
        ids = ids[ok]
        for v in ids.tolist():
            gv = g[u] + d[v]
            if gv < g[v]:
                g[v] = gv
                parent[v] = u
                if v == goal:
                    best = min(best, gv)
                heapq.heappush(heap, (gv + h[v], v))
    if not np.isfinite(g[goal]) or g[goal] >= bound:
        return None
    path = [goal]
    while path[-1] != start:
        path.append(int(parent[path[-1]]))
    return nodes[path[::-1]]
