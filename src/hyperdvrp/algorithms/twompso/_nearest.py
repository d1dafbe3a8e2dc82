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
#: tiles per side of a block
_BLOCK = 4
#: with this many vehicles or fewer every tile takes them all (the scans would cost more than they save)
_FEW = 24


@njit(cache=True)
def _extent(xy, req, items, lo, hi):
    """Middle of the bounding box of the requests ``req[items[lo:hi]]`` and their largest distance from it.

    The distance is rounded up by a margin, so that it bounds the true one.
    """
    lx = np.inf
    ly = np.inf
    hx = -np.inf
    hy = -np.inf
    for i in range(lo, hi):
        r = req[items[i]]
        lx = min(lx, xy[r, 0])
        hx = max(hx, xy[r, 0])
        ly = min(ly, xy[r, 1])
        hy = max(hy, xy[r, 1])
    qx = 0.5 * (lx + hx)
    qy = 0.5 * (ly + hy)
    h = 0.0
    for i in range(lo, hi):
        r = req[items[i]]
        h = max(h, np.sqrt((xy[r, 0] - qx) ** 2 + (xy[r, 1] - qy) ** 2))
    return qx, qy, h * (1.0 + _REL) + _REL * (abs(qx) + abs(qy) + h)


@njit(cache=True)
def make_tiles(xy, req, per_tile):
    """Bucket the requests ``req`` into square tiles of about ``per_tile`` requests, and the tiles into blocks.

    Returns ``(first, items, middle, radius, block, block_middle,
    block_radius)``: tile ``t`` holds the request positions
    ``items[first[t]:first[t+1]]`` (indices into ``req``), the middle of
    their bounding box and (an upper bound of) their largest distance from
    it; it lies in block ``block[t]`` of ``_BLOCK × _BLOCK`` tiles, whose
    requests have the middle and radius ``block_middle``, ``block_radius``.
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
    bx = -(-gx // _BLOCK)
    by = -(-gy // _BLOCK)
    nt = gx * gy
    nb = bx * by
    # tiles are numbered block by block, so that a block's requests are contiguous too
    number = np.empty(nt, dtype=np.int64)
    block = np.empty(nt, dtype=np.int64)
    t = 0
    for jb in range(by):
        for ib in range(bx):
            for iy in range(jb * _BLOCK, min(jb * _BLOCK + _BLOCK, gy)):
                for ix in range(ib * _BLOCK, min(ib * _BLOCK + _BLOCK, gx)):
                    number[iy * gx + ix] = t
                    block[t] = jb * bx + ib
                    t += 1
    tile = np.empty(n, dtype=np.int64)
    first = np.zeros(nt + 1, dtype=np.int64)
    for a in range(n):
        r = req[a]
        ix = min(int((xy[r, 0] - x0) / w), gx - 1)
        iy = min(int((xy[r, 1] - y0) / w), gy - 1)
        tile[a] = number[iy * gx + ix]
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
        if first[t] < first[t + 1]:
            middle[t, 0], middle[t, 1], radius[t] = _extent(xy, req, items, first[t], first[t + 1])
    bfirst = np.full(nb, n, dtype=np.int64)
    blast = np.zeros(nb, dtype=np.int64)
    for t in range(nt):
        bfirst[block[t]] = min(bfirst[block[t]], first[t])
        blast[block[t]] = max(blast[block[t]], first[t + 1])
    block_middle = np.zeros((nb, 2))
    block_radius = np.zeros(nb)
    for b in range(nb):
        if bfirst[b] < blast[b]:
            block_middle[b, 0], block_middle[b, 1], block_radius[b] = _extent(xy, req, items, bfirst[b], blast[b])
    return first, items, middle, radius, block, block_middle, block_radius


@njit(cache=True)
def tile_scratch(tiles, m):
    """The work arrays of :func:`nearest_centres` and :func:`nearest_with_room` for these tiles and ``m`` vehicles.

    Returns ``(tile_of, near, cand_first, cand, reach, block_first, block_cand,
    every)``; ``tile_of[a]`` is the tile of request position ``a``, ``every``
    the vehicles ``0..m-1``.
    """
    first, items, block = tiles[0], tiles[1], tiles[4]
    nt = first.shape[0] - 1
    nb = 0
    for t in range(nt):
        nb = max(nb, block[t] + 1)
    tile_of = np.empty(items.shape[0], dtype=np.int64)
    for t in range(nt):
        for i in range(first[t], first[t + 1]):
            tile_of[items[i]] = t
    return (
        tile_of,
        np.empty(m),
        np.empty(nt + 1, dtype=np.int64),
        np.empty(nt * m, dtype=np.int64),
        np.empty((nt, 2)),
        np.empty(nb + 1, dtype=np.int64),
        np.empty(nb * m, dtype=np.int64),
        np.arange(m),
    )


@njit(cache=True, inline="always")
def _candidates(x, k, qx, qy, h, vehicles, lo, hi, near, out, pos):
    """The vehicles of ``vehicles[lo:hi]`` (ascending) that can matter to a point within ``h`` of ``(qx, qy)``.

    That is, those with a centre within ``d2 + 2h`` of ``(qx, qy)``, ``d2``
    the distance to the second nearest of these vehicles (so that the
    nearest and second nearest vehicles of every such point, if they are in
    the list, are kept).  They are appended to ``out`` from ``pos``; returns
    the new end and ``d2 + 2h`` (every vehicle left out is farther).
    ``near`` is a work array.
    """
    d1 = np.inf
    d2 = np.inf
    for s in range(lo, hi):
        v = vehicles[s]
        dv = _to_vehicle(x, k, v, qx, qy)
        near[s - lo] = dv
        d1, d2 = _two_smallest(d1, d2, dv)
    far = np.sqrt(d2) + 2.0 * h
    bound = far * (1.0 + _REL) + _REL * (abs(qx) + abs(qy) + far)
    bound *= bound
    for s in range(lo, hi):  # out has room for every vehicle: write each, keep it only if it is near
        out[pos] = vehicles[s]
        pos += near[s - lo] <= bound
    return pos, far


@njit(cache=True, inline="always")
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
            dv = _to_vehicle(x, k, v, px, py)
            w1 = v if dv < b1 else w1
            b1, b2 = _two_smallest(b1, b2, dv)
        assign[a] = w1
        regret[a] = np.sqrt(b2) - np.sqrt(b1)


@njit(cache=True)
def nearest_centres(x, k, m, xy, req, tiles, work, assign, regret):
    """Divide the requests by nearest centre, as the brute force does; keep each tile's candidates.

    Sets ``assign[a]`` (the vehicle of the nearest centre, ties to the lowest
    centre) and ``regret[a]`` (the square root of the squared distance to the
    nearest centre of another vehicle, minus that of the nearest; ``inf``
    with one vehicle) for every request position ``a``; ``tiles`` is what
    :func:`make_tiles` returns, ``work`` what :func:`tile_scratch` does.  Each block keeps
    the vehicles that can matter to its requests (:func:`_candidates` over
    all vehicles ``every = arange(m)``), each tile those of its block's that
    can matter to its own, and each request scans its tile's.  With more
    than ``_FEW`` vehicles, tile ``t``'s candidates stay in
    ``cand[cand_first[t]:cand_first[t+1]]``, and every other vehicle is
    farther than ``reach[t, 0]`` from the tile's middle or than
    ``reach[t, 1]`` from any of its requests, for :func:`nearest_with_room`.
    """
    first, items, middle, radius, block, block_middle, block_radius = tiles
    _, near, cand_first, cand, reach, block_first, block_cand, every = work
    if m <= _FEW:  # every request scans every vehicle, as the brute force
        _scan(x, k, xy, req, items, 0, items.shape[0], every, 0, m, assign, regret)
        return
    nt = radius.shape[0]
    pos = 0
    b = -1
    far_b = 0.0
    for t in range(nt):
        cand_first[t] = pos
        if block[t] != b:  # blocks come in order, each one's tiles together
            b = block[t]
            if b == 0:
                block_first[0] = 0
            block_first[b + 1], far_b = _candidates(
                x,
                k,
                block_middle[b, 0],
                block_middle[b, 1],
                block_radius[b],
                every,
                0,
                m,
                near,
                block_cand,
                block_first[b],
            )
        if first[t] == first[t + 1]:
            continue
        pos, far = _candidates(
            x, k, middle[t, 0], middle[t, 1], radius[t], block_cand, block_first[b], block_first[b + 1], near, cand, pos
        )
        reach[t, 0] = far
        reach[t, 1] = far_b - block_radius[b]
        _scan(x, k, xy, req, items, first[t], first[t + 1], cand, cand_first[t], pos, assign, regret)
    cand_first[nt] = pos


@njit(cache=True, inline="always")
def nearest_with_room(x, k, m, px, py, tile, tiles, work, room, need):
    """The vehicle of the nearest centre to ``(px, py)`` (in tile ``tile``) whose vehicle has ``room >= need``.

    Ties go to the lowest centre; ``-1`` if no vehicle has room.  The tile's
    candidates answer when the best of them is nearer than any other centre
    can be; otherwise every centre is scanned.
    """
    if m <= _FEW:
        return _nearest_with_room_all(x, k, m, px, py, room, need)
    middle = tiles[2]
    cand_first = work[2]
    cand = work[3]
    reach = work[4]
    best = np.inf
    bv = -1
    for s in range(cand_first[tile], cand_first[tile + 1]):
        v = cand[s]
        best, bv = _nearer_with_room(x, k, v, px, py, room, need, best, bv)
    if bv >= 0:
        qx = middle[tile, 0]
        qy = middle[tile, 1]
        off = np.sqrt((px - qx) ** 2 + (py - qy) ** 2) * (1.0 + _REL)
        lower = min(reach[tile, 0] - off, reach[tile, 1])
        slack = _REL * (abs(qx) + abs(qy) + abs(px) + abs(py) + reach[tile, 0] + abs(reach[tile, 1]))
        if np.sqrt(best) * (1.0 + _REL) + slack < lower:
            return bv
    return _nearest_with_room_all(x, k, m, px, py, room, need)


@njit(cache=True)
def _nearest_with_room_all(x, k, m, px, py, room, need):
    """:func:`nearest_with_room` by brute force."""
    best = np.inf
    bv = -1
    for v in range(m):
        best, bv = _nearer_with_room(x, k, v, px, py, room, need, best, bv)
    return bv


@njit(cache=True, inline="always")
def _nearer_with_room(x, k, v, px, py, room, need, best, bv):
    """``(best, bv)`` updated with vehicle ``v`` if it has room and is strictly nearer, as selects."""
    d = _to_vehicle(x, k, v, px, py)
    take = (room[v] >= need) & (d < best)
    return (d if take else best), (v if take else bv)


@njit(cache=True, inline="always")
def _to_vehicle(x, k, v, px, py):
    """Squared distance from ``(px, py)`` to the nearest of vehicle ``v``'s ``k`` centres."""
    best = np.inf
    for c in range(v * k, v * k + k):
        dx = x[2 * c] - px
        dy = x[2 * c + 1] - py
        d = dx * dx + dy * dy
        best = d if d < best else best
    return best


@njit(cache=True, inline="always")
def _two_smallest(b1, b2, d):
    """The two smallest of ``b1 <= b2`` and ``d``, in order.

    Written as selects, not branches: the comparisons go either way at
    random, and mispredicted branches were most of the scans' time.
    """
    hi = b1 if b1 > d else d
    return (d if d < b1 else b1), (hi if hi < b2 else b2)
