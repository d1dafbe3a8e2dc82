"""MEMSO: feasible on every benchmark, seedable, within its budget, better than greedy, migrating."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import known_day, simulate_algorithm
from hyperdvrp.algorithms import default_config, make_algorithm, solve
from hyperdvrp.algorithms._kernels import path_length
from hyperdvrp.algorithms._memso import MEMSO, MEMSOParameters, decode, evaluate_swarm, migrate, multi_swarm
from hyperdvrp.algorithms._memso_kernels import empty_cache
from hyperdvrp.core import BENCHMARKS, SimulationConfig, Snapshot, load_instance, simulate, validate


def _run(name: str, budget: int, seed: int = 1, **params):
    return simulate_algorithm("memso", name, budget, seed, **params)


@pytest.mark.slow
@pytest.mark.parametrize("name", BENCHMARKS)
def test_every_benchmark_feasible_within_budget(name):
    inst, cfg, algo, result = _run(name, budget=3_000)
    assert validate(inst, result.schedule, cfg) == []
    assert 0 < result.evaluations <= cfg.budget
    assert algo.repairs == 0


def test_solve_validates_and_reports():
    r = solve("c50", "memso", seed=3, budget=4_000)
    assert r.algorithm == "memso"
    assert r.config.slices == 25 and r.config.cutoff == 0.5 and r.config.advance == 0.0 and r.config.dispatch == "late"
    assert r.params == MEMSOParameters().__dict__
    assert validate(load_instance("c50"), r.schedule, r.config) == []
    assert sorted(s["request"] for route in r.to_dict()["routes"] for s in route["stops"]) == list(range(1, 51))


def test_a_slice_spends_all_its_budget_but_less_than_one_iteration():
    inst = load_instance("c100")
    cfg = default_config("memso", budget=50_000)
    algo = MEMSO()
    spent = []
    optimize = algo.optimize

    def spy(snapshot):
        plan = optimize(snapshot)
        spent.append((plan.evaluations, snapshot.budget))
        return plan

    algo.optimize = spy
    simulate(inst, algo, cfg, seed=2)
    # a slice with something to plan spends all but less than one iteration of its budget
    size = algo.parameters.swarms * algo.parameters.particles
    assert max(b - e for e, b in spent[:5]) < size


def test_beats_greedy_on_c50():
    greedy = solve("c50", "greedy").total_distance
    memso = np.mean([solve("c50", "memso", seed=s, budget=150_000).total_distance for s in (1, 2)])
    assert memso < 0.9 * greedy


def test_migration_moves_the_best_into_the_next_swarm():
    rng = np.random.default_rng(0)
    X = rng.integers(0, 5, size=(6, 8))
    f = np.array([3.0, 1.0, 9.0, 7.0, 2.0, 8.0])  # swarms {0,1,2}, {3,4,5}
    swarm = multi_swarm(X, f, 2, MEMSOParameters().pso(), rng, m=5)
    assert not swarm.neighbours[:3, 3:].any() and not swarm.neighbours[3:, :3].any()
    migrate(swarm, 2)
    # best of swarm 0 (particle 1) replaced the worst of swarm 1 (particle 5), and vice versa (4 -> 2)
    assert np.array_equal(swarm.x[5], X[1]) and swarm.best_f[5] == 1.0
    assert np.array_equal(swarm.x[2], X[4]) and swarm.best_f[2] == 2.0
    assert np.array_equal(swarm.best_x[5], X[1]) and np.all(swarm.v[5] == 0)
    untouched = [0, 1, 3, 4]
    assert np.array_equal(swarm.x[untouched], X[untouched])


def test_single_swarm_does_not_migrate():
    rng = np.random.default_rng(0)
    X = rng.integers(0, 3, size=(4, 5))
    swarm = multi_swarm(X, np.arange(4.0), 1, MEMSOParameters().pso(), rng, m=3)
    migrate(swarm, 1)
    assert np.array_equal(swarm.x, X)


def test_decode_falls_back_to_cheapest_feasible_route_and_writes_back():
    # depot 0; requests 1, 2 near each other on one side, 3 on the other
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [11.0, 0.0], [-10.0, 0.0]])
    D = np.sqrt(((pts[:, None] - pts[None]) ** 2).sum(-1))
    demand = np.array([0.0, 6.0, 6.0, 6.0])
    service = np.zeros(4)
    req = np.array([1, 2, 3], dtype=np.int64)
    start = (np.zeros(3, dtype=np.int64), np.zeros(3), np.zeros(3))
    tours = np.empty((6, 5), dtype=np.int64)
    sizes = np.empty(6, dtype=np.int64)
    # capacity 12: requests 1 and 2 fit together in slot 0; request 3 asks for slot 0 too, which is full
    x = np.array([0, 0, 0], dtype=np.int64)
    cost = decode(D, demand, service, 12.0, 1e9, 0.0, req, *start, x, tours, sizes)
    assert x[0] == 0 and x[1] == 0 and x[2] in (1, 2)
    assert cost == pytest.approx(22.0 + 20.0)
    # a new request (-1) goes to the slot where it costs least: next to request 1
    x = np.array([0, -1, 1], dtype=np.int64)
    decode(D, demand, service, 12.0, 1e9, 0.0, req, *start, x, tours, sizes)
    assert x.tolist() == [0, 0, 1]
    # service 1 and a day of 22.5: requests 1 and 2 cannot share a route, request 3 shares with nobody
    x = np.array([0, 0, 0], dtype=np.int64)
    pts[2, 0] = 10.5
    D = np.sqrt(((pts[:, None] - pts[None]) ** 2).sum(-1))
    cost = decode(D, demand, np.ones(4), 100.0, 22.5, 0.0, req, *start, x, tours, sizes)
    assert x.tolist() == [0, 1, 2] and cost == pytest.approx(20.0 + 21.0 + 20.0)


def test_decode_opens_an_overflow_route_when_no_slot_fits():
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [-10.0, 0.0]])
    D = np.sqrt(((pts[:, None] - pts[None]) ** 2).sum(-1))
    req = np.array([1, 2], dtype=np.int64)
    x = np.array([0, 0], dtype=np.int64)
    tours = np.empty((3, 4), dtype=np.int64)
    sizes = np.empty(3, dtype=np.int64)
    one_slot = (np.zeros(1, dtype=np.int64), np.zeros(1), np.zeros(1))
    cost = decode(D, np.array([0.0, 6.0, 6.0]), np.zeros(3), 6.0, 1e9, 0.0, req, *one_slot, x, tours, sizes)
    assert cost == pytest.approx(40.0)
    assert x.tolist() == [0, 0]  # the overflow route has no slot to write back
    assert tours[1, : sizes[1]].tolist() == [0, 2, 0]


def test_evaluate_swarm_matches_the_plan_it_returns():
    inst = known_day("c50")
    cfg = SimulationConfig(**MEMSO.config_defaults)
    pending = np.arange(1, inst.n_requests + 1)
    snapshot = Snapshot(inst, 0.0, 0, 25, (), pending, pending, 4_000, cfg)
    algo = MEMSO()
    algo.start(inst, cfg, np.random.default_rng(1))
    plan = algo.optimize(snapshot)
    assert plan.evaluations <= 4_000
    D = inst.distances
    length = sum(path_length(D, np.array([0, *r, 0]), len(r) + 2) for r in plan.routes if r)
    req = pending[np.argsort(-D[0, pending], kind="stable")]
    slot = {r: j for j, route in enumerate(plan.routes) for r in route}
    X = np.array([[slot[r] for r in req]])
    m = len(plan.routes)
    f = evaluate_swarm(
        D, inst.demand.astype(float), inst.service.astype(float), float(inst.capacity), float(inst.day_length),
        0.0, req, np.zeros(m, dtype=np.int64), np.zeros(m), np.zeros(m), np.zeros((req.size, 0), dtype=np.int64),
        *empty_cache(1024, 16), X,
    )
    assert f[0] == pytest.approx(length, rel=1e-12)


def test_parameters_are_checked():
    with pytest.raises(ValueError):
        MEMSOParameters(swarms=0)
    with pytest.raises(ValueError):
        MEMSOParameters(turbulence=-1)
    with pytest.raises(ValueError):
        MEMSOParameters(neighbourhood=2.0)
    with pytest.raises(TypeError):
        make_algorithm("memso", nonsense=1)


@pytest.mark.parametrize("size", [2, 3, 256, 257, 700])
def test_nearest_lists_by_row_blocks_equal_the_whole_matrix_ones(size):
    """The free requests' matrix is never copied whole; the neighbour lists (ties in order) stay the same."""
    from hyperdvrp.core import generate_day

    D = generate_day(800, layout="clustered", seed=3).distance_matrix()
    req = np.sort(np.random.default_rng(size).choice(np.arange(1, 801), size=size, replace=False))
    algo = MEMSO()
    algo._D = D
    d = D[np.ix_(req, req)]
    np.fill_diagonal(d, np.inf)
    whole = np.argsort(d, axis=1, kind="stable")[:, : min(algo.parameters.neighbours, size - 1)]
    assert np.array_equal(algo._nearest(req, 0), whole)
