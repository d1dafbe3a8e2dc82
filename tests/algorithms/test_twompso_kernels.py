"""2MPSO's fast kernels give the brute force's answers bit for bit: tiled nearest centres, radix order, local routes."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from hyperdvrp.algorithms._kernels import cheapest_insertion, insert_at, path_length, two_opt
from hyperdvrp.algorithms.twompso._kernels import LOCAL, _build_route, _or_opt, route_scratch
from hyperdvrp.algorithms.twompso._nearest import (
    _FEW,
    make_tiles,
    nearest_centres,
    nearest_with_room,
    tile_scratch,
)
from hyperdvrp.algorithms.twompso._sort import _SHORT, argsort_desc, sort_scratch
from hyperdvrp.core._distances import distance_matrix


def _brute_nearest(x, k, m, xy, req):
    """The division the decode made before the tiles: every centre for every request."""
    assign = np.zeros(req.size, dtype=np.int64)
    regret = np.zeros(req.size)
    for a, r in enumerate(req):
        b1 = b2 = np.inf
        v1 = 0
        for v in range(m):
            dv = np.inf
            for c in range(v * k, v * k + k):
                dx = x[2 * c] - xy[r, 0]
                dy = x[2 * c + 1] - xy[r, 1]
                dv = min(dv, dx * dx + dy * dy)
            if dv < b2:
                if dv < b1:
                    b2, b1, v1 = b1, dv, v
                else:
                    b2 = dv
        assign[a] = v1
        regret[a] = np.sqrt(b2) - np.sqrt(b1)
    return assign, regret


def _brute_with_room(x, k, m, px, py, room, need):
    best, bv = np.inf, -1
    for v in range(m):
        if room[v] >= need:
            for c in range(v * k, v * k + k):
                d = (x[2 * c] - px) ** 2 + (x[2 * c + 1] - py) ** 2
                if d < best:
                    best, bv = d, v
    return bv


days = st.tuples(
    st.integers(1, 400),  # requests
    st.integers(1, 3 * _FEW),  # vehicles, on both sides of the brute-force threshold
    st.integers(1, 3),  # centres per vehicle
    st.booleans(),  # integer coordinates (many exact ties)
    st.integers(0, 2**32 - 1),
)


def _day(n, m, k, grid, seed):
    rng = np.random.default_rng(seed)
    draw = (
        (lambda size: rng.integers(0, 12, size=size).astype(float))
        if grid
        else (lambda size: rng.uniform(0, 100, size))
    )
    xy = draw((n + 1, 2))
    x = draw(2 * m * k) * (1.3 if not grid else 1.0) - (15.0 if not grid else 0.0)  # centres also outside the box
    if m > 1:  # two vehicles on the same spot: equal distances, the tie rule decides
        x[2 * k : 4 * k] = x[: 2 * k]
    req = rng.permutation(np.arange(1, n + 1)).astype(np.int64)
    return xy, x, req, rng


@settings(max_examples=120, deadline=None)
@given(days)
def test_tiled_nearest_centres_are_the_brute_force(case):
    n, m, k, grid, seed = case
    xy, x, req, rng = _day(n, m, k, grid, seed)
    tiles = make_tiles(xy, req, 2.0)  # small tiles: several blocks of several tiles
    work = tile_scratch(tiles, m)
    assign = np.empty(n, dtype=np.int64)
    regret = np.empty(n)
    nearest_centres(x, k, m, xy, req, tiles, work, assign, regret)
    want_assign, want_regret = _brute_nearest(x, k, m, xy, req)
    np.testing.assert_array_equal(assign, want_assign)
    np.testing.assert_array_equal(regret, want_regret)
    # the nearest centre with room, for random rooms, from each request's tile
    room = rng.integers(-2, 3, size=m).astype(float)
    for a in range(n):
        px, py = xy[req[a]]
        got = nearest_with_room(x, k, m, px, py, work[0][a], tiles, work, room, 0.5)
        assert got == _brute_with_room(x, k, m, px, py, room, 0.5)


def test_tiles_hold_every_request_once_within_their_radius_and_their_block_s():
    xy = np.random.default_rng(3).uniform(0, 50, size=(301, 2))
    req = np.arange(1, 301, dtype=np.int64)
    first, items, middle, radius, block, block_middle, block_radius = make_tiles(xy, req, 2.0)
    assert sorted(items.tolist()) == list(range(300))
    assert first[0] == 0 and first[-1] == 300
    assert np.all(np.diff(block) >= 0) and np.all(np.diff(block) <= 1) and block.max() > 0
    for t in range(len(first) - 1):
        members = xy[req[items[first[t] : first[t + 1]]]]
        if len(members):
            assert np.sqrt(((members - middle[t]) ** 2).sum(axis=1)).max() <= radius[t]
            gap = np.sqrt(((members - block_middle[block[t]]) ** 2).sum(axis=1)).max()
            assert gap <= block_radius[block[t]]


@njit(cache=True)
def _quicksort_order(values):
    return np.argsort(-values)


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 900), st.integers(0, 2**32 - 1), st.booleans())
def test_radix_order_is_a_stable_argsort_and_numbas_below_its_threshold(n, seed, ties):
    rng = np.random.default_rng(seed)
    values = rng.integers(0, 5, size=n).astype(float) if ties else rng.normal(0.0, 10.0, size=n)
    values[rng.random(n) < 0.05] = np.inf
    values[rng.random(n) < 0.05] = -0.0
    values[rng.random(n) < 0.05] = 0.0
    expected = _quicksort_order(values) if n < _SHORT else np.argsort(-values, kind="stable")
    np.testing.assert_array_equal(argsort_desc(values, *sort_scratch(n)), expected)


def _route_on_D(D, nodes, oropt):
    """Cheapest insertion, 2-OPT and Or-opt on the full matrix, as the decode built routes before."""
    tour = np.zeros(len(nodes) + 2, dtype=np.int64)
    tour[0], tour[1] = nodes[0], 0
    size = 2
    for r in nodes[1:]:
        pos, _ = cheapest_insertion(D, tour, size, 1, r)
        size = insert_at(tour, size, pos, r)
    s = size
    if s > 3:
        two_opt(D, tour, 1, s - 2)
        while oropt and _or_opt(D, tour, 1, s - 2):
            if two_opt(D, tour, 1, s - 2) <= 0.0:
                break
    return tour[:s], path_length(D, tour, s)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, LOCAL + 10), st.integers(0, 2**32 - 1), st.booleans())
def test_local_route_is_the_route_on_the_full_matrix(size, seed, oropt):
    rng = np.random.default_rng(seed)
    n = size + 20
    D = distance_matrix(rng.integers(0, 30, size=(n + 1, 2)).astype(float))
    D.setflags(write=False)  # as the instance gives it
    members = rng.choice(np.arange(1, n + 1), size=size, replace=False)
    start = int(rng.choice(np.setdiff1d(np.arange(n + 1), members)))
    want_tour, want_length = _route_on_D(D, np.array([start, *members]), oropt)
    tour = np.zeros(n + 2, dtype=np.int64)
    tour[: size + 2] = [start, 0, *members]
    length = _build_route(D, tour, size + 2, oropt, *route_scratch(n))
    assert length == want_length
    np.testing.assert_array_equal(tour[: size + 2], want_tour)
