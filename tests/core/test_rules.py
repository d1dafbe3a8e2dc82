"""The simulation's rules on their boundaries, on small hand-built days.

Every day here has the depot at the origin and its requests on the x axis at
integer distances, and ``T = 100`` with 4 slices (boundaries 0, 25, 50, 75),
so every time the simulator computes is an exact binary number and a rule
written with ``>`` instead of ``>=`` changes the outcome.  Each docstring
derives the expected schedule by hand.
"""

import pytest

from helpers import Scripted, day, departures, routes_of, run
from hyperdvrp.core import PlanError, SimulationConfig, simulate, validate

RULES = {"slices": 4, "cutoff": 0.5, "advance": 0.0, "dispatch": "early"}


def _valid(inst, result, **config):
    assert validate(inst, result.schedule, SimulationConfig(**{**RULES, **config})) == []


# --------------------------------------------------------------------------- reveal and cut-off


def test_reveal_exactly_on_a_slice_boundary_and_just_after():
    """a = 25 = t_1 is revealed at t_1 (ceil(25*4/100) = 1); a = 25.25 at t_2 = 50.

    Each request rides alone (early dispatch), so its vehicle leaves the depot
    at its reveal time.
    """
    inst = day([(1, 0), (2, 0)], available=[25.0, 25.25], service=[1, 1])
    result, algo = run(inst, "alone", **RULES)
    assert departures(result) == {1: 25.0, 2: 50.0}
    assert algo.news == [0, 1, 1, 0]
    _valid(inst, result)


def test_cutoff_exactly_and_zero_availability():
    """With T_co*T = 50: a = 50 is dynamic (revealed at t_2 = 50), a = 50.25 is known at t = 0,
    a = 0 is known at t = 0, and a = 12.5 is revealed at t_1 = 25 (ceil(0.5) = 1)."""
    inst = day([(1, 0), (2, 0), (3, 0), (4, 0)], available=[0.0, 12.5, 50.0, 50.25], service=[1] * 4)
    result, algo = run(inst, "alone", **RULES)
    assert departures(result) == {1: 0.0, 2: 25.0, 3: 50.0, 4: 0.0}
    assert algo.news == [2, 1, 1, 0]
    _valid(inst, result)


def test_static_day_reveals_everything_at_the_start():
    """Cut-off 0: every a_i > 0 = T_co*T, and a_i = 0, so all requests are known at t = 0."""
    inst = day([(1, 0), (2, 0)], available=[0.0, 99.0])
    result, algo = run(inst, "alone", **{**RULES, "cutoff": 0.0})
    assert departures(result) == {1: 0.0, 2: 0.0}
    assert algo.news == [2, 0, 0, 0]


# --------------------------------------------------------------------------- commitment


@pytest.mark.parametrize("advance,horizon", [(0.0, 25.0), (0.04, 29.0), (0.5, 75.0)])
@pytest.mark.parametrize("early", [0, 1])
def test_commitment_horizon(advance, horizon, early):
    """A stop is committed at slice 0 iff its vehicle leaves for it before t_1 + T_ac*T.

    Request 1 at x = 5 and request 2 at x = 8; the first slice chains [1, 2] on
    one vehicle leaving at 0, so it leaves request 1 for request 2 at
    5 + service_1 = horizon - early.  Then the algorithm puts whatever is still
    pending on a vehicle of its own.  Leaving exactly at the horizon
    (``early = 0``): request 2 is not committed and moves, the day has routes
    [1] and [2].  One unit earlier: it was committed, one route [1, 2].
    """
    assert 25.0 + advance * 100.0 == horizon  # the boundary is exact in binary
    inst = day([(5, 0), (8, 0)], service=[horizon - 5 - early, 1])
    result, _ = run(inst, "chain-then-alone", **{**RULES, "cutoff": 0.0, "advance": advance})
    assert routes_of(result) == ([[1, 2]] if early else [[1], [2]])
    assert result.schedule.routes[0].stops[0].arrival == 5.0
    if not early:
        assert result.schedule.routes[1].depart == 25.0  # re-planned at t_1, leaves at once
    _valid(inst, result, cutoff=0.0, advance=advance)


def test_last_slice_commits_everything():
    """At the last slice (t_3 = 75) every planned stop is executed, whatever the horizon.

    A request known at 0 (a = 50.25, after the cut-off), x = 10, service 5, late
    dispatch: it waits until 100 - 25 = 75, which is >= the horizons 25, 50, 75
    of slices 0-2, so only the last slice sends it: arrives at 85, back at 100.
    """
    inst = day([(10, 0)], available=[50.25], service=[5])
    result, _ = run(inst, "chain", **{**RULES, "dispatch": "late"})
    (route,) = result.schedule.routes
    assert (route.depart, route.stops[0].arrival, route.return_time) == (75.0, 85.0, 100.0)


# --------------------------------------------------------------------------- capacity and end of day


def test_route_exactly_at_capacity_and_one_over():
    """Demands 4 + 6 = capacity 10 fit one route; 4 + 6.5 is over, and the simulator refuses the plan."""
    inst = day([(1, 0), (2, 0)], demand=[4, 6], capacity=10)
    result, _ = run(inst, "chain", **{**RULES, "cutoff": 0.0})
    assert routes_of(result) == [[1, 2]] and result.schedule.routes[0].load == 10.0
    _valid(inst, result, cutoff=0.0)
    with pytest.raises(PlanError, match="infeasible.*load 10.5 of 10"):
        run(day([(1, 0), (2, 0)], demand=[4, 6.5], capacity=10), "chain", **{**RULES, "cutoff": 0.0})


def test_a_vehicle_on_the_road_carries_its_load_into_the_next_plan():
    """Request 1 (x=10, demand 6) is served at slice 0; request 2 (x=20, demand 5, a = 25) is accepted
    at t_1 (a new vehicle could take it) but chained after vehicle 0: 6 + 5 = 11 > 10, a plan refused."""
    inst = day([(10, 0), (20, 0)], available=[0.0, 25.0], demand=[6, 5], capacity=10)
    with pytest.raises(PlanError, match=r"slice 1: route 0 is infeasible \(load 11 of 10,"):
        run(inst, "chain", **RULES)


def test_route_back_exactly_at_the_end_of_the_day_and_one_later():
    """x = 10, service 80: 10 + 80 + 10 = 100 = T fits.

    Two requests at x = 10 with services 40 and 40.5 each fit alone (back at 60 and 60.5) but not
    chained: 10 + 40 + 0 + 40.5 + 10 = 100.5, a plan the simulator refuses.  A request with service
    80.5 fits no vehicle at all (back at 100.5 at best): it is rejected at its reveal, t = 0.
    """
    inst = day([(10, 0)], service=[80])
    for dispatch in ("early", "late"):  # late: the route takes the whole day, so it leaves at 0 too
        result, _ = run(inst, "chain", **{**RULES, "cutoff": 0.0, "dispatch": dispatch})
        (route,) = result.schedule.routes
        assert (route.depart, route.return_time) == (0.0, 100.0)
        _valid(inst, result, cutoff=0.0)
    with pytest.raises(PlanError, match="back at 100.5 of 100"):
        run(day([(10, 0), (10, 0)], service=[40, 40.5]), "chain", **{**RULES, "cutoff": 0.0})
    result, _ = run(day([(10, 0)], service=[80.5]), "chain", **{**RULES, "cutoff": 0.0})
    assert [(r.request, r.time) for r in result.rejected] == [(1, 0.0)] and not result.schedule.routes


def test_the_tolerance_is_inclusive():
    """The simulator's slack is SLACK = 1e-9 on the capacity and on T, inclusive.

    Capacity 10: a request of demand exactly 10, and one of 10 + SLACK, are accepted and served alone,
    each route's load that demand.  T = 100: a request at the depot with service 100 + SLACK is
    accepted (a vehicle leaving at 0 is back at 0 + 0 + 100 + SLACK + 0, the edge itself) and served
    by a vehicle back at 100 + SLACK.  (The sums are exact: 10 + SLACK and 100 + SLACK are floats the
    simulator adds nothing to.)
    """
    from hyperdvrp.core.constants import SLACK

    for demand in (10.0, 10.0 + SLACK):
        inst = day([(1, 0)], demand=[demand], capacity=10)
        result, _ = run(inst, "chain", **{**RULES, "cutoff": 0.0})
        assert not result.rejected and [r.load for r in result.schedule.routes] == [demand]
        _valid(inst, result, cutoff=0.0)
    inst = day([(0, 0)], service=[100.0 + SLACK])
    result, _ = run(inst, "chain", **{**RULES, "cutoff": 0.0})
    assert not result.rejected and [r.return_time for r in result.schedule.routes] == [100.0 + SLACK]
    _valid(inst, result, cutoff=0.0)


def test_every_route_of_a_plan_is_checked():
    """The late-day route is the second of the plan, after the empty route of the vehicle
    already out: request 1 (x=10) is committed at t_0; request 2 (x=20, service 40, revealed
    at 25) alone on a new vehicle at t_1 = 25 would be back at 25 + 20 + 40 + 20 = 105."""
    inst = day([(10, 0), (20, 0)], available=[0.0, 25.0], service=[0, 40])
    with pytest.raises(PlanError, match="slice 1: route 1 is infeasible.*back at 105 of 100"):
        run(inst, "alone", **RULES)


def test_time_adds_up_over_the_stops():
    """[1 at x=10, service 40; 2 at x=20, service 30]: 10 + 40 + 10 + 30 + 20 = 110 > 100."""
    with pytest.raises(PlanError, match="back at 110 of 100"):
        run(day([(10, 0), (20, 0)], service=[40, 30]), "chain", **{**RULES, "cutoff": 0.0})


@pytest.mark.parametrize(
    "rule,match",
    [
        ("nothing", r"^scripted at slice 0: plan must hold each pending request once \(missing \[1, 2, 3, 4, 5\], "
                    r"not pending \[\], duplicates 0\)$"),
        ("twice", r"\(missing \[\], not pending \[\], duplicates 6\)"),
        ("unknown", r"\(missing \[\], not pending \[7, 8, 9, 10, 11\], duplicates 0\)"),
        ("float", r"^scripted at slice 0: plan routes must be lists of known indices \(1\.0 is not an integer\)$"),
    ],
)
def test_a_plan_must_hold_each_pending_request_once(rule, match):
    """Six requests known at 0 (known indices 1-6): a plan of none lists the first five missing; one of each
    twice, six duplicates; all six and the six indices 7-12 past the known day, the first five of those; the
    six as floats, the first one that is not an integer."""
    with pytest.raises(PlanError, match=match):
        run(day([(k, 0) for k in range(1, 7)]), rule, **{**RULES, "cutoff": 0.0})


# --------------------------------------------------------------------------- budget


@pytest.mark.parametrize("budget,split", [(10, [3, 3, 2, 2]), (3, [1, 1, 1, 0]), (8, [2, 2, 2, 2]), (0, [0] * 4)])
def test_budget_split_remainder_to_the_first_slices(budget, split):
    """budget = 4q + r: every slice gets q, the first r one more; the day spends exactly the budget."""
    config = SimulationConfig(**{**RULES, "budget": budget})
    assert [config.slice_budget(s) for s in range(4)] == split
    result, algo = run(day([(1, 0)]), "chain", **{**RULES, "budget": budget})
    assert algo.budgets == split
    assert result.evaluations == budget


def test_one_evaluation_over_the_slice_budget_is_refused():
    """Spending the slice budget is allowed (above); one more is a protocol breach."""
    with pytest.raises(PlanError, match="spent 4 evaluations, over the slice budget 3"):
        run(day([(1, 0)]), "chain", spend=1, **{**RULES, "budget": 10})


# --------------------------------------------------------------------------- dispatch


def test_dispatch_policies():
    """Route [1 at x=10, 2 at x=20], services 10: it takes 10+10+10+10+20 = 60.

    early: leaves at 0, arrives at 10 and 30, back at 60.
    late: waits at the depot until 100 - 60 = 40.  Slice 0 (horizon 25) commits
    nothing; slice 1 (horizon 50) commits request 1 (leave 40 < 50) but not
    request 2 (leave 60); slice 2 (t = 50) finds the vehicle on the road, so it
    drives on without waiting: arrives at 70, back at 100.
    """
    inst = day([(10, 0), (20, 0)], service=[10, 10])
    expected = {"early": (0.0, [10.0, 30.0], 60.0), "late": (40.0, [50.0, 70.0], 100.0)}
    for dispatch, (depart, arrivals, back) in expected.items():
        result, _ = run(inst, "chain", **{**RULES, "cutoff": 0.0, "dispatch": dispatch})
        (route,) = result.schedule.routes
        assert (route.depart, [s.arrival for s in route.stops], route.return_time) == (depart, arrivals, back)
        assert route.distance == 40.0
        _valid(inst, result, cutoff=0.0, dispatch=dispatch)


def test_late_dispatch_recomputes_the_wait_when_a_request_joins():
    """Request 1 (x=10, service 10) known at 0; request 2 (x=20) revealed at 25.

    Slice 0 plans [1] late: it takes 30, waits until 70, nothing committed.
    Slice 1 plans [1, 2]: 10+10+10+0+20 = 50, so it waits until 50, which is the
    horizon 50: nothing committed.  Slice 2 (t = 50, horizon 75) sends it at 50:
    arrivals 60 and 80, back at 100.
    """
    inst = day([(10, 0), (20, 0)], available=[0.0, 25.0], service=[10, 0])
    result, _ = run(inst, "chain", **{**RULES, "dispatch": "late"})
    (route,) = result.schedule.routes
    assert (route.depart, [s.arrival for s in route.stops], route.return_time) == (50.0, [60.0, 80.0], 100.0)
    _valid(inst, result, dispatch="late")


def test_a_request_revealed_at_the_last_slice_is_sent_even_at_the_end_of_the_day():
    """Cut-off 0.75: a = 75 is revealed at t_3 = 75 (ceil(75 * 4 / 100) = 3), the last slice.  At the depot
    with no service its route takes 0, so late dispatch waits until 100, which is the last horizon
    (100 + 0): only the last-slice rule sends it, at 100, back at 100."""
    inst = day([(0, 0)], available=[75.0])
    result, algo = run(inst, "chain", **{**RULES, "cutoff": 0.75, "dispatch": "late"})
    assert algo.news == [0, 0, 0, 1]
    (route,) = result.schedule.routes
    assert (route.depart, route.stops[0].arrival, route.return_time) == (100.0, 100.0, 100.0)
    _valid(inst, result, cutoff=0.75, dispatch="late")


def test_the_last_slice_sends_even_a_vehicle_that_leaves_at_the_end_of_the_day():
    """A request at the depot with no service takes 0: late dispatch waits until 100 - 0 = T,
    which is >= every horizon, the last one (100 + 0) included; only the last-slice rule sends it."""
    result, _ = run(day([(0, 0)]), "chain", **{**RULES, "cutoff": 0.0, "dispatch": "late"})
    (route,) = result.schedule.routes
    assert (route.depart, route.stops[0].arrival, route.return_time) == (100.0, 100.0, 100.0)


def test_the_result_names_its_day_and_the_algorithm_gets_its_seed():
    """The seed is the only randomness: the algorithm's generator is numpy's default_rng(seed)."""
    import numpy as np

    algo, calls = Scripted(), []
    config = SimulationConfig(**{**RULES, "cutoff": 0.0})
    result = simulate(day([(3, 4)]), algo, config, seed=5, progress=lambda done, n: calls.append((done, n)))
    assert (result.instance, result.algorithm, result.seed, result.config, result.params) == (
        "hand", "scripted", 5, config, {}
    )
    assert result.total_distance == 10.0 and result.evaluations == config.budget
    assert algo.rng.random() == np.random.default_rng(5).random()
    assert calls == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert simulate(day([(3, 4)]), Scripted(), config).seed == 0  # the default seed
