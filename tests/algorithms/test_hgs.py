import pytest

from hyperdvrp.algorithms import solve
from hyperdvrp.core import BENCHMARKS, load_instance, validate


@pytest.mark.parametrize("name", BENCHMARKS[::4])
def test_hgs_schedules_are_valid(name):
    result = solve(name, "hgs", seed=1, budget=250)  # 10 iterations per slice
    assert validate(load_instance(name), result.schedule, result.config) == []
    assert 0 < result.evaluations <= 250


def test_hgs_is_reproducible_and_beats_greedy():
    a = solve("c50", "hgs", seed=4, budget=2500)
    b = solve("c50", "hgs", seed=4, budget=2500)
    assert a.schedule == b.schedule
    assert a.total_distance < solve("c50", "greedy").total_distance


def test_hgs_without_budget_is_the_warm_start():
    assert solve("c75", "hgs", budget=0).total_distance == pytest.approx(solve("c75", "greedy").total_distance)
