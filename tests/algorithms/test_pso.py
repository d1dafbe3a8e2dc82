"""The shared PSO (:mod:`hyperdvrp.algorithms._pso`): it minimizes, it is seedable, it keeps its budget."""

from __future__ import annotations

import numpy as np
import pytest

from hyperdvrp.algorithms._pso import PSOParameters, Swarm, minimize


def sphere(x: np.ndarray) -> np.ndarray:
    return (x * x).sum(axis=1)


def rosenbrock(x: np.ndarray) -> np.ndarray:
    return (100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1.0 - x[:, :-1]) ** 2).sum(axis=1)


class Counted:
    """Wraps a vectorized function and counts the points it was asked about."""

    def __init__(self, f):
        self.f = f
        self.calls = 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.calls += x.shape[0]
        return self.f(x)


def test_sphere_is_minimized():
    d = 5
    x, v, used = minimize(sphere, -5 * np.ones(d), 5 * np.ones(d), budget=20_000, seed=1)
    assert v < 1e-6
    assert np.abs(x).max() < 1e-3
    assert used <= 20_000


def test_rosenbrock_is_minimized():
    d = 2
    x, v, _ = minimize(rosenbrock, -2 * np.ones(d), 2 * np.ones(d), budget=30_000, seed=3)
    assert v < 1e-3
    np.testing.assert_allclose(x, np.ones(d), atol=0.05)


def test_same_seed_same_result_other_seed_other_path():
    a = minimize(rosenbrock, -2 * np.ones(3), 2 * np.ones(3), budget=3_000, seed=7)
    b = minimize(rosenbrock, -2 * np.ones(3), 2 * np.ones(3), budget=3_000, seed=7)
    c = minimize(rosenbrock, -2 * np.ones(3), 2 * np.ones(3), budget=3_000, seed=8)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1]
    assert not np.array_equal(a[0], c[0])


@pytest.mark.parametrize("budget", [1, 29, 30, 31, 100, 1_234])
def test_budget_is_respected(budget):
    f = Counted(sphere)
    _, _, used = minimize(f, -np.ones(4), np.ones(4), budget=budget, n_particles=30, seed=0)
    assert f.calls == used <= budget


def test_velocity_clamp_bounds_the_step():
    rng = np.random.default_rng(0)
    lo, hi = -np.ones(3), np.ones(3)
    x0 = rng.uniform(lo, hi, size=(10, 3))
    params = PSOParameters(velocity_clamp=0.1)
    swarm = Swarm(x0, sphere(x0), params, rng, lo, hi)
    for _ in range(20):
        before = swarm.x.copy()
        swarm.tell(sphere(swarm.ask()))
        assert np.abs(swarm.x - before).max() <= 0.1 * 2 + 1e-12


def test_discrete_mode_stays_in_z_m():
    rng = np.random.default_rng(5)
    m = np.array([3, 5, 7, 2, 4])
    x0 = rng.integers(0, m, size=(12, m.size))
    target = np.array([2, 4, 0, 1, 3])

    def hamming(x: np.ndarray) -> np.ndarray:
        return (x != target).sum(axis=1).astype(float)

    swarm = Swarm(x0, hamming(x0), PSOParameters(), rng, modulus=m)
    for _ in range(200):
        x = swarm.ask()
        assert x.dtype.kind == "i"
        assert (x >= 0).all() and (x < m).all()
        swarm.tell(hamming(x))
    # 840 positions, 2400 evaluations: the swarm finds the target (it does from 8 to 110
    # iterations on seeds 0-9), and every personal best is a position with the fitness recorded
    best_x, best_f = swarm.best()
    assert best_f == 0.0 and np.array_equal(best_x, target)
    assert np.array_equal(swarm.best_f, hamming(swarm.best_x))


def test_groups_cut_the_neighbourhood_to_the_own_group():
    rng = np.random.default_rng(3)
    x = rng.uniform(-1, 1, size=(8, 2))
    f = np.array([5.0, 4.0, 3.0, 0.0, 9.0, 8.0, 1.0, 7.0])
    groups = np.array([0, 0, 0, 0, 1, 1, 1, 1])
    swarm = Swarm(x, f, PSOParameters(neighbourhood=1.0), rng, -1.0, 1.0, groups=groups)
    assert np.array_equal(swarm.neighbours, groups[:, None] == groups[None, :])
    # everyone sees the best of its own group only: particle 3 in group 0, particle 6 in group 1
    assert np.array_equal(swarm.neighbourhood_best(), x[[3, 3, 3, 3, 6, 6, 6, 6]])
    with pytest.raises(ValueError, match=r"groups has shape \(3,\), expected \(8,\)"):
        Swarm(x, f, PSOParameters(), rng, groups=np.zeros(3))
