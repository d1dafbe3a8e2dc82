"""2MPSO's compiled kernels: decode and evaluate a whole swarm in one call, with a memo of route lengths.

A route's length depends only on its start and its set of requests, so the
kernels memoize it per slice under a Zobrist hash (:func:`_zobrist_keys`,
:func:`_route_cache`); the memo changes no result.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.typed import Dict

from ...core.constants import SLACK
from .._kernels import cheapest_insertion, insert_at, path_length, two_opt
from ._nearest import TILE, make_tiles, nearest_centres, nearest_with_room, tile_scratch
from ._sort import argsort_desc, sort_scratch

#: routes of up to this many nodes are built on a local copy of their distances
LOCAL = 64


@njit(cache=True)
def _or_opt(D, tour, first, last):
    """Move segments of 1-3 stops of ``tour[first..last]`` elsewhere in it (first improvement).

    Like :func:`hyperdvrp.algorithms._kernels.two_opt`, ``tour[first-1]`` and
    ``tour[last+1]`` stay fixed.  Returns whether any move was made.
    """
    moved = False
    improved = True
    while improved:
        improved = False
        for seg in range(1, 4):
            i = first
            while i + seg - 1 <= last:
                j = i + seg - 1
                a = tour[i - 1]
                b = tour[i]
                c = tour[j]
                e = tour[j + 1]
                gain = D[a, b] + D[c, e] - D[a, e]
                best = 1e-7
                bp = -1
                brev = False
                for p in range(first, last + 2):
                    if p >= i and p <= j + 1:
                        continue
                    u = tour[p - 1]
                    w = tour[p]
                    fwd = gain - (D[u, b] + D[c, w] - D[u, w])
                    rev = gain - (D[u, c] + D[b, w] - D[u, w])
                    if fwd > best:
                        best = fwd
                        bp = p
                        brev = False
                    if rev > best:
                        best = rev
                        bp = p
                        brev = True
                if bp >= 0:
                    buf = tour[i : j + 1].copy()
                    if brev:
                        buf = buf[::-1].copy()
                    if bp < i:
                        for q in range(j, bp + seg - 1, -1):
                            tour[q] = tour[q - seg]
                        for q in range(seg):
                            tour[bp + q] = buf[q]
                    else:
                        for q in range(i, bp - seg):
                            tour[q] = tour[q + seg]
                        for q in range(seg):
                            tour[bp - seg + q] = buf[q]
                    improved = True
                    moved = True
                else:
                    i += 1
    return moved


@njit(cache=True)
def _route(M, nodes, s, oropt, tour):
    """Cheapest insertion of ``nodes[2..s-1]`` in order between ``nodes[0]`` and ``nodes[1]``, then 2-OPT and Or-opt.

    The route goes into ``tour[0..s-1]``; returns its length under ``M``.
    """
    tour[0] = nodes[0]
    tour[1] = nodes[1]
    size = 2
    for q in range(2, s):
        pos, _ = cheapest_insertion(M, tour, size, 1, nodes[q])
        size = insert_at(tour, size, pos, nodes[q])
    if s > 3:
        two_opt(M, tour, 1, s - 2)
        while oropt and _or_opt(M, tour, 1, s - 2):
            if two_opt(M, tour, 1, s - 2) <= 0.0:
                break
    return path_length(M, tour, s)


@njit(cache=True)
def _build_route(D, tour, s, oropt, L, nodes, ltour):
    """Route ``tour[0..s-1] = [start, 0, members in insertion order]`` in place (:func:`_route`); return its length.

    A route that fits in ``L`` is built on local indices from a copy of its
    ``s × s`` distances: the same numbers in the same order (so the same
    route), read from a few cache lines instead of all over ``D``.
    """
    if s <= L.shape[0]:
        for i in range(s):
            row = D[tour[i]]
            for q in range(s):
                L[i, q] = row[tour[q]]
            nodes[i] = i
        length = _route(L, nodes, s, oropt, ltour)
        for i in range(s):
            ltour[i] = tour[ltour[i]]
    else:
        for i in range(s):
            nodes[i] = tour[i]
        length = _route(D, nodes, s, oropt, ltour)
    for i in range(s):
        tour[i] = ltour[i]
    return length


@njit(cache=True)
def _decode(
    X,
    f,
    ok,
    D,
    xy,
    req,
    order,
    start,
    ready,
    load0,
    demand,
    service,
    Q,
    T,
    k,
    pen_q,
    pen_t,
    roomy,
    oropt,
    zobrist,
    cache,
    assign,
    regret,
    room,
    busy,
    keys,
    lengths,
    tours,
    sizes,
    tiles,
    work,
    local,
    nodes,
    ltour,
    skey,
    sorder,
    sspare,
    scount,
):
    """Decode the particles (rows) of ``X`` into routes; set their fitness ``f`` and feasibility ``ok``.

    Kept whole, with the loop over the particles inside (a call per particle cost as much as the division
    of a small day: numba passes and counts every array argument): it is the compiled inner loop of every
    evaluation, and its scratch arrays and the memo
    serve all its phases (assignment, insertion, 2-OPT, Or-opt); compiled helpers would pass them all.

    ``x`` holds ``m*k`` centres as ``(x0, y0, x1, y1, ...)``; centre ``c``
    belongs to slot ``c // k``.  Each request goes to the vehicle of its
    nearest centre; with ``roomy`` the requests are taken in decreasing order
    of regret (how much farther the nearest centre of another vehicle is) and
    one that does not fit goes to the nearest centre with room (the nearest
    overall if none has).  ``regret`` is a work array.  Slot ``j``'s
    tour starts at ``start[j]`` (where it is free at ``ready[j]`` with load
    ``load0[j]``) and ends at the depot; requests are inserted in the order
    ``order``, then 2-OPT and Or-opt improve it.

    A route's length depends only on its start node and its set of requests,
    so it is memoized in ``cache`` under a Zobrist hash of the two
    (``zobrist[node, 0]`` for members, ``zobrist[node, 1]`` for the start):
    particles that share a route skip its construction.  The tours of
    memoized routes are left unbuilt (``sizes[j] == 0``); pass an empty cache
    to get all of them.
    """
    for p in range(X.shape[0]):
        x = X[p]
        n = req.shape[0]
        m = start.shape[0]
        for j in range(m):
            room[j] = Q - load0[j]
            busy[j] = 0.0
            keys[j] = zobrist[start[j], 1]
        nearest_centres(x, k, m, xy, req, tiles, work, assign, regret)
        overflow = False
        for a in range(n):
            room[assign[a]] -= demand[req[a]]
            overflow = overflow or room[assign[a]] < -SLACK
        if roomy and overflow:
            # some vehicle is over capacity: redo the division by regret (if none is, it gives the same)
            for j in range(m):
                room[j] = Q - load0[j]
            for o in argsort_desc(regret, skey, sorder, sspare, scount):
                r = req[o]
                j = assign[o]
                if room[j] < demand[r] - SLACK:
                    v = nearest_with_room(x, k, m, xy[r, 0], xy[r, 1], work[0][o], tiles, work, room, demand[r] - SLACK)
                    if v >= 0:
                        j = v
                    assign[o] = j
                room[j] -= demand[r]
        for a in range(n):
            j = assign[a]
            busy[j] += service[req[a]]
            keys[j] ^= zobrist[req[a], 0]
        for j in range(m):
            lengths[j] = cache.get(keys[j], -1.0)
            tours[j, 0] = start[j]
            tours[j, 1] = 0
            sizes[j] = 2 if lengths[j] < 0.0 else 0
        for o in range(n):
            a = order[o]
            j = assign[a]
            if sizes[j] > 0:
                tours[j, sizes[j]] = req[a]
                sizes[j] += 1
        total = 0.0
        feasible = True
        for j in range(m):
            s = sizes[j]
            if s > 0:
                lengths[j] = _build_route(D, tours[j], s, oropt, local, nodes, ltour)
                cache[keys[j]] = lengths[j]
            total += lengths[j]
            if room[j] < -SLACK:
                total -= pen_q * room[j]
                feasible = False
            back = ready[j] + lengths[j] + busy[j]
            if back > T + SLACK:
                total += pen_t * (back - T)
                feasible = False
        f[p] = total
        ok[p] = feasible


@njit(cache=True)
def _evaluate_centres(
    X, D, xy, req, order, start, ready, load0, demand, service, Q, T, k, pen_q, pen_t, roomy, oropt, zobrist, cache
):
    """Phase 1 fitness of every particle (row) of ``X``, and which of them are feasible."""
    S = X.shape[0]
    m = start.shape[0]
    n = req.shape[0]
    assign = np.empty(n, dtype=np.int64)
    regret = np.empty(n)
    room = np.empty(m)
    busy = np.empty(m)
    keys = np.empty(m, dtype=np.int64)
    lengths = np.empty(m)
    tours = np.empty((m, n + 2), dtype=np.int64)
    sizes = np.empty(m, dtype=np.int64)
    tiles = make_tiles(xy, req, TILE)
    work = tile_scratch(tiles, m)
    local, nodes, ltour = route_scratch(n)
    skey, sorder, sspare, scount = sort_scratch(n)
    f = np.empty(S)
    ok = np.empty(S, dtype=np.bool_)
    _decode(
        X,
        f,
        ok,
        D,
        xy,
        req,
        order,
        start,
        ready,
        load0,
        demand,
        service,
        Q,
        T,
        k,
        pen_q,
        pen_t,
        roomy,
        oropt,
        zobrist,
        cache,
        assign,
        regret,
        room,
        busy,
        keys,
        lengths,
        tours,
        sizes,
        tiles,
        work,
        local,
        nodes,
        ltour,
        skey,
        sorder,
        sspare,
        scount,
    )
    return f, ok


@njit(cache=True)
def _evaluate_ranks(R, D, nodes, start, ready, busy, T, pen_t):
    """Phase 2 fitness of every rank vector (row) of ``R``: the length of the route it sorts to."""
    S, n = R.shape
    f = np.empty(S)
    for p in range(S):
        idx = np.argsort(R[p])
        prev = start
        length = 0.0
        for q in range(n):
            r = nodes[idx[q]]
            length += D[prev, r]
            prev = r
        length += D[prev, 0]
        back = ready + length + busy
        f[p] = length + (pen_t * (back - T) if back > T else 0.0)
    return f


@njit(cache=True)
def route_scratch(n):
    """The work arrays of :func:`_build_route` for ``n`` requests: a small local matrix, node and tour buffers."""
    return np.empty((LOCAL, LOCAL)), np.empty(n + 2, dtype=np.int64), np.empty(n + 2, dtype=np.int64)


def _zobrist_keys(n: int) -> np.ndarray:
    """``(n, 2)`` fixed hash keys; a known index's key does not depend on ``n``.

    Drawn in blocks from fixed seeds (not from the run's generator, so they do
    not shift its random stream).
    """
    blocks = [
        np.random.default_rng((0x2D9505, b)).integers(
            np.iinfo(np.int64).min, np.iinfo(np.int64).max, size=(256, 2), dtype=np.int64
        )
        for b in range(-(-n // 256))
    ]
    return np.concatenate(blocks)[:n]


def _route_cache() -> Dict:
    """An empty memo of route lengths: Zobrist hash of (start, requests) -> length."""
    return Dict.empty(key_type=types.int64, value_type=types.float64)


# ----------------------------------------------------------------------------------------------
# plan <-> centres
