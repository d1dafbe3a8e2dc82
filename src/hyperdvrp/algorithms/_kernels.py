"""Compiled route kernels (numba, cached): the hot loops every algorithm shares.

Conventions: ``D`` is the node distance matrix (node 0 the depot).  A *tour*
is an int64 node array ``[start, ..., 0]`` whose first element is where the
vehicle is now (the depot, or its last committed stop) and whose last is the
depot it returns to.  Kernels that change a tour only touch the positions
``first..last`` and leave the committed prefix alone.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "path_length",
    "two_opt",
    "cheapest_insertion",
    "insert_at",
]


@njit(cache=True)
def path_length(D: np.ndarray, tour: np.ndarray, n: int) -> float:
    """Length of the path through ``tour[0..n-1]`` in order."""
    s = 0.0
    for k in range(n - 1):
        s += D[tour[k], tour[k + 1]]
    return s


@njit(cache=True)
def two_opt(D: np.ndarray, tour: np.ndarray, first: int, last: int) -> float:
    """Improve ``tour[first..last]`` in place by 2-OPT moves; return the length saved.

    ``tour[first-1]`` and ``tour[last+1]`` stay where they are, so a committed
    prefix and the final depot are never moved.  Best-improvement passes are
    repeated until no reversal shortens the path; distances are symmetric, so
    a reversal changes only the two boundary edges.
    """
    saved = 0.0
    if first < 1 or last - first < 1:
        return 0.0
    improved = True
    while improved:
        improved = False
        best = -1e-10
        bi = -1
        bj = -1
        for i in range(first, last):
            a = tour[i - 1]
            b = tour[i]
            dab = D[a, b]
            for j in range(i + 1, last + 1):
                c = tour[j]
                e = tour[j + 1]
                delta = D[a, c] + D[b, e] - dab - D[c, e]
                if delta < best:
                    best = delta
                    bi = i
                    bj = j
        if bi >= 0:
            i = bi
            j = bj
            while i < j:
                t = tour[i]
                tour[i] = tour[j]
                tour[j] = t
                i += 1
                j -= 1
            saved -= best
            improved = True
    return saved


@njit(cache=True)
def cheapest_insertion(D: np.ndarray, tour: np.ndarray, n: int, first: int, node: int) -> tuple[int, float]:
    """Cheapest position to insert ``node`` into ``tour[0..n-1]``.

    Returns ``(pos, delta)``: inserting before index ``pos`` (``first <= pos <= n-1``)
    lengthens the path by ``delta``.  Positions before ``first`` are committed.
    """
    best = np.inf
    bpos = first
    for pos in range(first, n):
        a = tour[pos - 1]
        b = tour[pos]
        delta = D[a, node] + D[node, b] - D[a, b]
        if delta < best:
            best = delta
            bpos = pos
    return bpos, best


@njit(cache=True)
def insert_at(tour: np.ndarray, n: int, pos: int, node: int) -> int:
    """Insert ``node`` before index ``pos`` of ``tour[0..n-1]`` (in place); return the new length."""
    for k in range(n, pos, -1):
        tour[k] = tour[k - 1]
    tour[pos] = node
    return n + 1
