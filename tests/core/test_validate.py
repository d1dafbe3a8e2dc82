from dataclasses import replace

import pytest

from hyperdvrp.algorithms import Greedy
from hyperdvrp.core import (
    InfeasibleScheduleError,
    Route,
    Schedule,
    SimulationConfig,
    Stop,
    check_schedule,
    load_instance,
    simulate,
    validate,
)

CFG = SimulationConfig(dispatch="early")


@pytest.fixture(scope="module")
def solved():
    inst = load_instance("c50")
    return inst, simulate(inst, Greedy(), CFG, seed=1).schedule


def _with_route(schedule, k, route):
    routes = list(schedule.routes)
    routes[k] = route
    return Schedule(tuple(routes))


def test_valid_schedule_passes(solved):
    inst, sched = solved
    assert validate(inst, sched, CFG) == []
    check_schedule(inst, sched, CFG)


def test_json_round_trip(solved):
    inst, sched = solved
    assert Schedule.from_list(sched.to_list()) == sched


def test_missing_request(solved):
    inst, sched = solved
    r = sched.routes[0]
    broken = _with_route(sched, 0, replace(r, stops=r.stops[:-1]))
    assert any("neither served nor rejected" in v for v in validate(inst, broken, CFG))


def test_request_served_twice(solved):
    inst, sched = solved
    extra = sched.routes[1].stops[0]
    r = sched.routes[0]
    broken = _with_route(sched, 0, replace(r, stops=r.stops + (extra,)))
    assert any("served twice" in v for v in validate(inst, broken, CFG))


def test_capacity(solved):
    inst, sched = solved
    r = sched.routes[0]
    heavy = replace(inst, demand=inst.demand.copy() * 0 + inst.capacity)
    assert any("more than the capacity" in v for v in validate(heavy, sched, CFG))
    assert any("reports load" in v for v in validate(inst, _with_route(sched, 0, replace(r, load=r.load + 1)), CFG))


def test_leaving_before_reveal():
    inst = load_instance("c50")
    # request 1 is revealed during the day: serve it alone, leaving at time 0
    r = next(i for i in range(1, 51) if 0 < inst.available[i] <= 0.5 * inst.day_length)
    d = float(inst.distances[0, r])
    route = Route(0.0, 2 * d + inst.service[r], inst.demand[r], 2 * d, (Stop(r, d, d),))
    msgs = validate(inst, Schedule((route,)), CFG)
    assert any(f"toward request {r}" in v and "before it is revealed" in v for v in msgs)


def test_time_travel_and_late_return(solved):
    inst, sched = solved
    r = sched.routes[0]
    s0, s1 = r.stops[0], r.stops[1]
    fast = replace(s1, arrival=s0.start, start=s0.start)
    msgs = validate(inst, _with_route(sched, 0, replace(r, stops=(s0, fast) + r.stops[2:])), CFG)
    assert any("cannot leave its previous location" in v for v in msgs)
    early_start = replace(s0, start=s0.arrival - 1)
    msgs = validate(inst, _with_route(sched, 0, replace(r, stops=(early_start,) + r.stops[1:])), CFG)
    assert any("before arriving" in v for v in msgs)
    late = replace(r, return_time=inst.day_length + 1)
    assert any("after the day ends" in v for v in validate(inst, _with_route(sched, 0, late), CFG))
    soon = replace(r, return_time=r.stops[-1].start)
    assert any("cannot be back before" in v for v in validate(inst, _with_route(sched, 0, soon), CFG))


def test_distance_must_match(solved):
    inst, sched = solved
    r = sched.routes[0]
    msgs = validate(inst, _with_route(sched, 0, replace(r, distance=r.distance - 1)), CFG)
    assert any("reports distance" in v for v in msgs)


def test_check_raises_with_all_violations(solved):
    inst, sched = solved
    r = sched.routes[0]
    broken = _with_route(sched, 0, replace(r, distance=r.distance - 1, return_time=inst.day_length + 5))
    with pytest.raises(InfeasibleScheduleError) as err:
        check_schedule(inst, broken, CFG)
    assert len(err.value.violations) == 2
    assert "and 1 more" in str(err.value)
