"""Compiled kernels of MEMSO: the decoder with its route cache, and one swarm step.

Decoding in two passes
----------------------
The first pass builds every slot's route from its own requests only (cheapest
insertion in the vector's order, a route too long as inserted judged again
after 2-OPT, then 2-OPT), setting aside the requests it cannot take (the
*orphans*).  So a route depends on nothing but the slot and the sequence of its
requests, and a route built once in a slice is reused by every later particle
that gives that slot the same sequence: the *route cache*, keyed by two 64-bit
hashes of (slot, sequence).  In a swarm that has converged a step changes a few
routes of a particle, so most routes are found in the cache and a decoding
costs little more than reading its vector.  The second pass inserts the
orphans, then the requests new in the slice (slot ``-1``), in the vector's
order, each at its cheapest feasible position among all routes (overflow
routes opened from the depot included), a new overflow route when none can
take it; the routes it touched are improved by 2-OPT again.

The cache is ``keys (T, 2) uint64``, ``meta (T, 4) float64`` (size, length,
load, return time; size 0 marks an empty entry) and ``paths (T, W) int64``;
``T`` is a power of two, the entry of a key is its first hash modulo ``T``, a
new route overwrites what was there.  A route longer than ``W`` nodes, or one
with orphans, is not stored.  ``T = 0`` decodes without a cache.
"""

from __future__ import annotations

import numpy as np
from numba import njit, uint64

from ..core.constants import SLACK
from ._kernels import cheapest_insertion, insert_at, path_length, two_opt

__all__ = ["empty_cache", "decode_routes", "step"]

_P1 = uint64(0x9E3779B97F4A7C15)
_P2 = uint64(0xC2B2AE3D27D4EB4F)


def empty_cache(entries: int, width: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A route cache of ``entries`` (a power of two, or 0 for none) routes of at most ``width`` nodes."""
    return (
        np.zeros((entries, 2), dtype=np.uint64),
        np.zeros((entries, 4)),
        np.zeros((entries, width), dtype=np.int64),
    )


@njit(cache=True)
def _mix(h: np.uint64) -> np.uint64:
    """The finalizer of splitmix64: every input bit moves every output bit."""
    h = (h ^ (h >> uint64(30))) * uint64(0xBF58476D1CE4E5B9)
    h = (h ^ (h >> uint64(27))) * uint64(0x94D049BB133111EB)
    return h ^ (h >> uint64(31))


@njit(cache=True)
def _build(
    D: np.ndarray,
    demand: np.ndarray,
    service: np.ndarray,
    capacity: float,
    day: float,
    s: int,
    busy0: float,
    load0: float,
    seq: np.ndarray,
    tour: np.ndarray,
    backup: np.ndarray,
    orphans: np.ndarray,
    no: int,
) -> tuple[int, float, float, int]:
    """First pass for one slot: route ``tour`` from ``s`` through the requests ``seq`` it can take.

    ``seq`` holds vector indices into ``orphans``' numbering; the requests are
    ``seq``'s second row.  Returns the tour size, load, return time and the new
    count of orphans (appended to ``orphans`` from ``no``).
    """
    tour[0] = s
    tour[1] = 0
    size = 2
    load = load0
    busy = busy0
    for t in range(seq.shape[1]):
        r = seq[1, t]
        d = demand[r]
        sv = service[r]
        if load + d <= capacity + SLACK:
            pos, delta = cheapest_insertion(D, tour, size, 1, r)
            if busy + delta + sv <= day + SLACK:
                size = insert_at(tour, size, pos, r)
                load += d
                busy += delta + sv
                continue
            if size > 2:
                # too long as inserted: judge the route after 2-OPT, as it will end up
                backup[:size] = tour[:size]
                n0 = size
                size = insert_at(tour, size, pos, r)
                saved = two_opt(D, tour, 1, size - 2)
                if busy + delta - saved + sv <= day + SLACK:
                    load += d
                    busy += delta - saved + sv
                    continue
                tour[:n0] = backup[:n0]
                size = n0
        orphans[no] = seq[0, t]
        no += 1
    if size > 3:
        busy -= two_opt(D, tour, 1, size - 2)
    return size, load, busy, no


@njit(cache=True)
def decode_routes(
    D: np.ndarray,
    demand: np.ndarray,
    service: np.ndarray,
    capacity: float,
    day: float,
    now: float,
    req: np.ndarray,
    start_node: np.ndarray,
    start_time: np.ndarray,
    start_load: np.ndarray,
    x: np.ndarray,
    tours: np.ndarray,
    sizes: np.ndarray,
    granular: np.ndarray,
    keys: np.ndarray,
    meta: np.ndarray,
    paths: np.ndarray,
) -> float:
    """Decode particle ``x`` into ``tours``/``sizes`` and return the length of its plan.

    Arguments and results as :func:`hyperdvrp.algorithms._memso.decode` (whose
    docstring tells the rules), with the route cache ``keys, meta, paths``
    (see the module docstring).  Only the routes that the second pass needs,
    or that are not in the cache, are written into ``tours``: a route taken
    from the cache stays there unless an orphan or a new request needs it.
    ``sizes`` is right for every route.
    """
    m = start_node.shape[0]
    n = req.shape[0]
    T = keys.shape[0]
    W = paths.shape[1]
    # counting sort of the vector indices by slot, in the vector's order
    count = np.zeros(m + 1, dtype=np.int64)
    for i in range(n):
        if x[i] >= 0:
            count[x[i] + 1] += 1
    for j in range(m):
        count[j + 1] += count[j]
    seq = np.empty((2, n), dtype=np.int64)
    fill = count[:m].copy()
    fresh = np.empty(n, dtype=np.int64)
    nf = 0
    for i in range(n):
        v = x[i]
        if v >= 0:
            seq[0, fill[v]] = i
            seq[1, fill[v]] = req[i]
            fill[v] += 1
        else:
            fresh[nf] = i
            nf += 1
    load = np.empty(m + n)
    busy = np.empty(m + n)
    length = np.empty(m + n)
    where = np.full(m, -1, dtype=np.int64)  # cache entry a route was found in, -1: it is in tours
    orphans = np.empty(n, dtype=np.int64)
    no = 0
    backup = np.empty(n + 2, dtype=np.int64)
    for j in range(m):
        a = count[j]
        b = count[j + 1]
        s = start_node[j]
        size = b - a + 2
        e = np.int64(-1)
        h1 = uint64(0)
        h2 = uint64(0)
        if T > 0 and size <= W:
            h1 = uint64(j) + _P1
            h2 = uint64(j) ^ _P2
            for t in range(a, b):
                r = uint64(seq[1, t] + 1)
                h1 = h1 * _P1 + r
                h2 = (h2 ^ r) * _P2
            h1 = _mix(h1)
            h2 = _mix(h2 + uint64(b - a))
            e = np.int64(h1 & uint64(T - 1))
            if keys[e, 0] == h1 and keys[e, 1] == h2 and meta[e, 0] > 0:
                where[j] = e
                sizes[j] = np.int64(meta[e, 0])
                length[j] = meta[e, 1]
                load[j] = meta[e, 2]
                busy[j] = meta[e, 3]
                continue
        before = no
        sizes[j], load[j], busy[j], no = _build(
            D,
            demand,
            service,
            capacity,
            day,
            s,
            start_time[j] + D[s, 0],
            start_load[j],
            seq[:, a:b],
            tours[j],
            backup,
            orphans,
            no,
        )
        length[j] = path_length(D, tours[j], sizes[j])
        if e >= 0 and no == before:
            keys[e, 0] = h1
            keys[e, 1] = h2
            meta[e, 0] = sizes[j]
            meta[e, 1] = length[j]
            meta[e, 2] = load[j]
            meta[e, 3] = busy[j]
            paths[e, : sizes[j]] = tours[j, : sizes[j]]
    over = m
    if no + nf > 0:
        K = granular.shape[1]
        placed = x.copy()  # the route of each request; -1 for one not placed yet
        for t in range(no):
            placed[orphans[t]] = -1
        orphans[:no].sort()
        empty = np.empty(m, dtype=np.int64)
        ne = 0
        for j in range(m):
            if sizes[j] == 2:
                empty[ne] = j
                ne += 1
        cand = np.empty(m + n, dtype=np.int64)
        seen = np.zeros(m + n, dtype=np.int64)
        touched = np.zeros(m + n, dtype=np.bool_)
        for t in range(no + nf):
            i = orphans[t] if t < no else fresh[t - no]
            r = req[i]
            d = demand[r]
            sv = service[r]
            # the routes to try: every route for a new request (or without neighbour lists), else
            # the routes of its nearest requests, the empty slots and the overflow routes
            nc = 0
            if t >= no or K == 0:
                for j in range(over):
                    cand[nc] = j
                    nc += 1
            else:
                for g in range(K):
                    j = placed[granular[i, g]]
                    if j >= 0 and seen[j] != t + 1:
                        seen[j] = t + 1
                        cand[nc] = j
                        nc += 1
                for q in range(ne):
                    j = empty[q]
                    if seen[j] != t + 1:
                        seen[j] = t + 1
                        cand[nc] = j
                        nc += 1
                for j in range(m, over):
                    if seen[j] != t + 1:
                        cand[nc] = j
                        nc += 1
            took = -1
            bpos = 1
            bdelta = np.inf
            for c in range(nc):
                j = cand[c]
                if load[j] + d > capacity + SLACK:
                    continue
                if j < m and where[j] >= 0:
                    tours[j, : sizes[j]] = paths[where[j], : sizes[j]]
                    where[j] = -1
                pos, delta = cheapest_insertion(D, tours[j], sizes[j], 1, r)
                if delta < bdelta or (delta == bdelta and j < took):
                    if busy[j] + delta + sv <= day + SLACK:
                        took, bpos, bdelta = j, pos, delta
            if took < 0:
                took = over
                over += 1
                tours[took, 0] = 0
                tours[took, 1] = 0
                sizes[took] = 2
                load[took] = 0.0
                busy[took] = now
                bdelta = 2.0 * D[0, r]
            if took < m:
                x[i] = took
            placed[i] = took
            sizes[took] = insert_at(tours[took], sizes[took], bpos, r)
            load[took] += d
            busy[took] += bdelta + sv
            touched[took] = True
        for j in range(over):
            if touched[j]:
                if sizes[j] > 3:
                    busy[j] -= two_opt(D, tours[j], 1, sizes[j] - 2)
                length[j] = path_length(D, tours[j], sizes[j])
    for j in range(over, m + n):
        tours[j, 0] = 0
        tours[j, 1] = 0
        sizes[j] = 2
    total = 0.0
    for j in range(over):
        if sizes[j] > 2 or (j < m and start_node[j] != 0):
            total += length[j]
    return total


@njit(cache=True)
def step(
    x: np.ndarray,
    v: np.ndarray,
    best_x: np.ndarray,
    best_f: np.ndarray,
    neighbours: np.ndarray,
    inertia: float,
    c1: float,
    c2: float,
    vmax: float,
    near: np.ndarray,
    turbulence: float,
    rng: np.random.Generator,
    m: int,
    local: np.ndarray,
) -> None:
    """Move every particle one discrete PSO step, then relocate requests by turbulence (in place).

    The velocity of :class:`hyperdvrp.algorithms._pso.Swarm` in ``Z_m``,
    ``v <- rint(clip(w*v + u1*c1*(x_best_i - x) + u2*c2*(x_best_N - x)))`` with
    ``x_best_N`` the best personal best among the particle's neighbours, and
    ``x <- (x + v) mod m`` when that lands on the slot of one of the two bests.
    A slot is a label, so any other landing is an arbitrary vehicle, which with
    a hundred slots scatters requests over the city: such a move gives the
    request instead the slot of one of its ``local`` requests (a random
    relocation, as the published move is, but to a route nearby; see
    ``docs/algorithms/memso.md``).
    ``u1, u2`` are drawn only where the velocity can be nonzero (a dimension
    at rest, equal to both bests, stays).  Turbulence:
    ``turbulence`` expected relocations per particle, each giving a random
    request the slot of one of its ``near`` requests.
    """
    p, n = x.shape
    rounds = int(np.ceil(turbulence))
    for k in range(p):
        nb = k
        for q in range(p):
            if neighbours[k, q] and best_f[q] < best_f[nb]:
                nb = q
        for i in range(n):
            xi = x[k, i]
            d1 = best_x[k, i] - xi
            d2 = best_x[nb, i] - xi
            w = inertia * v[k, i]
            if d1 == 0 and d2 == 0 and w == 0.0:
                v[k, i] = 0.0
                continue
            a1 = rng.random() * c1 * d1
            a2 = rng.random() * c2 * d2
            u = np.rint(min(max(w + a1 + a2, -vmax), vmax))
            v[k, i] = u
            if u != 0.0:
                t = (xi + np.int64(u)) % m
                if t == best_x[k, i] or t == best_x[nb, i]:
                    x[k, i] = t
                else:
                    x[k, i] = x[k, local[i, rng.integers(0, local.shape[1])]]
        for t in range(rounds):
            if rng.random() < turbulence - t:
                q = int(rng.integers(0, n))
                x[k, q] = x[k, near[q, rng.integers(0, near.shape[1])]]
