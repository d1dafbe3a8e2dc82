"""2MPSO's granular local search: each move's delta and feasibility are those of the plan rebuilt from scratch."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hyperdvrp.algorithms.twompso._local import (
    MOVES_PER_PAIR,
    apply_move,
    best_move,
    granular_neighbours,
    improve_plan,
    plan_arrays,
)
from hyperdvrp.core._distances import distance_matrix
from hyperdvrp.core.constants import SLACK

EPS = 1e-7


def _plan(n, m, seed, tight):
    """A random plan of ``n`` requests on ``m`` routes, starting at the depot or at committed stops (nodes > n)."""
    rng = np.random.default_rng(seed)
    n_nodes = 1 + n + m
    xy = rng.uniform(0, 100, size=(n_nodes, 2))
    D = distance_matrix(xy)
    demand = np.zeros(n_nodes)
    demand[1 : n + 1] = rng.integers(1, 20, size=n)
    service = np.zeros(n_nodes)
    service[1 : n + 1] = rng.uniform(0, 5, size=n)
    req = np.arange(1, n + 1, dtype=np.int64)
    label = rng.integers(0, m, size=n)
    routes = [list(rng.permutation(req[label == j])) for j in range(m)]
    start = np.array([0 if rng.random() < 0.5 else n + 1 + j for j in range(m)], dtype=np.int64)
    ready = rng.uniform(0, 50, size=m)
    load0 = rng.uniform(0, 20, size=m)
    tours = np.zeros((m, n + 2), dtype=np.int64)
    sizes = np.zeros(m, dtype=np.int64)
    for j, r in enumerate(routes):
        tours[j, 0] = start[j]
        tours[j, 1 : len(r) + 1] = r
        sizes[j] = len(r) + 2
    # a capacity and a day that some moves break (tight) or none does
    loads = np.array([load0[j] + demand[r].sum() for j, r in enumerate(routes)])
    Q = float(loads.max() * (1.0 if tight else 10.0))
    ends = np.array([ready[j] + _length(D, tours[j], sizes[j]) + service[r].sum() for j, r in enumerate(routes)])
    T = float(ends.max() * (1.0 if tight else 10.0))
    return D, tours, sizes, ready, load0, demand, service, Q, T, req


def _length(D, tour, size):
    return float(sum(D[tour[q], tour[q + 1]] for q in range(size - 1)))


def _routes(tours, sizes):
    return [list(tours[j, 1 : sizes[j] - 1]) for j in range(tours.shape[0])]


def _cost(D, starts, routes):
    return sum(_length(D, np.array([s, *r, 0]), len(r) + 2) for s, r in zip(starts, routes))


def _fits(D, start, ready, load0, demand, service, Q, T, route):
    tour = np.array([start, *route, 0])
    load = load0 + demand[route].sum()
    end = ready + _length(D, tour, len(route) + 2) + service[route].sum()
    return load <= Q + SLACK and end <= T + SLACK


def _neighbours(routes, u, v):
    """Every plan a move of the search makes of (u, v), built from scratch, with its kind."""
    a = next(j for j, r in enumerate(routes) if u in r)
    b = next(j for j, r in enumerate(routes) if v in r)
    out = []
    A = list(routes[a])
    i = A.index(u)
    rest = A[:i] + A[i + 1 :]
    if a != b:
        B = list(routes[b])
        j = B.index(v)
        for kind, at in ((0, j + 1), (1, j)):
            plan = [list(r) for r in routes]
            plan[a] = rest
            plan[b] = B[:at] + [u] + B[at:]
            out.append((kind, plan))
        plan = [list(r) for r in routes]
        plan[a] = A[:i] + [v] + A[i + 1 :]
        plan[b] = B[:j] + [u] + B[j + 1 :]
        out.append((2, plan))
        plan = [list(r) for r in routes]
        plan[a] = A[: i + 1] + B[j:]
        plan[b] = B[:j] + A[i + 1 :]
        out.append((3, plan))
        plan = [list(r) for r in routes]
        plan[a] = A[:i] + B[j + 1 :]
        plan[b] = B[: j + 1] + A[i:]
        out.append((4, plan))
    else:
        j = A.index(v)
        jr = rest.index(v)
        if j != i - 1:
            plan = [list(r) for r in routes]
            plan[a] = rest[: jr + 1] + [u] + rest[jr + 1 :]
            out.append((0, plan))
        if j != i + 1:
            plan = [list(r) for r in routes]
            plan[a] = rest[:jr] + [u] + rest[jr:]
            out.append((1, plan))
        if abs(i - j) > 1:
            lo, hi = min(i, j) + 1, max(i, j)
            plan = [list(r) for r in routes]
            plan[a] = A[:lo] + A[lo : hi + 1][::-1] + A[hi + 1 :]
            out.append((5, plan))
    return out


cases = st.tuples(st.integers(2, 40), st.integers(1, 6), st.integers(0, 2**32 - 1), st.booleans(), st.integers(1, 8))


@settings(max_examples=60, deadline=None)
@given(cases)
def test_best_move_is_the_best_of_the_plans_rebuilt_from_scratch(case):
    n, m, seed, tight, G = case
    D, tours, sizes, ready, load0, demand, service, Q, T, req = _plan(n, m, seed, tight)
    neigh = granular_neighbours(D, req, G)
    arrays = plan_arrays(D, tours, sizes, demand, service, load0, D.shape[0])
    starts = tours[:, 0].copy()
    routes = _routes(tours, sizes)
    base = _cost(D, starts, routes)
    for a, u in enumerate(req):
        best, count = -EPS, 0
        for v in neigh[a]:
            for _, plan in _neighbours(routes, u, v):
                count += 1
                touched = [j for j in range(m) if plan[j] != routes[j]]
                delta = _cost(D, starts, plan) - base
                if delta < best and all(
                    _fits(D, starts[j], ready[j], load0[j], demand, service, Q, T, plan[j]) for j in touched
                ):
                    best = delta
        delta, kind, v, evaluated = best_move(D, tours, sizes, ready, demand, service, Q, T, u, neigh[a], arrays)
        assert evaluated == count
        if best < -1e-6:
            assert kind >= 0 and abs(delta - best) < 1e-6
        elif kind >= 0:  # an improvement within rounding of the threshold
            assert abs(delta - best) < 1e-6 or delta > -1e-6


@settings(max_examples=60, deadline=None)
@given(cases)
def test_applied_moves_give_the_plan_their_delta_promised(case):
    n, m, seed, tight, G = case
    D, tours, sizes, ready, load0, demand, service, Q, T, req = _plan(n, m, seed, tight)
    neigh = granular_neighbours(D, req, G)
    arrays = plan_arrays(D, tours, sizes, demand, service, load0, D.shape[0])
    buf = np.empty(tours.shape[1], dtype=np.int64)
    starts = tours[:, 0].copy()
    for a, u in enumerate(req):
        before = _routes(tours, sizes)
        delta, kind, v, _ = best_move(D, tours, sizes, ready, demand, service, Q, T, u, neigh[a], arrays)
        if kind < 0:
            continue
        feasible = [_fits(D, starts[j], ready[j], load0[j], demand, service, Q, T, r) for j, r in enumerate(before)]
        apply_move(D, tours, sizes, demand, service, load0, u, kind, v, arrays, buf)
        after = _routes(tours, sizes)
        assert sorted(x for r in after for x in r) == sorted(req.tolist())
        assert abs(_cost(D, starts, after) - _cost(D, starts, before) - delta) < 1e-6
        for j in range(m):
            if after[j] != before[j]:
                assert _fits(D, starts[j], ready[j], load0[j], demand, service, Q, T, after[j])
            elif feasible[j]:
                assert _fits(D, starts[j], ready[j], load0[j], demand, service, Q, T, after[j])
        fresh = plan_arrays(D, tours, sizes, demand, service, load0, D.shape[0])
        for x, y in zip(arrays[:3], fresh[:3]):
            for j in range(m):
                np.testing.assert_allclose(x[j, : sizes[j]], y[j, : sizes[j]], atol=1e-9)
        for x, y in zip(arrays[3:], fresh[3:]):
            assert (x[req] == y[req]).all()


@settings(max_examples=30, deadline=None)
@given(cases)
def test_improve_plan_ends_in_a_local_optimum_within_its_budget(case):
    n, m, seed, tight, G = case
    D, tours, sizes, ready, load0, demand, service, Q, T, req = _plan(n, m, seed, tight)
    neigh = granular_neighbours(D, req, G)
    starts = tours[:, 0].copy()
    before = _cost(D, starts, _routes(tours, sizes))
    dirty = np.random.default_rng(seed).random(m) < 0.5
    settled = np.zeros(n, dtype=np.bool_)  # nothing settled: every request is examined
    first = seed % n
    used, saved, stop = improve_plan(
        D, tours, sizes, ready, load0, demand, service, Q, T, req, neigh, dirty, settled, 10**9, first
    )
    assert stop == -1  # converged
    after = _routes(tours, sizes)
    assert abs(before - saved - _cost(D, starts, after)) < 1e-6
    arrays = plan_arrays(D, tours, sizes, demand, service, load0, D.shape[0])
    for a, u in enumerate(req):
        assert best_move(D, tours, sizes, ready, demand, service, Q, T, u, neigh[a], arrays)[1] < 0
    assert settled.all()
    # settled requests next to clean routes are left alone: nothing to evaluate
    clean = np.zeros(m, dtype=np.bool_)
    assert (
        improve_plan(D, tours, sizes, ready, load0, demand, service, Q, T, req, neigh, clean, settled, 10**9, 0)[0] == 0
    )
    # a small budget is never overrun
    D, tours, sizes, ready, load0, demand, service, Q, T, req = _plan(n, m, seed, tight)
    budget = int(used) // 2
    none = np.zeros(n, dtype=np.bool_)
    spent, _, _ = improve_plan(D, tours, sizes, ready, load0, demand, service, Q, T, req, neigh, dirty, none, budget, 0)
    assert spent <= budget


@settings(max_examples=30, deadline=None)
@given(cases)
def test_a_search_its_budget_stops_starts_at_first_and_says_where_it_stopped(case):
    n, m, seed, tight, G = case
    D, tours, sizes, ready, load0, demand, service, Q, T, req = _plan(n, m, seed, tight)
    neigh = granular_neighbours(D, req, G)
    first = seed % n
    arrays = plan_arrays(D, tours, sizes, demand, service, load0, D.shape[0])
    examined = best_move(D, tours, sizes, ready, demand, service, Q, T, req[first], neigh[first], arrays)[3]
    per = MOVES_PER_PAIR * neigh.shape[1]
    dirty = np.ones(m, dtype=np.bool_)
    none = np.zeros(n, dtype=np.bool_)
    # the budget of one request's moves: the search examines req[first] alone and stops at the next one
    used, _, stop = improve_plan(
        D, tours, sizes, ready, load0, demand, service, Q, T, req, neigh, dirty, none, per, first
    )
    assert used == examined > 0
    assert stop == (first + 1) % n


def test_granular_neighbours_are_the_nearest_others():
    rng = np.random.default_rng(3)
    xy = rng.uniform(0, 100, size=(60, 2))
    D = distance_matrix(xy)
    req = np.arange(5, 60, 2, dtype=np.int64)
    neigh = granular_neighbours(D, req, 6)
    for a, u in enumerate(req):
        others = [r for r in req if r != u]
        expected = sorted(others, key=lambda r: (D[u, r], r))[:6]
        assert [D[u, r] for r in neigh[a]] == [D[u, r] for r in expected]
