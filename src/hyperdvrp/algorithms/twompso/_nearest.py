"""Nearest-centre division of the requests by tiles: the brute force's answers at a fraction of its cost.

A particle of 2MPSO has ``m·k`` centres, and every request wants the
vehicle of its nearest centre and the distance to the nearest centre of
another vehicle (its regret), which costs ``O(n·m·k)`` by brute force.  The
requests of a slice are fixed, so they are bucketed once into tiles of a
few requests (:func:`make_tiles`).  Per particle, each tile measures all
centres from its middle ``q`` once; a centre that can matter to a member
``p`` of the tile lies within ``d2(q) + 2h`` of ``q`` (``d2`` the distance
to the second nearest vehicle, ``h`` the tile's radius), so each member
only scans those candidates.  Distances are computed by the same expression
as the brute force, candidates are scanned in centre order (ties go to the
lowest centre, as there), and the bounds carry margins for rounding, so the
answers are the same bit for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: relative margin on every bound, far above the rounding of the distances
_REL = 1e-9
#: requests per tile
TILE = 8
#: with this many vehicles or fewer every tile takes them all (the scans would cost more than they save)
_FEW = 24


@njit(cache=True)
def make_tiles(xy, req, per_tile):
    """Bucket the requests ``req`` into square tiles of about ``per_tile`` requests.

    Returns ``(first, items, middle, radius)``: tile ``t`` holds the request
    positions ``items[first[t]:first[t+1]]`` (indices into ``req``), the
    middle of their bounding box and their largest distance from it.
    """
    n = req.shape[0]
    side = max(1, int(np.sqrt(n / per_tile)))
    x0 = np.inf
    y0 = np.inf
    x1 = -np.inf
    y1 = -np.inf
    for a in range(n):
        r = req[a]
        x0 = min(x0, xy[r, 0])
        x1 = max(x1, xy[r, 0])
        y0 = min(y0, xy[r, 1])
        y1 = max(y1, xy[r, 1])
    w = max(x1 - x0, y1 - y0) / side
    if not w > 0.0:
        w = 1.0
    gx = min(side, int((x1 - x0) / w) + 1)
    gy = min(side, int((y1 - y0) / w) + 1)
    nt = gx * gy
    tile = np.empty(n, dtype=np.int64)
    first = np.zeros(nt + 1, dtype=np.int64)
    for a in range(n):
        r = req[a]
        ix = min(int((xy[r, 0] - x0) / w), gx - 1)
        iy = min(int((xy[r, 1] - y0) / w), gy - 1)
        tile[a] = iy * gx + ix
        first[tile[a] + 1] += 1
    for t in range(nt):
        first[t + 1] += first[t]
    fill = first[:-1].copy()
    items = np.empty(n, dtype=np.int64)
    for a in range(n):
        items[fill[tile[a]]] = a
        fill[tile[a]] += 1
    middle = np.zeros((nt, 2))
    radius = np.zeros(nt)
    for t in range(nt):
        if first[t] == first[t + 1]:
            continue
        lx = np.inf
        ly = np.inf
        hx = -np.inf
        hy = -np.inf
        for i in range(first[t], first[t + 1]):
            r = req[items[i]]
            lx = min(lx, xy[r, 0])
            hx = max(hx, xy[r, 0])
            ly = min(ly, xy[r, 1])
            hy = max(hy, xy[r, 1])
        qx = 0.5 * (lx + hx)
        qy = 0.5 * (ly + hy)
        h = 0.0
        for i in range(first[t], first[t + 1]):
            r = req[items[i]]
            h = max(h, np.sqrt((xy[r, 0] - qx) ** 2 + (xy[r, 1] - qy) ** 2))
        middle[t, 0] = qx
        middle[t, 1] = qy
        radius[t] = h * (1.0 + _REL) + _REL * (abs(qx) + abs(qy) + h)
    return first, items, middle, radius


@njit(cache=True)
def tile_scratch(first, items, n_centres):
    """The work arrays of :func:`nearest_centres` and :func:`nearest_with_room` for these tiles.

    Returns ``(tile_of, dist, cand_first, cand, reach)``; ``tile_of[a]`` is the
    tile of request position ``a``.
    """
    nt = first.shape[0] - 1
    tile_of = np.empty(items.shape[0], dtype=np.int64)
    for t in range(nt):
        for i in range(first[t], first[t + 1]):
            tile_of[items[i]] = t
    return (
        tile_of,
        np.empty(n_centres),
        np.empty(nt + 1, dtype=np.int64),
        np.empty(nt * n_centres, dtype=np.int64),
        np.empty(nt),
    )


@njit(cache=True)
def _scan(x, k, xy, req, items, lo, hi, cand, c0, c1, assign, regret):
    """Nearest and second nearest vehicles of the requests ``items[lo:hi]`` among ``cand[c0:c1]`` (ascending)."""
    for i in range(lo, hi):
        a = items[i]
        r = req[a]
        px = xy[r, 0]
        py = xy[r, 1]
        b1 = np.inf
        b2 = np.inf
        w1 = 0
        for s in range(c0, c1):
            v = cand[s]
            dv = np.inf
            for c in range(v * k, v * k + k):
                dx = x[2 * c] - px
                dy = x[2 * c + 1] - py
                dv = min(dv, dx * dx + dy * dy)
            if dv < b2:
                if dv < b1:
                    b2 = b1
                    b1 = dv
                    w1 = v
                else:
                    b2 = dv
        assign[a] = w1
        regret[a] = np.sqrt(b2) - np.sqrt(b1)


@njit(cache=True)
def nearest_centres(x, k, m, xy, req, first, items, middle, radius, assign, regret, dist, cand_first, cand, reach):
    """Divide the requests by nearest centre, as the brute force does; keep each tile's candidates.

    Sets ``assign[a]`` (the vehicle of the nearest centre, ties to the lowest
    centre) and ``regret[a]`` (the square root of the squared distance to the
    nearest centre of another vehicle, minus that of the nearest; ``inf``
    with one vehicle) for every request position ``a``.  With more than
    ``_FEW`` vehicles, tile ``t``'s
    candidates stay in ``cand[cand_first[t]:cand_first[t+1]]`` and every
    other centre is farther than ``reach[t]`` from its middle, for
    :func:`nearest_with_room`.  ``dist`` is a work array of ``m·k`` floats;
    ``cand`` needs room for ``len(radius)·m·k`` ints.
    """
    if m <= _FEW:
        for a in range(req.shape[0]):
            px = xy[req[a], 0]
            py = xy[req[a], 1]
            b1 = np.inf
            b2 = np.inf
            w1 = 0
            for v in range(m):
                dv = np.inf
                for c in range(v * k, v * k + k):
                    dx = x[2 * c] - px
                    dy = x[2 * c + 1] - py
                    dv = min(dv, dx * dx + dy * dy)
                if dv < b2:
                    if dv < b1:
                        b2 = b1
                        b1 = dv
                        w1 = v
                    else:
                        b2 = dv
            assign[a] = w1
            regret[a] = np.sqrt(b2) - np.sqrt(b1)
        return
    nt = radius.shape[0]
    pos = 0
    for t in range(nt):
        cand_first[t] = pos
        if first[t] == first[t + 1]:
            reach[t] = -1.0
            continue
        qx = middle[t, 0]
        qy = middle[t, 1]
        d1 = np.inf
        d2 = np.inf
        for v in range(m):
            dv = np.inf
            for c in range(v * k, v * k + k):
                dx = x[2 * c] - qx
                dy = x[2 * c + 1] - qy
                d = dx * dx + dy * dy
                dist[c] = d
                dv = min(dv, d)
            if dv < d2:
                if dv < d1:
                    d2 = d1
                    d1 = dv
                else:
                    d2 = dv
        h = radius[t]
        far = np.sqrt(d2) + 2.0 * h
        reach[t] = far
        bound = far * (1.0 + _REL) + _REL * (abs(qx) + abs(qy) + far)
        bound *= bound
        for v in range(m):
            for c in range(v * k, v * k + k):
                if dist[c] <= bound:
                    cand[pos] = v
                    pos += 1
                    break
        _scan(x, k, xy, req, items, first[t], first[t + 1], cand, cand_first[t], pos, assign, regret)
    cand_first[nt] = pos


@njit(cache=True)
def nearest_with_room(x, k, m, px, py, tile, middle, cand_first, cand, reach, room, need):
    """The vehicle of the nearest centre to ``(px, py)`` (in tile ``tile``) whose vehicle has ``room >= need``.

    Ties go to the lowest centre; ``-1`` if no vehicle has room.  The tile's
    candidates answer when the best of them is nearer than any other centre
    can be; otherwise every centre is scanned.
    """
    best = np.inf
    bv = -1
    if m <= _FEW:
        return _nearest_with_room_all(x, k, m, px, py, room, need)
    for s in range(cand_first[tile], cand_first[tile + 1]):
        v = cand[s]
        if room[v] >= need:
            for c in range(v * k, v * k + k):
                dx = x[2 * c] - px
                dy = x[2 * c + 1] - py
                d = dx * dx + dy * dy
                if d < best:
                    best = d
                    bv = v
    if bv >= 0:
        qx = middle[tile, 0]
        qy = middle[tile, 1]
        off = np.sqrt((px - qx) ** 2 + (py - qy) ** 2)
        slack = _REL * (abs(qx) + abs(qy) + abs(px) + abs(py) + reach[tile])
        if np.sqrt(best) * (1.0 + _REL) + off * (1.0 + _REL) + slack < reach[tile]:
            return bv
    return _nearest_with_room_all(x, k, m, px, py, room, need)


@njit(cache=True)
def _nearest_with_room_all(x, k, m, px, py, room, need):
    """:func:`nearest_with_room` by brute force."""
    best = np.inf
    bv = -1
    for v in range(m):
        if room[v] >= need:
            for c in range(v * k, v * k + k):
                dx = x[2 * c] - px
                dy = x[2 * c + 1] - py
                d = dx * dx + dy * dy
                if d < best:
                    best = d
                    bv = v
    return bv
