"""Requests that cannot be served are rejected at their reveal, with a reason, and the day goes on.

The hand-built day (``day()``): depot at (0, 0), ``T = 100``, capacity 10, 10
slices (``t_s = 10 s``), cut-off 0.5, advance 0, no service times.

- request 1 at (10, 0), demand 5, ``a = 0``: known at the start.
- request 2 at (5, 0), demand 11 > 10, ``a = 0``: rejected at 0 for its demand.
- request 3 at (40, 0), demand 1, ``a = 25``: revealed at ``ceil(2.5) = 3``,
  ``t = 30``.  A vehicle leaving the depot then is back at ``30 + 80 = 110 >
  100``.  With early dispatch vehicle 1 left at 0, served request 1 at 10 and
  waits there: from (10, 0) at 30 it is back at ``30 + 30 + 40 = 100 = T``, so
  request 3 is accepted, exactly on the end of the day.  With late dispatch
  vehicle 1 is still at the depot (it would leave at ``100 - 20 = 80``), so
  no vehicle can take request 3: rejected at 30.
- request 4 at (45, 0), demand 1, ``a = 25``: from (10, 0) at 30 back at
  ``30 + 35 + 45 = 110``; from the depot ``30 + 90 = 120``: rejected at 30 in
  both policies.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hyperdvrp.algorithms import Greedy
from hyperdvrp.core import Instance, Rejection, Schedule, SimulationConfig, simulate, validate


def day() -> Instance:
    return Instance(
        name="rejections",
        capacity=10.0,
        day_length=100.0,
        coords=np.array([[0.0, 0.0], [10.0, 0.0], [5.0, 0.0], [40.0, 0.0], [45.0, 0.0]]),
        demand=np.array([0.0, 5.0, 11.0, 1.0, 1.0]),
        service=np.zeros(5),
        available=np.array([0.0, 0.0, 0.0, 25.0, 25.0]),
    )


def config(dispatch: str) -> SimulationConfig:
    return SimulationConfig(slices=10, cutoff=0.5, advance=0.0, budget=0, dispatch=dispatch)


def run(dispatch: str):
    inst = day()
    return inst, simulate(inst, Greedy(), config(dispatch), seed=1)


def test_early_dispatch_serves_the_request_only_the_vehicle_on_the_road_can_reach():
    inst, result = run("early")
    assert [(r.request, r.time) for r in result.rejected] == [(2, 0.0), (4, 30.0)]
    assert "capacity" in result.rejected[0].reason and "end of the day" in result.rejected[1].reason
    (route,) = result.schedule.routes
    assert route.requests == [1, 3]
    assert route.stops[1].arrival == 60.0 and route.return_time == 100.0  # back exactly at T
    assert result.total_distance == 80.0  # the served requests only
    assert validate(inst, result.schedule, config("early")) == []


def test_late_dispatch_rejects_what_no_vehicle_can_reach():
    inst, result = run("late")
    assert [(r.request, r.time) for r in result.rejected] == [(2, 0.0), (3, 30.0), (4, 30.0)]
    (route,) = result.schedule.routes
    assert route.requests == [1] and route.depart == 80.0
    assert validate(inst, result.schedule, config("late")) == []


def test_result_json_lists_the_rejections():
    _, result = run("early")
    d = result.to_dict()
    assert d["rejected"] == [
        {"request": 2, "time": 0.0, "reason": result.rejected[0].reason},
        {"request": 4, "time": 30.0, "reason": result.rejected[1].reason},
    ]


@pytest.fixture
def early():
    inst, result = run("early")
    return inst, result.schedule


def _rejecting(schedule: Schedule, rejected: list[Rejection]) -> Schedule:
    return replace(schedule, rejected=tuple(rejected))


def test_validator_fails_a_request_neither_served_nor_rejected(early):
    inst, sched = early
    broken = _rejecting(sched, [r for r in sched.rejected if r.request != 4])
    assert any("neither served nor rejected: 4" in v for v in validate(inst, broken, config("early")))


def test_validator_fails_a_request_both_served_and_rejected(early):
    inst, sched = early
    broken = _rejecting(sched, [*sched.rejected, Rejection(1, 0.0, "why not")])
    assert any("both rejected and served" in v for v in validate(inst, broken, config("early")))


def test_validator_fails_a_rejection_at_the_wrong_time(early):
    inst, sched = early
    broken = _rejecting(sched, [sched.rejected[0], Rejection(4, 20.0, "late")])
    assert any("rejected at 20, but it is revealed at 30" in v for v in validate(inst, broken, config("early")))


def test_validator_fails_rejecting_a_request_a_new_vehicle_could_serve(early):
    """Request 4 moved to (20, 0): from the depot at 30 a vehicle is back at 70 <= 100."""
    inst, sched = early
    coords = inst.coords.copy()
    coords[4] = (20.0, 0.0)
    near = replace(inst, coords=coords)
    problems = validate(near, sched, config("early"))
    assert any("request 4 is rejected, but a vehicle leaving the depot" in v for v in problems)


def test_validator_accepts_a_rejection_just_outside_the_day(early):
    """Request 4 at (35.1, 0): from the depot at 30 back at 100.2 > 100, so the rejection stands."""
    inst, sched = early
    coords = inst.coords.copy()
    coords[4] = (35.1, 0.0)
    problems = validate(replace(inst, coords=coords), sched, config("early"))
    assert not any("request 4" in v for v in problems)


def test_validator_fails_a_capacity_rejection_of_a_request_that_fits(early):
    inst, sched = early
    demand = inst.demand.copy()
    demand[2] = 3.0
    problems = validate(replace(inst, demand=demand), sched, config("early"))
    assert any("request 2 is rejected, but a vehicle leaving the depot" in v for v in problems)


@pytest.mark.parametrize("cutoff", [0.8, 0.95])
def test_late_cutoffs_complete_with_rejections_and_a_valid_schedule(cutoff):
    """c50 at high cut-offs once ended in a PlanError traceback; now the day completes."""
    from hyperdvrp.algorithms import solve

    result = solve("c50", "memso", seed=1, budget=4_000, cutoff=cutoff, slices=40)
    assert result.rejected and all(r.time > 0 for r in result.rejected)
    served = {s.request for route in result.schedule.routes for s in route.stops}
    assert served.isdisjoint(r.request for r in result.rejected)
    assert len(served) + len(result.rejected) == 50


# --------------------------------------------------------------------------- the command line


@pytest.mark.parametrize("argv", [
    ["solve", "c50", "--cutoff", "0.8"],
    ["solve", "c50", "--cutoff", "0.9", "-a", "2mpso", "--budget", "4000"],
    ["solve", "c50", "--cutoff", "0.95", "-a", "hgs", "--budget", "2000"],
    ["solve", "c50", "--slices", "200", "--cutoff", "0.99", "-a", "memso", "--budget", "4000"],
])
def test_late_cutoffs_exit_0_with_one_line_of_rejections(capsys, argv):
    """These once ended in a PlanError traceback (issue: 'solve c50 --cutoff 0.8')."""
    from helpers import run_cli

    rc, out, err = run_cli(capsys, [*argv, "--no-progress"])
    assert rc == 0, err
    lines = [line for line in out.splitlines() if line.startswith("rejected")]
    assert len(lines) == 1 and "end of the day" in lines[0]
    assert "valid (checked by the independent validator)" in out


def test_a_far_customer_is_rejected_and_the_rest_served(tmp_path, c50_text, capsys):
    """Visit 3 moved 1,000 away from the depot: no vehicle can reach it and be back within 351."""
    from helpers import run_cli

    text = c50_text.replace("\n  3 52 64\n", "\n  3 1052 64\n")  # visit 3 is at location 3
    assert text != c50_text
    p = tmp_path / "far.vrp"
    p.write_text(text)
    rc, out, _ = run_cli(capsys, ["solve", str(p), "--no-progress"])
    assert rc == 0
    assert any(line.startswith("rejected        1 request: 3 ") for line in out.splitlines())


def test_a_day_where_every_service_takes_the_whole_day_is_a_file_error(tmp_path, c50_text, capsys):
    import re

    from helpers import one_line_error, run_cli

    start = c50_text.index("DURATION_SECTION")
    end = c50_text.index("DEPOT_TIME_WINDOW_SECTION")
    block = re.sub(r"(?m)^(\s*\d+) 15$", r"\1 351", c50_text[start:end])
    p = tmp_path / "long.vrp"
    p.write_text(c50_text[:start] + block + c50_text[end:])
    rc, _, err = run_cli(capsys, ["solve", str(p), "--no-progress"])
    line = one_line_error(rc, err)
    assert "every service time is at least the length of the day" in line


# --------------------------------------------------------------------------- admission into the plan, by hand
#
# DaySimulation driven directly, Scripted planning, T = 100, capacity 10, 4 slices (t_s = 25 s),
# advance 0, early dispatch.  A request submitted before slice 1 is judged at t_1 = 25; one at
# distance 40 or more is never served by a new vehicle (25 + 80 > 100), only by insertion into the
# route of a vehicle on the road.

ROAD = SimulationConfig(slices=4, cutoff=0.5, advance=0.0, budget=0, dispatch="early")


def _on_the_road(rule: str = "chain", requests=(((10, 0), 4, 20), ((20, 0), 3, 0))):
    """The day after slice 0, its ``requests`` ``((x, y), demand, service)`` submitted before it."""
    from helpers import Scripted
    from hyperdvrp.core import DaySimulation, Request

    sim = DaySimulation((0.0, 0.0), 10.0, 100.0, Scripted(rule), ROAD, seed=1, name="road")
    for i, ((x, y), demand, service) in enumerate(requests, start=1):
        assert sim.submit(Request(i, float(x), float(y), float(demand), float(service))).accepted
    sim.plan_slice()
    return sim


def _submit(sim, x, y, demand, service=0.0):
    from hyperdvrp.core import Request

    return sim.submit(Request(3, float(x), float(y), float(demand), float(service)))


def test_a_request_is_inserted_into_the_route_of_a_vehicle_on_the_road():
    """Slice 0 chains [1 at x=10 (demand 4, service 20), 2 at x=20 (demand 3)]: the vehicle arrives
    at 1 at 10 and leaves it at 30 >= t_1, so only 1 is committed; its tail is [2], load 4.

    Request 3 at x=40 before slice 1: from 1 at max(30, 25) = 30 by 2 and back, 30 + 10 + 20 = 60,
    and inserting 3 adds 30 + 20 - 10 = 40 before 2 or 20 + 40 - 20 = 40 after it: back at 100 = T
    either way, and the first cheapest place (before 2) wins.  Demand 3 makes 4 + 3 + 3 = 10, the
    capacity: accepted, and so is 3 + SLACK (the slack is inclusive); demand 4 makes 11: rejected,
    since no vehicle can serve it (none from the depot, 25 + 80 = 105).
    """
    from hyperdvrp.core.constants import SLACK

    assert _on_the_road().tentative() == [[2]]
    for demand in (3.0, 3.0 + SLACK):
        sim = _on_the_road()
        assert _submit(sim, 40, 0, demand).accepted
        assert sim.tentative() == [[3, 2]]
    sim = _on_the_road()
    admission = _submit(sim, 40, 0, 4)
    assert not admission.accepted and admission.time == 25.0 and "end of the day (100)" in admission.reason
    assert sim.tentative() == [[2]]


def test_the_insertion_that_ends_exactly_at_the_edge_of_the_slack_is_accepted():
    """As above with demand 1 and service SLACK: back at 100 + SLACK = T + SLACK, accepted."""
    from hyperdvrp.core.constants import SLACK

    sim = _on_the_road()
    assert _submit(sim, 40, 0, 1, SLACK).accepted and sim.tentative() == [[3, 2]]


def test_the_cheapest_insertion_wins_even_when_it_is_not_the_first():
    """As above, request 3 at (30, 10) with service 12 and demand 1.

    From the depot at 25: 25 + 2 sqrt(1000) + 12 = 100.25 > 100.  Before 2: sqrt(500) + sqrt(200) -
    10 = 22.36 + 14.14 - 10 = 26.50, back at 60 + 26.50 + 12 = 98.50; after 2: sqrt(200) + sqrt(1000)
    - 20 = 14.14 + 31.62 - 20 = 25.76, back at 97.76.  Both fit; the second is cheaper: [2, 3].
    """
    sim = _on_the_road()
    assert _submit(sim, 30, 10, 1, 12).accepted and sim.tentative() == [[2, 3]]


def test_a_full_vehicle_is_passed_over_for_the_next_one():
    """Slice 0 sends 1 (demand 9) and 2 (demand 1), both at x=10, alone: two vehicles waiting at x=10
    from 10, loads 9 and 1, nothing left to plan.  Request 3 at x=40, demand 2: the first vehicle
    would carry 11 > 10, the second 3, back at 25 + 30 + 40 = 95: it takes it."""
    sim = _on_the_road("alone", (((10, 0), 9, 0), ((10, 0), 1, 0)))
    assert sim.tentative() == [[], []]
    assert _submit(sim, 40, 0, 2).accepted and sim.tentative() == [[], [3]]


def test_stops_committed_together_leave_the_plan_together():
    """Slice 0 chains 1, 2, 3 at x = 5, 10, 15, service 15 at 2: arrivals 5 and 10, leaving 2 at
    25 = t_1, so 1 and 2 are committed and the tentative rest is [3]."""
    sim = _on_the_road(requests=(((5, 0), 1, 0), ((10, 0), 1, 15), ((15, 0), 1, 0)))
    assert [(c.request, c.arrival) for c in sim.schedule().routes[0].stops] == [(1, 5.0), (2, 10.0)]
    assert sim.tentative() == [[3]]
