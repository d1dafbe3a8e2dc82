"""The capacitated clustering heuristic 2MPSO seeds its swarm with: k-means-like, with room in each cluster."""

from __future__ import annotations

import numpy as np
from numba import njit

from ...core._interface import KnownDay

__all__ = ["capacitated_clustering"]


@njit(cache=True)
def _capacitated_clustering(xy, req, demand, order, centres, fixed, room, rounds):
    """Labels of a capacity-aware k-means: see :func:`capacitated_clustering`."""
    n = req.shape[0]
    m = centres.shape[0]
    labels = np.zeros(n, dtype=np.int64)
    c = centres.copy()
    for _ in range(rounds):
        left = room.copy()
        for o in range(n):
            a = order[o]
            r = req[a]
            best = np.inf
            bj = -1
            near = np.inf
            nj = 0
            for j in range(m):
                dx = c[j, 0] - xy[r, 0]
                dy = c[j, 1] - xy[r, 1]
                d2 = dx * dx + dy * dy
                if d2 < near:
                    near = d2
                    nj = j
                if d2 < best and left[j] >= demand[r]:
                    best = d2
                    bj = j
            if bj < 0:
                bj = nj
            labels[a] = bj
            left[bj] -= demand[r]
        for j in range(m):
            sx = 0.0
            sy = 0.0
            cnt = 0.0
            if fixed[j] >= 0:
                sx = xy[fixed[j], 0]
                sy = xy[fixed[j], 1]
                cnt = 1.0
            for a in range(n):
                if labels[a] == j:
                    sx += xy[req[a], 0]
                    sy += xy[req[a], 1]
                    cnt += 1.0
            if cnt > 0:
                c[j, 0] = sx / cnt
                c[j, 1] = sy / cnt
    return labels


def capacitated_clustering(
    day: KnownDay, requests: np.ndarray, anchors: np.ndarray, room: np.ndarray, n_new: int, rounds: int = 6
) -> np.ndarray:
    """Divide ``requests`` into ``len(anchors) + n_new`` clusters that respect the capacity.

    Clusters ``j < len(anchors)`` belong to existing vehicles: they start at
    the vehicle's position ``anchors[j]`` (which stays a member) and have
    ``room[j]`` capacity left; the ``n_new`` others are seeded farthest-first
    (far from the depot, the anchors and each other) with a full capacity.
    Each round assigns the requests, largest first (as first-fit decreasing
    does for bin packing), to the nearest centre with room (the nearest
    overall if none has), then moves each centre to its members' mean.  The
    day length is left to the swarm's penalty.  Returns the cluster of each
    request.
    """
    xy = day.coords
    D = day.distances
    req = np.asarray(requests, dtype=np.int64)
    seeds: list[int] = []
    taken = [0, *anchors.tolist()]
    for _ in range(min(n_new, req.size)):
        gap = D[np.ix_(np.asarray(taken, dtype=np.int64), req)].min(axis=0)
        pick = int(req[np.argmax(gap)])
        seeds.append(pick)
        taken.append(pick)
    nodes = np.array([*anchors.tolist(), *seeds], dtype=np.int64)
    centres = np.ascontiguousarray(xy[nodes], dtype=np.float64).reshape(-1, 2)
    fixed = np.concatenate([anchors, -np.ones(len(seeds), dtype=np.int64)]).astype(np.int64)
    cap = np.concatenate([room, np.full(len(seeds), float(day.capacity))]).astype(np.float64)
    order = np.lexsort((-D[0, req], -day.demand[req])).astype(np.int64)
    return _capacitated_clustering(
        np.ascontiguousarray(xy, dtype=np.float64),
        req,
        np.asarray(day.demand, dtype=np.float64),
        order,
        centres,
        fixed,
        cap,
        rounds,
    )


def _chunk_means(points: np.ndarray, k: int) -> np.ndarray:
    """``k`` centres of an ordered set of points: the means of ``k`` consecutive chunks."""
    chunks = np.array_split(points, min(k, len(points)))
    means = np.array([c.mean(axis=0) for c in chunks])
    return means[np.arange(k) % len(means)]


def _angle_order(xy: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """``nodes`` sorted by their angle around their mean (a sweep of the cluster)."""
    p = xy[nodes]
    c = p.mean(axis=0)
    return nodes[np.argsort(np.arctan2(p[:, 1] - c[1], p[:, 0] - c[0]), kind="stable")]


# ----------------------------------------------------------------------------------------------
# the algorithm
