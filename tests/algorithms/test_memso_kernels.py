"""MEMSO's compiled kernels: the route cache changes no result, orphans share routes, where the step moves."""

from __future__ import annotations

import numpy as np
import pytest

from hyperdvrp.algorithms._memso import decode, evaluate_swarm
from hyperdvrp.algorithms._memso_kernels import empty_cache, step
from hyperdvrp.core import load_instance


def _line(xs: list[float]) -> np.ndarray:
    pts = np.array([[0.0, 0.0]] + [[x, 0.0] for x in xs])
    return np.sqrt(((pts[:, None] - pts[None]) ** 2).sum(-1))


def _c100_swarm(seed: int, particles: int = 30, m: int = 12):
    inst = load_instance("c100")
    D = inst.distance_matrix()
    req = np.arange(1, 101, dtype=np.int64)
    rng = np.random.default_rng(seed)
    X = rng.integers(0, m, size=(particles, req.size))
    X[:, rng.random(req.size) < 0.05] = -1  # some requests new in the slice
    # vehicles 0-2 out on the road with committed load, the others at the depot
    slots = (
        np.array([5, 17, 60] + [0] * (m - 3), dtype=np.int64),
        np.array([30.0, 40.0, 50.0] + [20.0] * (m - 3)),
        np.array([50.0, 20.0, 90.0] + [0.0] * (m - 3)),
    )
    args = (D, inst.demand, inst.service, float(inst.capacity), float(inst.day_length), 20.0, req, *slots)
    order = np.argsort(D[np.ix_(req, req)], axis=1, kind="stable")[:, 1:11]
    return args, order, X


@pytest.mark.parametrize("granular", [False, True])
def test_the_route_cache_changes_no_fitness_and_no_position(granular):
    args, order, X = _c100_swarm(4)
    near = order if granular else np.zeros((X.shape[1], 0), dtype=np.int64)
    plain = X.copy()
    f0 = evaluate_swarm(*args, near, *empty_cache(0, 0), plain)
    cache = empty_cache(256, 24)  # small: entries get overwritten
    for _ in range(3):  # cold, then warm
        Y = X.copy()
        f = evaluate_swarm(*args, near, *cache, Y)
        assert np.array_equal(f, f0) and np.array_equal(Y, plain)
    assert (cache[1][:, 0] > 0).sum() > 100
    # a swarm that converged: every row the same but one relocated request
    Z = np.tile(plain[0], (20, 1))
    for k in range(20):
        Z[k, k] = (Z[k, k] + 1) % 12
    Z0 = Z.copy()
    f1 = evaluate_swarm(*args, near, *empty_cache(0, 0), Z0)
    assert np.array_equal(evaluate_swarm(*args, near, *cache, Z), f1) and np.array_equal(Z, Z0)


def test_orphans_share_one_overflow_route():
    # one slot of capacity 6 takes request 1; requests 2 and 3 (side by side) share one new route
    D = _line([10.0, -10.0, -11.0])
    req = np.array([1, 2, 3], dtype=np.int64)
    x = np.zeros(3, dtype=np.int64)
    tours = np.empty((4, 5), dtype=np.int64)
    sizes = np.empty(4, dtype=np.int64)
    one = (np.zeros(1, dtype=np.int64), np.zeros(1), np.zeros(1))
    demand = np.array([0.0, 6.0, 3.0, 3.0])
    cost = decode(D, demand, np.zeros(4), 6.0, 1e9, 0.0, req, *one, x, tours, sizes)
    assert cost == pytest.approx(20.0 + 22.0)
    assert sorted(tours[1, 1:3].tolist()) == [2, 3] and sizes[1] == 4 and sizes[2] == 2


def test_an_orphan_tries_only_the_routes_of_its_neighbours():
    # slot 0 is full; request 3 costs nothing next to request 4 (slot 2), 15 next to request 2 (slot 1)
    pts = np.array([[0.0, 0.0], [5.0, 0.0], [0.0, 20.0], [12.0, 0.0], [20.0, 0.0]])
    D = np.sqrt(((pts[:, None] - pts[None]) ** 2).sum(-1))
    req = np.array([1, 2, 3, 4], dtype=np.int64)
    demand = np.array([0.0, 6.0, 1.0, 1.0, 1.0])
    three = (np.zeros(3, dtype=np.int64), np.zeros(3), np.zeros(3))
    near = np.array([[1], [2], [1], [2]], dtype=np.int64)  # vector indices: request 3's list names request 2
    tours = np.empty((7, 6), dtype=np.int64)
    sizes = np.empty(7, dtype=np.int64)
    x = np.array([0, 1, 0, 2], dtype=np.int64)
    decode(D, demand, np.zeros(5), 6.0, 1e9, 0.0, req, *three, x, tours, sizes)
    assert x[2] == 2  # every route tried: next to request 4, the cheapest
    x = np.array([0, 1, 0, 2], dtype=np.int64)
    decode(D, demand, np.zeros(5), 6.0, 1e9, 0.0, req, *three, x, tours, sizes, near)
    assert x[2] == 1  # neighbour lists: the route of request 2 only


def test_step_moves_to_a_best_or_to_a_near_requests_slot():
    rng = np.random.default_rng(3)
    p, n = 8, 40
    best = rng.integers(0, 6, size=(p, n))
    best_f = rng.random(p)
    x = best.copy()
    x[:, :10] = rng.integers(0, 6, size=(p, 10))
    before = x.copy()
    nbrs = np.ones((p, p), dtype=np.bool_)
    local = np.full((n, 1), 39, dtype=np.int64)  # every request's nearest request is the last one
    none = np.zeros((n, 1), dtype=np.int64)
    step(x, np.zeros((p, n)), best, best_f, nbrs, 0.0, 2.2, 0.6, 3.0, none, 0.0, rng, 6, local)
    g = int(np.argmin(best_f))
    allowed = (x == before) | (x == best) | (x == best[g]) | (x == before[:, 39:40])
    assert allowed.all()
    assert (x != before).sum() >= 10
    # a particle at both bests stays where it is
    y = np.tile(best[g], (p, 1))
    step(y, np.zeros((p, n)), y.copy(), best_f, nbrs, 0.0, 2.2, 0.6, 3.0, none, 0.0, rng, 6, local)
    assert np.array_equal(y, np.tile(best[g], (p, 1)))


def test_step_turbulence_copies_a_neighbours_slot():
    rng = np.random.default_rng(0)
    p, n = 50, 6
    x = np.tile(np.arange(n), (p, 1))
    near = np.array([[1], [0], [3], [2], [5], [4]], dtype=np.int64)
    alone = np.eye(p, dtype=np.bool_)
    step(x, np.zeros((p, n)), x.copy(), np.zeros(p), alone, 0.0, 2.2, 0.6, 3.0, near, 1.0, rng, n, near)
    moved = x != np.arange(n)
    assert (moved.sum(axis=1) == 1).all()  # exactly one relocation each (turbulence 1)
    i = np.argmax(moved, axis=1)
    assert np.array_equal(x[np.arange(p), i], near[i, 0])
