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
