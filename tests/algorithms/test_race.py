"""A race: every member plans every slice on its share of the budget; the shortest plan is executed."""

from __future__ import annotations

import time
from dataclasses import replace

import pytest

from hyperdvrp.algorithms import make_algorithm
from hyperdvrp.algorithms._race import parse_members
from hyperdvrp.algorithms._routing import plan_cost
from hyperdvrp.core import load_instance, simulate, validate
from hyperdvrp.core._interface import SimulationConfig

BUDGET = 20_000


def watched_race(members: str = "2mpso+memso:swarms=2"):
    """A race whose members' snapshots and plan lengths are recorded, slice by slice."""
    race = make_algorithm("race", members=members)
    seen: list[list[tuple]] = []
    for i, member in enumerate(race.members):
        inner = member.optimize

        def watched(snapshot, inner=inner, i=i):
            plan = inner(snapshot)
            if i == 0:
                seen.append([])
            seen[-1].append((snapshot.budget, snapshot.deadline, plan_cost(snapshot, plan.routes), plan.evaluations))
            return plan

        member.optimize = watched
    return race, seen


def test_members_are_parsed_with_their_parameters():
    assert parse_members("2mpso+memso:swarms=8") == (("2mpso", {}), ("memso", {"swarms": 8}))
    assert parse_members(" 2MPSO : particles=20 + greedy ") == (("2mpso", {"particles": 20}), ("greedy", {}))


@pytest.mark.parametrize(
    "members, message",
    [
        ("2mpso", "needs two members or more"),
        ("2mpso+hgs", "hgs cannot race (HGS counts iterations"),
        ("2mpso+race", "race cannot race"),
        ("2mpso+nope", "unknown algorithm 'nope'"),
        ("2mpso+memso:swarms=0", "swarms must be at least 1, got 0"),
        ("2mpso+memso:colour=red", "memso has no parameter 'colour'"),
        ("2mpso++memso", "expected ALGORITHM[:NAME=VALUE...] joined by '+'"),
    ],
)
def test_bad_members_are_named_in_one_sentence(members, message):
    with pytest.raises(ValueError, match="members") as exc:
        make_algorithm("race", members=members)
    assert message in str(exc.value) and "\n" not in str(exc.value)


def test_the_shortest_plan_is_executed_and_the_budget_shared():
    inst = load_instance("c50")
    race, seen = watched_race()
    cfg = SimulationConfig(budget=BUDGET)
    result = simulate(inst, race, cfg, seed=2)
    validate(inst, result.schedule, cfg)
    assert len(seen) == len(race.winners) > 0
    for slice_, winner in zip(seen, race.winners, strict=True):
        budgets = [b for b, _, _, _ in slice_]
        assert budgets[0] - budgets[1] in (0, 1) and sum(budgets) == BUDGET // cfg.slices
        costs = [c for _, _, c, _ in slice_]
        assert costs[winner] == min(costs)
    # the members spent what the race reports, and both plans won some slices of this day
    assert result.evaluations == sum(e for s in seen for _, _, _, e in s)
    assert set(race.winners) == {0, 1}


def test_a_member_whose_plan_lost_starts_the_next_slice_from_the_executed_one():
    inst = load_instance("c50")
    race, _ = watched_race()
    simulate(inst, race, SimulationConfig(budget=BUDGET), seed=2)
    for i, member in enumerate(race.members):
        lost = sum(w != i for w in race.winners[:-1])
        assert lost > 0 and member.handovers == lost


def test_the_same_seed_gives_the_same_day_and_another_seed_another():
    inst = load_instance("c50")
    cfg = SimulationConfig(budget=BUDGET)
    runs = [simulate(inst, make_algorithm("race"), cfg, seed=s).schedule for s in (5, 5, 6)]
    assert runs[0] == runs[1] and runs[0] != runs[2]


def test_on_a_real_clock_each_member_gets_a_share_of_the_time_left():
    inst = load_instance("c50")
    race, seen = watched_race()
    snapshots = []
    optimize = race.optimize

    def first(snapshot):
        snapshots.append(snapshot)
        return optimize(snapshot)

    race.optimize = first
    simulate(inst, race, SimulationConfig(budget=BUDGET, slices=5), seed=2)
    seen.clear()
    deadline = time.monotonic() + 100.0
    race.optimize = optimize
    race.optimize(replace(snapshots[1], deadline=deadline))
    (_, d0, _, _), (_, d1, _, _) = seen[0]
    assert 49.0 < d0 - (deadline - 100.0) < 51.0 and d1 == pytest.approx(deadline, abs=1.0)
