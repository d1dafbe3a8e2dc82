import pytest

from hyperdvrp.algorithms import default_config, solve
from hyperdvrp.core import BENCHMARKS, load_instance, simulate, validate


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


def test_per_sqrt_gives_each_slice_iterations_by_the_revealed_requests():
    """round(per_sqrt * sqrt(revealed)), at least 1, at most iterations; 0 keeps iterations and the stored key."""
    from hyperdvrp.algorithms import make_algorithm

    hgs = make_algorithm("hgs", iterations=50, per_sqrt=4)
    assert [hgs.slice_iterations(n) for n in (0, 1, 9, 100, 1000)] == [1, 4, 12, 40, 50]
    assert hgs.params() == {"iterations": 50, "scale": 1000, "per_sqrt": 4}
    plain = make_algorithm("hgs", iterations=10)
    assert plain.slice_iterations(1000) == 10 and "per_sqrt" not in plain.params()
    inst = load_instance("c50")
    counted = []
    optimize = hgs.optimize

    def watched(snapshot):
        plan = optimize(snapshot)
        counted.append((snapshot.day.n_requests, snapshot.pending.size, plan.evaluations))
        return plan

    hgs.optimize = watched
    result = simulate(inst, hgs, default_config("hgs", budget=10_000), seed=1)
    assert all(ev == min(50, round(4 * n**0.5)) for n, pending, ev in counted if pending)
    assert result.evaluations == sum(ev for _, _, ev in counted) > 25 * 20
