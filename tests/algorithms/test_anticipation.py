"""Sampled future requests (2MPSO's and HGS's): how many, where, and that none reaches a plan."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from helpers import simulate_algorithm
from hyperdvrp.algorithms import default_config, make_algorithm
from hyperdvrp.algorithms._anticipation import expected_arrivals, sampled_day
from hyperdvrp.algorithms._routing import route_cost
from hyperdvrp.core import KnownDay, generate_day, load_instance, simulate, validate
from hyperdvrp.core._distances import distance_matrix
from hyperdvrp.core.constants import SLACK


def _day(coords: np.ndarray, demand: np.ndarray | None = None, T: float = 100.0) -> KnownDay:
    """A known day with the depot first: every request known in the morning."""
    coords = np.ascontiguousarray(coords, dtype=np.float64)
    n = coords.shape[0]
    demand = np.arange(n, dtype=np.float64) if demand is None else demand
    return KnownDay(50.0, T, coords, demand, demand / 10, np.zeros(n), distance_matrix(coords))


def _two_clusters(per: int = 20, seed: int = 0) -> KnownDay:
    rng = np.random.default_rng(seed)
    xy = np.vstack([[500.0, 500.0], rng.normal(0.0, 1.0, (per, 2)), 1000.0 + rng.normal(0.0, 1.0, (per, 2))])
    return _day(xy)


def test_expected_arrivals_follow_the_known_rate_up_to_the_cutoff():
    day = _two_clusters()  # 40 requests known
    assert expected_arrivals(day, 0.0, 0.5) == pytest.approx(40.0)  # half the day brought 40: the other half as many
    assert expected_arrivals(day, 25.0, 0.5) == pytest.approx(40 * 25 / 75)
    assert expected_arrivals(day, 0.0, 0.75) == pytest.approx(40 * 3)
    assert expected_arrivals(day, 50.0, 0.5) == 0.0
    assert expected_arrivals(day, 60.0, 0.5) == 0.0
    assert expected_arrivals(day, 0.0, 0.0) == 0.0


def test_the_morning_weight_blends_the_convention_with_the_days_own_arrivals():
    """30 known in the morning and 10 revealed by t = 25, of T = 100 with the cut-off at 50."""
    day = _two_clusters()
    reveal = day.reveal_time.copy()
    reveal[-10:] = 20.0
    day = KnownDay(day.capacity, day.day_length, day.coords, day.demand, day.service, reveal, day.distances)
    assert expected_arrivals(day, 25.0, 0.5) == pytest.approx(40 * 25 / 75)  # the convention counts all 40 alike
    assert expected_arrivals(day, 25.0, 0.5, 1.0) == expected_arrivals(day, 25.0, 0.5)
    assert expected_arrivals(day, 25.0, 0.5, 0.0) == pytest.approx(10 / 25 * 25)  # 10 in 25: 10 more in 25
    assert expected_arrivals(day, 25.0, 0.5, 0.5) == pytest.approx((10 + 15) / (25 + 25) * 25)
    assert expected_arrivals(day, 0.0, 0.5, 0.0) == 0.0  # nothing seen yet: no estimate, no samples
    assert expected_arrivals(day, 50.0, 0.5, 0.0) == 0.0


def test_the_samples_follow_the_known_requests_and_leave_them_as_they_were():
    day = _two_clusters()
    out = sampled_day(day, 10.0, 0.5, 1.0, np.random.default_rng(1))
    assert out is not None
    k, n = day.n_requests, round(40 * 40 / 60)
    assert out.n_requests == k + n
    np.testing.assert_array_equal(out.coords[: k + 1], day.coords)
    np.testing.assert_array_equal(out.distances[: k + 1, : k + 1], day.distances)
    np.testing.assert_array_equal(out.distances, distance_matrix(out.coords))
    # each sample copies one known request's demand and service time...
    pairs = set(zip(day.demand[1:], day.service[1:]))
    assert all((d, s) in pairs for d, s in zip(out.demand[k + 1 :], out.service[k + 1 :]))
    assert np.all(out.reveal_time[k + 1 :] == 10.0)
    # ...and lies in a cluster of them, not in the empty square between the two
    xy = out.coords[k + 1 :]
    to_cluster = np.minimum(np.linalg.norm(xy, axis=1), np.linalg.norm(xy - 1000.0, axis=1))
    assert to_cluster.max() < 10.0
    assert 0 < (xy[:, 0] > 500).sum() < n  # from both


def test_the_same_generator_gives_the_same_samples_and_no_sample_is_none():
    day = _two_clusters()
    a = sampled_day(day, 0.0, 0.5, 0.5, np.random.default_rng(4))
    b = sampled_day(day, 0.0, 0.5, 0.5, np.random.default_rng(4))
    assert a is not None and b is not None and a.n_requests == day.n_requests + 20
    np.testing.assert_array_equal(a.coords, b.coords)
    assert sampled_day(day, 50.0, 0.5, 1.0, np.random.default_rng(4)) is None  # at the cut-off: none to come
    assert sampled_day(day, 49.9, 0.5, 0.01, np.random.default_rng(4)) is None  # rounds to none


#: algorithm -> (budget, parameters) of a quick day on c50
SAMPLING = {"2mpso": (20_000, {}), "hgs": (2_500, {"iterations": 100})}


@pytest.mark.parametrize("name", SAMPLING)
def test_plans_hold_samples_before_the_cutoff_only_and_return_known_requests(name):
    """Every plan holds exactly the pending requests (no sample), the day is valid, sampling stops at the cut-off.

    A new route that held samples asks its vehicle to leave in time for them: before late dispatch would send it.
    """
    seen: list[tuple[float, int]] = []
    inst = load_instance("c50")
    budget, params = SAMPLING[name]
    cfg = default_config(name, budget=budget)
    algo = make_algorithm(name, anticipation=1.0, **params)
    optimize = algo.optimize

    earlier = 0

    def watched(snapshot):
        nonlocal earlier
        before = algo.sampled
        plan = optimize(snapshot)
        seen.append((snapshot.time, algo.sampled - before))
        assert {r for route in plan.routes for r in route} == set(snapshot.pending.tolist())
        if algo.sampled == before:
            assert plan.leave_by == {}
        T = snapshot.day.day_length
        for i, t in plan.leave_by.items():  # new vehicles, sent off no later than late dispatch would
            route = plan.routes[i]
            assert i >= len(snapshot.vehicles) and route
            late = T - route_cost(snapshot, i, route) - snapshot.day.service[route].sum()
            assert snapshot.time - SLACK <= t <= late + SLACK
            earlier += t < late - 1.0
        return plan

    algo.optimize = watched
    result = simulate(inst, algo, cfg, seed=1)
    assert validate(inst, result.schedule, cfg) == []
    cut = cfg.cutoff * inst.day_length
    assert [t < cut for t, _ in seen] == [n > 0 for _, n in seen]  # every slice before the cut-off, none after
    assert earlier > 0  # a route with samples leaves early enough to serve them
    _, _, plain, plain_result = simulate_algorithm(name, "c50", budget, 1, **params)
    assert plain.sampled == 0 and plain_result.schedule != result.schedule
    assert "anticipation" not in plain.params() and algo.params()["anticipation"] == 1.0  # stored runs keep their key
    assert "morning_weight" not in algo.params()
    observed = make_algorithm(name, anticipation=1.0, morning_weight=0.0, **params)
    assert observed.params()["morning_weight"] == 0.0
    assert simulate(inst, observed, cfg, seed=1).schedule != result.schedule


def test_the_sampled_day_is_the_one_matrix_more_the_docs_state():
    """Traced peak of a 1,500-request day: 2MPSO about one (N+1)^2 matrix, with samples below 2.3 of them."""
    simulate(load_instance("c50"), make_algorithm("2mpso", anticipation=1.0), default_config("2mpso", budget=2_000))
    day = generate_day(1_500, seed=1)
    matrix = (day.n_requests + 1) ** 2 * 8
    peaks = []
    for share in (0.0, 1.0):
        tracemalloc.start()
        try:
            simulate(day, make_algorithm("2mpso", anticipation=share), default_config("2mpso", budget=2_000), seed=1)
            peaks.append(tracemalloc.get_traced_memory()[1] / matrix)
        finally:
            tracemalloc.stop()
    assert 1.0 < peaks[0] < 1.4
    assert 1.6 < peaks[1] < 2.3


def test_a_slice_whose_samples_take_a_known_requests_room_still_gives_a_feasible_plan():
    """Late before a cut-off of 0.9 the samples can fill the vehicles on the road that a new request needs.

    The repair on the sampled day then left that request to a new vehicle that could not be back in time,
    and the simulator refused the plan (PlanError at slice 20 on this day); now the known requests' plan
    is repaired without the samples.
    """
    from hyperdvrp.experiments._corpus import load_day

    inst = load_day("day:variant:c120:seed=4:cutoff=0.9:capacity=1")
    cfg = default_config("2mpso", budget=50_000, slices=25, advance=0.0, cutoff=0.9)
    algo = make_algorithm("2mpso", anticipation=1.0)
    result = simulate(inst, algo, cfg, seed=1)
    assert algo.sampled > 0 and algo.repairs > 0
    assert validate(inst, result.schedule, cfg) == []
