"""A* search on a roadmap (thesis ch. 5.1.2, Algorithm 1): Euclidean heuristic, binary heap."""

from __future__ import annotations

import heapq

import numpy as np

from autovoyage.types import FloatArray

__all__ = ["astar", "lazy_theta_star"]


def astar(
    nodes: FloatArray, adjacency: list[list[tuple[int, float]]], start: int, goal: int,
    banned: set[tuple[int, int]] | None = None,
) -> list[int] | None:  # fmt: skip
    """Return the shortest node path from ``start`` to ``goal``, or None when it is unreachable.

    Parameters
    ----------
    nodes : ndarray, shape (N, 2)
        Node positions [m]; h(n) = |n - goal| (eq. 5.4) is admissible and consistent.
    adjacency : list of lists of (neighbour, length)
        ``adjacency[n]``: the nodes joined to n by an edge, each with its length [m].
    start, goal : int
        Node indices of the two ends.
    banned : set of (a, b), optional
        Edges not to use, either direction (the clearance re-search).

    Returns
    -------
    list of int or None
        Node indices from ``start`` to ``goal``, both included; None when no path exists.
    """
    banned = banned or set()
    goal_xy = nodes[goal]
    h = np.linalg.norm(nodes - goal_xy, axis=1)
    g = {start: 0.0}
    parent = {start: -1}
    heap = [(h[start], 0.0, start)]
    closed = set()
    while heap:
        _, g_n, n = heapq.heappop(heap)
        if n in closed:
            continue
        if n == goal:
            path = [n]
            while parent[path[-1]] != -1:
                path.append(parent[path[-1]])
            return path[::-1]
        closed.add(n)
        for m, w in adjacency[n]:
            if m in closed or (n, m) in banned or (m, n) in banned:
                continue
            g_m = g_n + w
            if g_m < g.get(m, np.inf):
                g[m] = g_m
                parent[m] = n
                heapq.heappush(heap, (g_m + h[m], g_m, m))  # eq. 5.3: f = g + h
    return None


def lazy_theta_star(
    nodes: FloatArray, adjacency: list[list[tuple[int, float]]], start: int, goal: int,
    line_of_sight,  # noqa: ANN001 - callable (i, j) -> bool
) -> list[int] | None:  # fmt: skip
    """Any-angle variant of A* (Lazy Theta*, Nash et al. 2010) on the same graph and heap.

    A node's parent may be any earlier node it sees with clearance, not just a neighbour,
    so path costs are straight-line lengths: the search then prefers the passage whose taut
    route is shortest, where plain A* prefers the shortest zigzag along roadmap edges. One
    line-of-sight check per expanded node.

    Parameters
    ----------
    nodes : ndarray, shape (N, 2)
        Node positions [m], as for :func:`astar`.
    adjacency : list of lists of (neighbour, length)
        The graph's edges: the nodes each node expands to, and the fallback parents where
        a lazy parent turns out to be hidden.
    start, goal : int
        The two ends' node indices.
    line_of_sight : callable
        ``line_of_sight(i, j)`` is True when the straight leg from node i to node j is
        allowed (keeps the clearance).

    Returns
    -------
    list of int or None
        Node indices from ``start`` to ``goal``: consecutive nodes see each other or, where
        a parent was hidden, share an edge. None when the goal is unreachable.
    """
    h = np.linalg.norm(nodes - nodes[goal], axis=1)

    def dist(a: int, b: int) -> float:
        return float(np.hypot(*(nodes[a] - nodes[b])))

    g = {start: 0.0}
    parent = {start: start}
    heap = [(h[start], start)]
    closed: set[int] = set()
    while heap:
        _, s = heapq.heappop(heap)
        if s in closed:
            continue
        if parent[s] != s and not line_of_sight(parent[s], s):
            # the optimistic parent is hidden: take the best closed neighbour instead
            best, best_g = None, np.inf
            for m, w in adjacency[s]:
                if m in closed and g[m] + w < best_g:
                    best, best_g = m, g[m] + w
            parent[s], g[s] = best, best_g
        if s == goal:
            path = [s]
            while parent[path[-1]] != path[-1]:
                path.append(parent[path[-1]])
            return path[::-1]
        closed.add(s)
        for m, _w in adjacency[s]:
            if m in closed:
                continue
            p = parent[s]
            g_m = g[p] + dist(p, m)
            if g_m < g.get(m, np.inf):
                g[m] = g_m
                parent[m] = p
                heapq.heappush(heap, (g_m + h[m], m))
    return None
