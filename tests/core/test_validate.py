from dataclasses import replace

import pytest

from helpers import day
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
    d = float(inst.distance_matrix()[0, r])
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


# --------------------------------------------------------------------------- rule by rule, on a hand-built day
#
# T = 100, 4 slices (boundaries 0, 25, 50, 75), cut-off 0.5 (50), capacity 10, every service 5:
#   request 1 at (10, 0),  a = 0      -> known at 0          demand 4
#   request 2 at (20, 0),  a = 50     -> at the cut-off: 50  demand 6
#   request 3 at (0, 10),  a = 25     -> on a boundary: 25   demand 1
#   request 4 at (0, 20),  a = 25.25  -> just after it: 50   demand 1
#   request 5 at (0, -10), a = 50.25  -> after the cut-off: 0 demand 1
# Each schedule below is inside every rule, most of them exactly on its boundary.

HAND = day(
    [(10, 0), (20, 0), (0, 10), (0, 20), (0, -10)],
    available=[0.0, 50.0, 25.0, 25.25, 50.25],
    demand=[4, 6, 1, 1, 1],
    service=[5] * 5,
    capacity=10,
)
HAND_CFG = SimulationConfig(slices=4, cutoff=0.5)
# leaves at 0; serves 1 at 10-15, waits there, leaves at 50 (reveal of 2), serves 2 at 60-65, back at 85; load 10 = c
A = Route(depart=0.0, return_time=85.0, load=10.0, distance=40.0, stops=(Stop(1, 10.0, 10.0), Stop(2, 60.0, 60.0)))
# leaves at 25 (reveal of 3); 3 at 35-40; leaves at 50 (reveal of 4); 4 at 60-65, back at 85
B = Route(depart=25.0, return_time=85.0, load=2.0, distance=40.0, stops=(Stop(3, 35.0, 35.0), Stop(4, 60.0, 60.0)))
# leaves at 0, arrives at 10, waits, serves 5 at 85-90, back exactly at T = 100
C = Route(depart=0.0, return_time=100.0, load=1.0, distance=20.0, stops=(Stop(5, 10.0, 85.0),))


def _violations(a=A, b=B, c=C, *more, inst=HAND):
    return validate(inst, Schedule((a, b, c, *more)), HAND_CFG)


def _only(violations, needle):
    assert len(violations) == 1 and needle in violations[0], violations
    return violations[0]


def test_hand_day_is_valid_on_every_boundary():
    assert _violations() == []
    assert _violations(A, B, C, Route(0.0, 0.0, 0.0, 0.0, ())) == []  # an empty route is no breach


def test_leaving_the_depot_before_the_day_starts():
    c = replace(C, depart=-0.25)
    assert _only(_violations(c=c), "route 2: its departure is negative (-0.25)")  # before the day starts


def test_unknown_request():
    for r in (0, 6):
        c = replace(C, stops=(Stop(r, 10.0, 85.0),))
        msgs = _violations(c=c)
        assert f"route 2 visits unknown request {r}" in msgs and "1 requests are neither served nor rejected: 5" in msgs


def test_served_twice():
    d = Route(0.0, 25.0, 4.0, 20.0, (Stop(1, 10.0, 10.0),))
    assert _only(_violations(A, B, C, d), "request 1 is served twice (routes 0 and 3)")


def test_never_served():
    assert _only(validate(HAND, Schedule((A, B)), HAND_CFG), "1 requests are neither served nor rejected: 5")


def test_travel_time_between_stops():
    """C leaves at 0 and arrives at 10 over a leg of 10: exact.  Leaving at 0.25 it cannot arrive at 10."""
    c = replace(C, depart=0.25)
    assert _only(_violations(c=c), "arrives at request 5 at 10, but cannot leave its previous location before 0.25")


def test_waiting_at_a_customer_then_leaving_before_a_reveal():
    """A waits at request 1 and leaves for request 2 (revealed at 50) at 50: allowed.

    Leaving at 49.75 breaks the rule although it arrives at 59.75, after the
    reveal: the rule is on the departure, not the arrival.
    """
    a = replace(A, stops=(A.stops[0], Stop(2, 59.75, 59.75)))
    assert _only(_violations(a=a), "leaves toward request 2 at 49.75, before it is revealed at 50")


def test_reveal_exactly_on_a_slice_boundary():
    """Request 3 (a = 25 = t_1) may be left for at 25 (B does); at 24.75 it is not revealed yet."""
    b = replace(B, depart=24.75, stops=(Stop(3, 34.75, 35.0), B.stops[1]))
    assert _only(_violations(b=b), "leaves toward request 3 at 24.75, before it is revealed at 25")


def test_reveal_just_after_a_slice_boundary():
    """Request 4 (a = 25.25) waits for the next boundary, 50: B leaves for it at 50, not 49.75."""
    b = replace(B, stops=(B.stops[0], Stop(4, 59.75, 60.0)))
    assert _only(_violations(b=b), "leaves toward request 4 at 49.75, before it is revealed at 50")


def test_reveal_at_and_after_the_cutoff():
    """a = 50 = T_co*T is revealed at 50 (A, above); a = 50.25 is known at 0, so C may leave for it at 0.

    With a cut-off of 0.2 (20), requests 3 (a = 25) and 4 (a = 25.25) are known
    at 0 too: leaving for them at 0 and 25 is then allowed, at 0.5 it is not.
    """
    early = Route(0.0, 30.0, 1.0, 20.0, (Stop(3, 10.0, 15.0),))
    later = Route(25.0, 85.0, 1.0, 40.0, (Stop(4, 45.0, 60.0),))
    schedule = Schedule((A, early, later, C))
    assert validate(HAND, schedule, SimulationConfig(slices=4, cutoff=0.2)) == []
    assert validate(HAND, schedule, HAND_CFG) == [
        "route 1 leaves toward request 3 at 0, before it is revealed at 25",
        "route 2 leaves toward request 4 at 25, before it is revealed at 50",
    ]


def test_service_starts_before_arrival():
    c = replace(C, stops=(Stop(5, 10.0, 9.75),), return_time=100.0)
    assert _only(_violations(c=c), "starts serving request 5 at 9.75, before arriving at 10")


def test_back_sooner_than_possible():
    c = replace(C, return_time=99.75)
    assert _only(_violations(c=c), "is back at 99.75, but cannot be back before 100")


def test_back_after_the_end_of_the_day():
    c = replace(C, stops=(Stop(5, 10.0, 85.25),), return_time=100.25)
    assert _only(_violations(c=c), "returns at 100.25, after the day ends at 100")


def test_capacity_exactly_and_over():
    """A carries 4 + 6 = 10 = c; with c = 9.75 it carries too much."""
    assert _only(_violations(inst=replace(HAND, capacity=9.75)), "route 0 carries 10, more than the capacity 9.75")


def test_reported_load_and_distance_must_match():
    assert _only(_violations(a=replace(A, load=9.75)), "reports load 9.75, but its requests total 10")
    assert _only(_violations(a=replace(A, distance=40.25)), "reports distance 40.25, recomputed 40")
    assert _only(_violations(A, B, C, Route(0.0, 0.0, 0.0, 1.0, ())), "reports distance 1, recomputed 0")


def test_a_stop_after_an_unknown_request_is_still_checked():
    c = replace(C, stops=(Stop(6, 10.0, 10.0), C.stops[0]))
    assert _violations(c=c) == ["route 2 visits unknown request 6"]


def test_every_request_missing_is_listed_up_to_ten():
    assert _only(validate(HAND, Schedule((B, C)), HAND_CFG), "2 requests are neither served nor rejected: 1, 2")
    ten, eleven = (day([(k, 0) for k in range(1, n + 1)]) for n in (10, 11))
    assert validate(ten, Schedule(()), HAND_CFG) == [
        "10 requests are neither served nor rejected: 1, 2, 3, 4, 5, 6, 7, 8, 9, 10"
    ]
    assert validate(eleven, Schedule(()), HAND_CFG) == [
        "11 requests are neither served nor rejected: 1, 2, 3, 4, 5, 6, 7, 8, 9, 10 ..."
    ]


def test_distance_tolerance_is_relative_to_the_length():
    """1e-6 of the route's length, but at least 1e-6: 2e-5 off on 40 passes, 1.5e-6 off on 0 does not."""
    assert _violations(a=replace(A, distance=40.0 + 2e-5)) == []
    off = _violations(A, B, C, Route(0.0, 0.0, 0.0, 1.5e-6, ()))
    assert _only(off, "route 3 reports distance 1.5e-06, recomputed 0")


def test_the_error_names_the_first_violation_and_counts_the_others():
    with pytest.raises(InfeasibleScheduleError) as one:
        check_schedule(HAND, Schedule((A, B)), HAND_CFG)
    assert str(one.value) == "infeasible schedule: 1 requests are neither served nor rejected: 5"
    assert one.value.violations == ["1 requests are neither served nor rejected: 5"]
    with pytest.raises(InfeasibleScheduleError) as two:
        check_schedule(HAND, Schedule((replace(A, load=9.75), B)), HAND_CFG)
    assert str(two.value) == "infeasible schedule: route 0 reports load 9.75, but its requests total 10 (and 1 more)"


# --------------------------------------------------------------------------- the tolerance's own edge

TOL = 1e-6  # VALIDATION_TOLERANCE


def test_a_schedule_exactly_one_tolerance_off_on_every_rule_passes():
    """The validator's slack of 1e-6 is inclusive, rule by rule (T = 100, capacity 10, 4 slices):

    - request 1 at the depot's location (legs of 0), demand 10 + 1e-6: the vehicle leaves at 10 and
      arrives at 10 - 1e-6 (leaving 1e-6 before it is ready), starts 1e-6 before arriving and is back
      1e-6 before it could be; its load is the capacity plus 1e-6;
    - request 2 at the depot's location, a = 25 (revealed at t_1 = 25): it leaves toward it at 25 - 1e-6;
    - request 3 at (10, 0) with service 80: back at 100 + 1e-6;
    - an empty route reporting a load and a distance of 1e-6 (both 0).
    Each value is written as the validator computes its bound, so each is exactly on it.
    """
    inst = day([(0, 0), (0, 0), (10, 0)], available=[0.0, 25.0, 0.0], demand=[10 + TOL, 0, 0],
               service=[0, 0, 80], capacity=10)
    arrival = 10.0 - TOL
    start = arrival - TOL
    one = Route(10.0, start + 0.0 + 0.0 - TOL, 10 + TOL, 0.0, (Stop(1, arrival, start),))
    two = Route(25.0 - TOL, 25.0 - TOL, 0.0, 0.0, (Stop(2, 25.0 - TOL, 25.0 - TOL),))
    three = Route(0.0, 100.0 + TOL, 0.0, 20.0, (Stop(3, 10.0, 10.0),))
    empty = Route(0.0, 0.0, TOL, TOL, ())
    assert validate(inst, Schedule((one, two, three, empty)), SimulationConfig(slices=4, cutoff=0.5)) == []


def _rejected(*rejections, inst=HAND):
    """HAND's routes A and B, request 5 (C's) left out, and these rejections."""
    return validate(inst, Schedule((A, B), tuple(rejections)), HAND_CFG)


def test_each_rejection_rule_on_the_hand_day():
    """Request 5 of HAND is at (0, -10), known at 0, service 5: a vehicle from the depot at 0 is back at
    0 + 20 + 5 = 25, so rejecting it is wrong; an unknown or repeated rejection is named, and an unknown
    one does not stop the others from being checked."""
    from hyperdvrp.core import Rejection

    wrong = ("request 5 is rejected, but a vehicle leaving the depot at its reveal time 0 could serve it and "
             "be back at 25, before the day ends at 100")
    assert _rejected(Rejection(99, 0.0, "?"), Rejection(5, 0.0, "?")) == ["rejection of unknown request 99", wrong]
    assert _rejected(Rejection(5, 0.0, "?"), Rejection(5, 0.0, "?")) == [wrong, "request 5 is rejected twice", wrong]
    # at its reveal time plus the tolerance: on time
    assert _rejected(Rejection(5, 0.0 + TOL, "?")) == [wrong]


def test_a_rejection_for_demand_needs_more_than_the_capacity_and_its_tolerance():
    """Request 5 with demand 10 (the capacity) or 10 + 1e-6 fits: rejecting it is wrong; 10.5 does not."""
    from hyperdvrp.core import Rejection

    for demand, wrong in ((10.0, True), (10 + TOL, True), (10.5, False)):
        demands = HAND.demand.copy()
        demands[5] = demand
        problems = _rejected(Rejection(5, 0.0, "?"), inst=replace(HAND, demand=demands))
        assert any("request 5 is rejected, but" in v for v in problems) == wrong, demand


def test_a_rejection_for_time_is_checked_against_a_round_trip_from_the_depot():
    """Request 5 moved to (0, -40): back at 0 + 80 + 5 = 85 <= 100, so rejecting it is wrong (three
    legs would have been 125).  Every location shifted by (50, 50): the same distances, the same verdict.
    With service 80 - 1e-6 at (0, -10) it is back at 100 - 1e-6, the edge: still wrong; with service 80,
    back exactly at 100, the validator lets the rejection stand (within its tolerance)."""
    from hyperdvrp.core import Rejection

    def rejection_is_wrong(inst):
        return any("request 5 is rejected, but" in v for v in _rejected(Rejection(5, 0.0, "?"), inst=inst))

    coords = HAND.coords.copy()
    coords[5] = (0.0, -40.0)
    assert rejection_is_wrong(replace(HAND, coords=coords))
    assert rejection_is_wrong(replace(HAND, coords=HAND.coords + 50.0))
    assert 0.0 + 2 * 10.0 + (80.0 - TOL) == 100.0 - TOL  # exactly on the edge in floating point
    for service, wrong in ((80.0 - TOL, True), (80.0, False)):
        services = HAND.service.copy()
        services[5] = service
        assert rejection_is_wrong(replace(HAND, service=services)) == wrong, service
