"""Granular local search of a whole plan: relocate, swap and 2-opt* between routes, relocate and 2-OPT within.

2MPSO's nearest-centre division cannot represent every division of the
requests (a cell of centres is convex-ish, a good route need not be), and
its routes are improved only inside themselves.  This search takes a plan
and moves requests between routes where a request's *granular neighbours*
(its ``G`` nearest pending requests) are: for a request ``u`` and each
neighbour ``v`` it evaluates, exactly and in ``O(1)`` each,

- relocating ``u`` just after or just before ``v`` (in ``v``'s route or its own),
- swapping ``u`` and ``v`` (two routes),
- the two 2-opt* moves that exchange the routes' tails so that ``u`` and
  ``v`` become consecutive (two routes),
- the 2-OPT reversal that makes them consecutive (one route),

and applies the best improving one that keeps the routes it touches within
the capacity and the day.  Every move evaluated counts as one evaluation of
the budget (the length of a neighbouring plan, computed by its delta).

A plan is ``tours[j, 0..sizes[j]-1]``: the route's start node (the vehicle's
last committed stop, or the depot), its pending requests, then the depot
(node 0); route ``j`` leaves its start at ``ready[j]`` with load
``load0[j]``.  Distances are symmetric (2-OPT reverses segments).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ...core.constants import SLACK

#: smallest improvement applied (as Or-opt's)
_EPS = 1e-7
#: moves evaluated per (request, neighbour) pair at most
MOVES_PER_PAIR = 5

# move kinds
_AFTER = 0
_BEFORE = 1
_SWAP = 2
_TAIL_UV = 3  # 2-opt*: cut after u and before v, so that u -> v
_TAIL_VU = 4  # 2-opt*: cut before u and after v, so that v -> u
_REVERSE = 5  # 2-OPT inside a route, so that u and v are consecutive


@njit(cache=True)
def granular_neighbours(D, req, G):
    """For each request position ``a``, the ``G`` nearest other requests of ``req`` (nodes, nearest first)."""
    n = req.shape[0]
    g = min(G, max(n - 1, 0))
    out = np.empty((n, g), dtype=np.int64)
    dist = np.empty(g)
    for a in range(n):
        u = req[a]
        row = D[u]
        cnt = 0
        for b in range(n):
            if b == a:
                continue
            d = row[req[b]]
            if cnt < g:
                q = cnt
                cnt += 1
            elif d < dist[g - 1]:
                q = g - 1
            else:
                continue
            while q > 0 and dist[q - 1] > d:
                dist[q] = dist[q - 1]
                out[a, q] = out[a, q - 1]
                q -= 1
            dist[q] = d
            out[a, q] = req[b]
    return out


@njit(cache=True)
def _refresh(D, tours, sizes, j, demand, service, load0, pref_len, pref_load, pref_busy, route_of, pos_of):
    """Recompute route ``j``'s prefix sums and its members' positions."""
    pref_len[j, 0] = 0.0
    pref_load[j, 0] = load0[j]
    pref_busy[j, 0] = 0.0
    s = sizes[j]
    for i in range(1, s):
        node = tours[j, i]
        pref_len[j, i] = pref_len[j, i - 1] + D[tours[j, i - 1], node]
        if i < s - 1:
            pref_load[j, i] = pref_load[j, i - 1] + demand[node]
            pref_busy[j, i] = pref_busy[j, i - 1] + service[node]
            route_of[node] = j
            pos_of[node] = i
        else:
            pref_load[j, i] = pref_load[j, i - 1]
            pref_busy[j, i] = pref_busy[j, i - 1]


@njit(cache=True)
def plan_arrays(D, tours, sizes, demand, service, load0, n_nodes):
    """The prefix sums and positions :func:`best_move` reads, for the plan ``tours``."""
    m, cap = tours.shape
    pref_len = np.zeros((m, cap))
    pref_load = np.zeros((m, cap))
    pref_busy = np.zeros((m, cap))
    route_of = np.full(n_nodes, -1, dtype=np.int64)
    pos_of = np.full(n_nodes, -1, dtype=np.int64)
    for j in range(m):
        _refresh(D, tours, sizes, j, demand, service, load0, pref_len, pref_load, pref_busy, route_of, pos_of)
    return pref_len, pref_load, pref_busy, route_of, pos_of


@njit(cache=True)
def _fits(ready, length, load, busy, Q, T):
    return load <= Q + SLACK and ready + length + busy <= T + SLACK


@njit(cache=True)
def best_move(D, tours, sizes, ready, demand, service, Q, T, u, neigh, arrays):
    """The best improving move of request ``u`` with its neighbours ``neigh``.

    Returns ``(delta, kind, v, evaluated)``: the change of the plan's length
    (``0`` and kind ``-1`` if no feasible move improves by more than
    ``_EPS``), the move, its neighbour, and how many moves were evaluated.
    """
    pref_len, pref_load, pref_busy, route_of, pos_of = arrays
    a = route_of[u]
    i = pos_of[u]
    sa = sizes[a]
    pu = tours[a, i - 1]
    su = tours[a, i + 1]
    La = pref_len[a, sa - 1]
    loada = pref_load[a, sa - 1]
    busya = pref_busy[a, sa - 1]
    rem = D[pu, u] + D[u, su] - D[pu, su]
    best = -_EPS
    kind = -1
    bv = -1
    evaluated = 0
    for q in range(neigh.shape[0]):
        v = neigh[q]
        b = route_of[v]
        if b < 0:
            continue
        j = pos_of[v]
        pv = tours[b, j - 1]
        sv = tours[b, j + 1]
        if b != a:
            sb = sizes[b]
            Lb = pref_len[b, sb - 1]
            loadb = pref_load[b, sb - 1]
            busyb = pref_busy[b, sb - 1]
            a_ok = _fits(ready[a], La - rem, loada - demand[u], busya - service[u], Q, T)
            b_load = loadb + demand[u]
            # relocate u after v, before v
            ins = D[v, u] + D[u, sv] - D[v, sv]
            evaluated += 1
            if ins - rem < best and a_ok and _fits(ready[b], Lb + ins, b_load, busyb + service[u], Q, T):
                best = ins - rem
                kind = _AFTER
                bv = v
            ins = D[pv, u] + D[u, v] - D[pv, v]
            evaluated += 1
            if ins - rem < best and a_ok and _fits(ready[b], Lb + ins, b_load, busyb + service[u], Q, T):
                best = ins - rem
                kind = _BEFORE
                bv = v
            # swap u and v
            da = D[pu, v] + D[v, su] - D[pu, u] - D[u, su]
            db = D[pv, u] + D[u, sv] - D[pv, v] - D[v, sv]
            evaluated += 1
            if (
                da + db < best
                and _fits(ready[a], La + da, loada - demand[u] + demand[v], busya - service[u] + service[v], Q, T)
                and _fits(ready[b], Lb + db, loadb - demand[v] + demand[u], busyb - service[v] + service[u], Q, T)
            ):
                best = da + db
                kind = _SWAP
                bv = v
            # 2-opt*: A[..i] + B[j..], B[..j-1] + A[i+1..]  (u -> v, pv -> su)
            newa = pref_len[a, i] + D[u, v] + (Lb - pref_len[b, j])
            newb = pref_len[b, j - 1] + D[pv, su] + (La - pref_len[a, i + 1])
            evaluated += 1
            delta = newa + newb - La - Lb
            if (
                delta < best
                and _fits(
                    ready[a],
                    newa,
                    pref_load[a, i] + loadb - pref_load[b, j - 1],
                    pref_busy[a, i] + busyb - pref_busy[b, j - 1],
                    Q,
                    T,
                )
                and _fits(
                    ready[b],
                    newb,
                    pref_load[b, j - 1] + loada - pref_load[a, i],
                    pref_busy[b, j - 1] + busya - pref_busy[a, i],
                    Q,
                    T,
                )
            ):
                best = delta
                kind = _TAIL_UV
                bv = v
            # 2-opt*: A[..i-1] + B[j+1..], B[..j] + A[i..]  (pu -> sv, v -> u)
            newa = pref_len[a, i - 1] + D[pu, sv] + (Lb - pref_len[b, j + 1])
            newb = pref_len[b, j] + D[v, u] + (La - pref_len[a, i])
            evaluated += 1
            delta = newa + newb - La - Lb
            if (
                delta < best
                and _fits(
                    ready[a],
                    newa,
                    pref_load[a, i - 1] + loadb - pref_load[b, j],
                    pref_busy[a, i - 1] + busyb - pref_busy[b, j],
                    Q,
                    T,
                )
                and _fits(
                    ready[b],
                    newb,
                    pref_load[b, j] + loada - pref_load[a, i - 1],
                    pref_busy[b, j] + busya - pref_busy[a, i - 1],
                    Q,
                    T,
                )
            ):
                best = delta
                kind = _TAIL_VU
                bv = v
        else:
            # relocate u after v (v not u's predecessor), before v (v not u's successor)
            if v != pu:
                delta = D[v, u] + D[u, sv] - D[v, sv] - rem
                evaluated += 1
                if delta < best and ready[a] + La + delta + busya <= T + SLACK:
                    best = delta
                    kind = _AFTER
                    bv = v
            if v != su:
                delta = D[pv, u] + D[u, v] - D[pv, v] - rem
                evaluated += 1
                if delta < best and ready[a] + La + delta + busya <= T + SLACK:
                    best = delta
                    kind = _BEFORE
                    bv = v
            # 2-OPT: reverse the stops between them so that they are consecutive
            if j > i + 1:
                delta = D[u, v] + D[su, sv] - D[u, su] - D[v, sv]
            elif i > j + 1:
                delta = D[v, u] + D[sv, su] - D[v, sv] - D[u, su]
            else:
                continue
            evaluated += 1
            if delta < best and ready[a] + La + delta + busya <= T + SLACK:
                best = delta
                kind = _REVERSE
                bv = v
    if kind < 0:
        return 0.0, -1, -1, evaluated
    return best, kind, bv, evaluated


@njit(cache=True)
def _remove(tours, sizes, j, i):
    s = sizes[j]
    for q in range(i, s - 1):
        tours[j, q] = tours[j, q + 1]
    sizes[j] = s - 1


@njit(cache=True)
def _insert(tours, sizes, j, i, node):
    s = sizes[j]
    for q in range(s, i, -1):
        tours[j, q] = tours[j, q - 1]
    tours[j, i] = node
    sizes[j] = s + 1


@njit(cache=True)
def _exchange_tails(tours, sizes, a, i, b, j, buf):
    """``A[..i] + B[j+1..]`` and ``B[..j] + A[i+1..]``."""
    sa = sizes[a]
    sb = sizes[b]
    na = sa - i - 1
    for q in range(na):
        buf[q] = tours[a, i + 1 + q]
    nb = sb - j - 1
    for q in range(nb):
        tours[a, i + 1 + q] = tours[b, j + 1 + q]
    for q in range(na):
        tours[b, j + 1 + q] = buf[q]
    sizes[a] = i + 1 + nb
    sizes[b] = j + 1 + na


@njit(cache=True)
def apply_move(D, tours, sizes, demand, service, load0, u, kind, v, arrays, buf):
    """Apply a move of :func:`best_move` and refresh the routes it touched."""
    pref_len, pref_load, pref_busy, route_of, pos_of = arrays
    a = route_of[u]
    i = pos_of[u]
    b = route_of[v]
    j = pos_of[v]
    if kind == _AFTER or kind == _BEFORE:
        _remove(tours, sizes, a, i)
        if a == b and j > i:
            j -= 1
        _insert(tours, sizes, b, j + 1 if kind == _AFTER else j, u)
    elif kind == _SWAP:
        tours[a, i] = v
        tours[b, j] = u
    elif kind == _TAIL_UV:
        _exchange_tails(tours, sizes, a, i, b, j - 1, buf)
    elif kind == _TAIL_VU:
        _exchange_tails(tours, sizes, a, i - 1, b, j, buf)
    else:
        lo = min(i, j) + 1
        hi = max(i, j)
        while lo < hi:
            t = tours[a, lo]
            tours[a, lo] = tours[a, hi]
            tours[a, hi] = t
            lo += 1
            hi -= 1
    _refresh(D, tours, sizes, a, demand, service, load0, pref_len, pref_load, pref_busy, route_of, pos_of)
    if b != a:
        _refresh(D, tours, sizes, b, demand, service, load0, pref_len, pref_load, pref_busy, route_of, pos_of)


@njit(cache=True)
def _descend(D, tours, sizes, ready, load0, demand, service, Q, T, req, neigh, budget, arrays, stamp, seen, buf, first):
    """Apply the best move of each request in turn until none improves (or the budget would be overrun).

    The passes go round the requests from position ``first``.  A request
    ``a`` is examined only when its route or a neighbour's route changed
    (``stamp``) after it was last examined (``seen[a]``; ``-1``: never): its
    moves would be evaluated to the same answer otherwise.  Returns
    ``(evaluations, saved, stop)``: ``stop`` is the position of the request
    the budget stopped at, ``-1`` if the search converged; ``seen`` and
    ``stamp`` are left as they end.
    """
    route_of = arrays[3]
    n = req.shape[0]
    clock = 0
    for j in range(stamp.shape[0]):
        clock = max(clock, stamp[j])
    used = 0
    saved = 0.0
    per = MOVES_PER_PAIR * neigh.shape[1]
    improved = True
    while improved:
        improved = False
        for t in range(n):
            a = (first + t) % n
            u = req[a]
            if seen[a] >= 0:
                fresh = stamp[route_of[u]] > seen[a]
                for q in range(neigh.shape[1]):
                    if fresh:
                        break
                    fresh = stamp[route_of[neigh[a, q]]] > seen[a]
                if not fresh:
                    continue
            if used + per > budget:
                return used, saved, a
            ra = route_of[u]
            delta, kind, v, evaluated = best_move(D, tours, sizes, ready, demand, service, Q, T, u, neigh[a], arrays)
            used += evaluated
            seen[a] = clock
            if kind >= 0:
                rb = route_of[v]
                apply_move(D, tours, sizes, demand, service, load0, u, kind, v, arrays, buf)
                clock += 1
                stamp[ra] = clock
                stamp[rb] = clock
                saved -= delta
                improved = True
    return used, saved, -1


@njit(cache=True)
def improve_plan(D, tours, sizes, ready, load0, demand, service, Q, T, req, neigh, dirty, settled, budget, first):
    """Improve the plan in place by granular moves until none improves or the budget is spent.

    The search goes round the requests ``req`` from position ``first``.

    ``settled[a]`` says that request ``a``'s moves were all evaluated, and
    none improved, since its route and its neighbours' routes last changed,
    and ``dirty[j]`` that route ``j`` changed since: a settled request is
    examined only if a route it depends on is dirty or changes.  Never
    evaluates more than ``budget`` moves.  Returns ``(evaluations, saved,
    stop)``, ``stop`` as :func:`_descend`'s, and leaves in ``settled`` which
    requests are settled at the end.
    """
    arrays = plan_arrays(D, tours, sizes, demand, service, load0, D.shape[0])
    route_of = arrays[3]
    buf = np.empty(tours.shape[1], dtype=np.int64)
    m = tours.shape[0]
    n = req.shape[0]
    stamp = np.zeros(m, dtype=np.int64)
    for j in range(m):
        if dirty[j]:
            stamp[j] = 1
    seen = np.empty(n, dtype=np.int64)
    for a in range(n):
        seen[a] = 0 if settled[a] else -1
    used, saved, stop = _descend(
        D, tours, sizes, ready, load0, demand, service, Q, T, req, neigh, budget, arrays, stamp, seen, buf, first
    )
    for a in range(n):
        ok = seen[a] >= 0 and stamp[route_of[req[a]]] <= seen[a]
        for q in range(neigh.shape[1]):
            ok = ok and stamp[route_of[neigh[a, q]]] <= seen[a]
        settled[a] = ok
    return used, saved, stop
