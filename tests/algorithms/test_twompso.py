"""2MPSO: feasible on every benchmark, seedable, within its budget, better than greedy."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import known_day, simulate_algorithm
from hyperdvrp.algorithms import default_config, make_algorithm, solve
from hyperdvrp.algorithms.twompso import TwoMPSO, TwoMPSOParameters, capacitated_clustering
from hyperdvrp.core import BENCHMARKS, load_instance, validate
from hyperdvrp.experiments._store import config_hash


def _run(name: str, budget: int, seed: int = 1, **params):
    return simulate_algorithm("2mpso", name, budget, seed, **params)


@pytest.mark.slow
@pytest.mark.parametrize("name", BENCHMARKS)
def test_every_benchmark_feasible_within_budget(name):
    result = solve(name, "2mpso", seed=1, budget=3_000)  # raises if the validator objects
    assert validate(load_instance(name), result.schedule, result.config) == []
    assert 0 < result.evaluations <= 3_000


@pytest.mark.parametrize("name", ["c50", "f71", "tai75b", "tai150d"])
def test_repair_is_not_needed(name):
    """The best feasible particle or the greedy continuation is returned: the safety net stays unused."""
    _, _, algo, _ = _run(name, budget=20_000)
    assert algo.repairs == 0


def test_solve_validates_and_reports():
    r = solve("c50", "2mpso", seed=3, budget=4_000)
    assert r.algorithm == "2mpso"
    assert r.config.slices == 40 and r.config.advance == 0.04 and r.config.dispatch == "late"
    off = ("anticipation", "morning_weight")  # left out at their defaults, so stored runs keep their key
    assert r.params == {k: v for k, v in TwoMPSOParameters().__dict__.items() if k not in off}
    assert validate(load_instance("c50"), r.schedule, r.config) == []
    d = r.to_dict()
    assert d["evaluations"] == r.evaluations <= 4_000
    assert sorted(s["request"] for route in d["routes"] for s in route["stops"]) == list(range(1, 51))


def test_the_published_configuration_keeps_the_hash_its_stored_runs_have():
    """Stores written before ``anticipation`` existed hold 2MPSO's runs under this hash: while off, it is left out."""
    assert config_hash(default_config("2mpso").to_dict(), make_algorithm("2mpso").params()) == "bfd994afbd52d864"
    assert make_algorithm("2mpso", anticipation=1.0).params()["anticipation"] == 1.0


def test_better_than_greedy_on_c50():
    greedy = solve("c50", "greedy", seed=1, slices=40, advance=0.04)
    inst, cfg, algo, result = _run("c50", budget=100_000, seed=1)
    assert result.total_distance < 0.85 * greedy.total_distance
    assert algo.greedy_wins < cfg.slices


def test_registry_and_parameters():
    algo = make_algorithm("2mpso", particles=12, clusters=3)
    assert isinstance(algo, TwoMPSO)
    assert algo.params()["particles"] == 12 and algo.params()["clusters"] == 3
    bad_ones = (
        {"particles": 1},
        {"clusters": 0},
        {"route_share": 1.0},
        {"spare_vehicles": -1},
        {"local_share": 1.0},
        {"granular": 0},
        {"route_share": 0.5, "local_share": 0.5},
    )
    for bad in bad_ones:
        with pytest.raises(ValueError):
            TwoMPSOParameters(**bad)


def test_local_search_counts_its_moves_within_the_budget():
    """With most of the budget given to the local search, every slice still spends at most its share."""
    _, cfg, algo, result = _run("c100", budget=50_000, seed=2, local_share=0.8, phase1_iterations=10)
    assert 0 < algo.local_moves <= 0.8 * 50_000
    assert algo.local_moves < result.evaluations <= 50_000
    # by default phase 1 keeps 100 iterations (3,000 evaluations) a slice: 1,250 leave the search nothing
    _, _, algo, _ = _run("c100", budget=50_000, seed=2)
    assert algo.local_moves == 0


def test_capacitated_clustering_respects_capacity_when_it_can():
    inst = known_day("tai100a")
    req = np.arange(1, inst.n_requests + 1)
    n = int(np.ceil(inst.demand.sum() / inst.capacity)) + 1
    labels = capacitated_clustering(inst, req, np.zeros(0, dtype=np.int64), np.zeros(0), n)
    loads = np.bincount(labels, weights=inst.demand[req], minlength=n)
    assert labels.min() >= 0 and labels.max() < n
    assert (loads <= inst.capacity + 1e-9).all()
