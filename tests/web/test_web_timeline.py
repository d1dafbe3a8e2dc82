"""The replay's timeline: commit slices recovered from a result match what the simulator did."""

import dataclasses

import pytest

from hyperdvrp.algorithms import default_config, make_algorithm, solve
from hyperdvrp.core import DaySimulation, instance_request, load_instance, submission_order
from hyperdvrp.web.timeline import ResultMismatchError, commit_slices, day_timeline


def test_commit_slice_is_the_first_whose_horizon_covers_the_departure():
    # T=100, 10 slices: horizons (s+1)*10 + advance*T
    assert commit_slices([0.0, 12.0, 29.9, 30.0], [0, 0, 0, 0], 10, 100.0, 0.0) == [0, 1, 2, 3]
    assert commit_slices([0.0, 12.0, 29.9, 30.0], [0, 0, 0, 0], 10, 100.0, 0.05) == [0, 0, 2, 2]


def test_commit_slice_waits_for_the_reveal_and_the_stop_ahead():
    assert commit_slices([5.0, 6.0], [3, 0], 10, 100.0, 0.0) == [3, 3]


def test_a_departure_on_a_boundary_stays_in_its_slice_despite_round_off():
    assert commit_slices([20.0 - 1e-12], [0], 10, 100.0, 0.0) == [2]


def test_whatever_is_left_is_committed_at_the_last_slice():
    assert commit_slices([95.0, 99.0], [0, 0], 10, 100.0, 0.0) == [9, 9]


def simulated_commit_slices(name: str, algorithm: str, **config):
    """The result of one day and the slice each stop was really committed at, from the slice reports."""
    inst = load_instance(name)
    cfg = default_config(algorithm, **config)
    day = DaySimulation(tuple(inst.coords[0]), inst.capacity, inst.day_length, make_algorithm(algorithm), cfg, 1,
                        inst.name)
    actual = {}
    for ids in submission_order(inst, cfg):
        for r in ids:
            day.submit(instance_request(inst, r))
        report = day.plan_slice()
        actual.update({c.request: report.slice for c in report.committed})
    return inst, day.result().to_dict(), actual


@pytest.mark.parametrize("name", ["c50", "tai75a"])
def test_without_advance_the_derived_slices_are_the_simulators(name):
    inst, result, actual = simulated_commit_slices(name, "greedy", advance=0.0)
    derived = {r["id"]: r["commit_slice"] for r in day_timeline(result, inst)["requests"]}
    assert derived == actual


def test_with_advance_the_derived_slice_is_never_later_than_the_real_one():
    inst, result, actual = simulated_commit_slices("c50", "greedy", advance=0.1)
    derived = {r["id"]: r["commit_slice"] for r in day_timeline(result, inst)["requests"]}
    assert set(derived) == set(actual)
    assert all(derived[r] <= actual[r] for r in actual)
    assert sum(derived[r] == actual[r] for r in actual) >= 0.9 * len(actual)


def test_every_request_lives_in_order():
    inst = load_instance("c50")
    result = solve(inst, "greedy").to_dict()
    tl = day_timeline(result, inst)
    assert [r["id"] for r in tl["requests"]] == list(range(1, 51))
    for r in tl["requests"]:
        assert r["posted"] <= r["revealed"] <= r["committed"] <= r["arrival"]
    for v, route in zip(tl["vehicles"], result["routes"]):
        assert v["stops"][0]["depart"] == route["depart"]
        legs = list(zip(v["stops"][:-1], v["stops"][1:]))
        assert all(a["start"] <= b["depart"] + 1e-9 and b["depart"] <= b["arrival"] for a, b in legs)


def test_a_rejected_request_keeps_its_reason():
    inst = load_instance("c50")
    demand = inst.demand.copy()
    demand[7] = inst.capacity + 1
    heavy = dataclasses.replace(inst, demand=demand)
    tl = day_timeline(solve(heavy, "greedy").to_dict(), heavy)
    r7 = tl["requests"][6]
    assert "capacity" in r7["reason"] and "arrival" not in r7


def test_a_result_of_another_instance_is_refused():
    result = solve("c50", "greedy").to_dict()
    with pytest.raises(ResultMismatchError, match="neither serves nor rejects"):
        day_timeline(result, load_instance("c75"))
    result["routes"][0]["stops"][0]["request"] = 51
    with pytest.raises(ResultMismatchError, match="has request 51"):
        day_timeline(result, load_instance("c50"))
    result["routes"][0]["stops"][0]["request"] = result["routes"][0]["stops"][1]["request"]
    with pytest.raises(ResultMismatchError, match="twice"):
        day_timeline(result, load_instance("c50"))
