import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hyperdvrp.algorithms._kernels import cheapest_insertion, insert_at, path_length, two_opt
from hyperdvrp.core._distances import distance_matrix


def _matrix(seed: int, n: int) -> np.ndarray:
    xy = np.random.default_rng(seed).uniform(0, 100, size=(n, 2))
    return distance_matrix(xy)


routes = st.integers(min_value=3, max_value=30).flatmap(
    lambda n: st.tuples(st.just(n), st.permutations(list(range(1, n))), st.integers(0, 10**6), st.integers(0, n - 2))
)


@settings(max_examples=150, deadline=None)
@given(routes)
def test_two_opt_never_lengthens_and_keeps_stops(case):
    n, perm, seed, committed = case
    D = _matrix(seed, n)
    tour = np.array([0, *perm, 0], dtype=np.int64)
    first = 1 + committed  # positions 1..committed are a committed prefix
    last = len(tour) - 2
    before = path_length(D, tour, len(tour))
    prefix = tour[:first].copy()
    saved = two_opt(D, tour, first, last)
    after = path_length(D, tour, len(tour))
    assert after <= before + 1e-9
    np.testing.assert_allclose(before - after, saved, atol=1e-7)
    assert sorted(tour[1:-1].tolist()) == sorted(perm)
    np.testing.assert_array_equal(tour[:first], prefix)
    assert tour[0] == 0 and tour[-1] == 0


def test_two_opt_untangles_a_crossing():
    """The square 0-1-2-3 (with 4 on the edge 0-1) visited 0,1,3,2,4: the diagonals cross; 2-OPT
    must give the perimeter, 40, with the depot's neighbours kept at both ends."""
    xy = np.array([[0, 0], [0, 10], [10, 10], [10, 0], [0, 5]], dtype=float)
    D = distance_matrix(xy)
    tour = np.array([0, 1, 3, 2, 4, 0], dtype=np.int64)
    before = path_length(D, tour, 6)
    saved = two_opt(D, tour, 1, 4)
    assert path_length(D, tour, 6) == pytest.approx(40.0)
    assert saved == pytest.approx(before - 40.0)
    assert tour.tolist() in ([0, 4, 1, 2, 3, 0], [0, 3, 2, 1, 4, 0])


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 10**6), st.integers(4, 12))
def test_two_opt_finds_the_polygon_of_points_in_convex_position(seed, n):
    """Points on a circle in a random order: any crossing can be undone by a shorter reversal, so
    a 2-OPT local optimum has none, and the only such tour is the polygon, in either direction."""
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, n))
    if np.min(np.diff(np.r_[angles, angles[0] + 2 * np.pi])) < 1e-3:
        return  # nearly coincident points: the polygon is not unique enough to compare
    xy = rng.uniform(-50, 50, 2) + rng.uniform(1, 100) * np.c_[np.cos(angles), np.sin(angles)]
    D = distance_matrix(xy)
    tour = np.array([0, *rng.permutation(np.arange(1, n)), 0], dtype=np.int64)
    two_opt(D, tour, 1, n - 1)
    polygon = list(range(n)) + [0]
    assert tour.tolist() in (polygon, polygon[::-1])


@settings(max_examples=150, deadline=None)
@given(routes, st.integers(1, 40))
def test_insertion_keeps_every_stop_and_is_cheapest(case, extra):
    n, perm, seed, committed = case
    D = _matrix(seed, n + extra)
    node = n + extra - 1
    tour = np.zeros(len(perm) + 3, dtype=np.int64)
    tour[1 : len(perm) + 1] = perm
    size = len(perm) + 2
    first = 1 + committed
    before = path_length(D, tour, size)
    pos, delta = cheapest_insertion(D, tour, size, first, node)
    assert first <= pos <= size - 1
    brute = min(D[tour[p - 1], node] + D[node, tour[p]] - D[tour[p - 1], tour[p]] for p in range(first, size))
    np.testing.assert_allclose(delta, brute)
    prefix = tour[:first].copy()
    size = insert_at(tour, size, pos, node)
    assert sorted(tour[1 : size - 1].tolist()) == sorted([*perm, node])
    np.testing.assert_array_equal(tour[:first], prefix)
    np.testing.assert_allclose(path_length(D, tour, size), before + delta)


def test_distance_matrix_symmetric_zero_diagonal():
    D = _matrix(3, 20)
    np.testing.assert_array_equal(D, D.T)
    assert np.all(np.diag(D) == 0)
