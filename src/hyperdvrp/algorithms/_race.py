"""A race: several algorithms plan every slice on shares of its budget, and the shortest plan is executed.

Each member gets ``budget // n`` of the slice's fitness evaluations (the
first ones the remainder) and, on a real clock, an equal share of the time
left, and plans the same :class:`~hyperdvrp.core.Snapshot`.  The plan with
the shortest free part (:func:`~._routing.plan_cost`) is executed; the
others are discarded, and their members start the next slice from the
executed plan (:meth:`~hyperdvrp.core.Algorithm.discard`), as an arm that
takes over within a day does.  The day's evaluations are those of one
algorithm, so a race is compared with its members at the same budget.

Members are written ``ALGORITHM[:NAME=VALUE...]`` and joined by ``+``:
``2mpso+memso:swarms=8``.  HGS counts iterations rather than the fitness
evaluations the race shares out, so it is not a member.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from ..core._interface import Algorithm, KnownDay, Plan, SimulationConfig, Snapshot
from ._param_validation import param
from ._parameters import parse_params
from ._registry import make_algorithm
from ._routing import plan_cost

__all__ = ["Race", "RaceParameters", "parse_members"]

#: algorithms a race cannot hold, and why
_REFUSED = {
    "race": "a race does not hold races",
    "hgs": "HGS counts iterations, not the fitness evaluations a race shares out",
}


def parse_members(text: str) -> tuple[tuple[str, dict], ...]:
    """``"2mpso+memso:swarms=8"`` -> ``(("2mpso", {}), ("memso", {"swarms": 8}))``, every member checked."""
    members = []
    for part in text.split("+"):
        algorithm, *items = (x.strip() for x in part.split(":"))
        algorithm = algorithm.lower()
        if not algorithm:
            raise ValueError(f"members {text!r}: expected ALGORITHM[:NAME=VALUE...] joined by '+', got {part!r}")
        if algorithm in _REFUSED:
            raise ValueError(f"members {text!r}: {algorithm} cannot race ({_REFUSED[algorithm]})")
        try:
            params = parse_params(algorithm, [i for i in items if i])
        except ValueError as exc:  # an unknown algorithm or a bad parameter, in one sentence
            raise ValueError(f"members {text!r}: {exc}") from None
        members.append((algorithm, params))
    if len(members) < 2:
        raise ValueError(f"members {text!r}: a race needs two members or more, joined by '+'")
    return tuple(members)


@dataclass(frozen=True)
class RaceParameters:
    """The members of a race."""

    members: str = param(
        "2mpso+memso",
        "the algorithms that plan every slice, each on an equal share of its budget: ALGORITHM[:NAME=VALUE...] "
        "joined by '+', such as 2mpso+memso:swarms=8; the shortest plan is executed",
    )

    def __post_init__(self) -> None:
        parse_members(self.members)


class Race(Algorithm):
    """Plan every slice with every member on its share of the budget; execute the shortest plan.

    ``winners`` holds the index of the member whose plan was executed, slice by slice;
    ``handovers`` counts the slices the race took over from another arm of a day.
    """

    name = "race"
    parameters: RaceParameters
    parameters_class = RaceParameters

    def __init__(self, **params) -> None:
        super().__init__(**params)
        self.members = [make_algorithm(name, **p) for name, p in parse_members(self.parameters.members)]
        self.winners: list[int] = []

    def start(self, day: KnownDay, config: SimulationConfig, rng: np.random.Generator) -> None:
        super().start(day, config, rng)
        for member in self.members:
            member.start(day, config, rng)
        self.winners = []
        self._planned = -1
        self.handovers = 0

    def optimize(self, snapshot: Snapshot) -> Plan:
        if snapshot.handover(self._planned):  # the members see it too, and start from the executed plan
            self.handovers += 1
        self._planned = snapshot.slice_index
        n = len(self.members)
        plans = []
        for i, member in enumerate(self.members):
            share = snapshot.budget // n + (1 if i < snapshot.budget % n else 0)
            deadline = snapshot.deadline
            if deadline is not None:  # an equal share of the time left to each member still to plan
                now = time.monotonic()
                deadline = now + max(deadline - now, 0.0) / (n - i)
            plans.append(member.optimize(replace(snapshot, budget=share, deadline=deadline)))
        costs = [plan_cost(snapshot, p.routes) for p in plans]
        best = int(np.argmin(costs))
        for i, member in enumerate(self.members):
            if i != best:
                member.discard()
        self.winners.append(best)
        chosen = plans[best]
        return Plan(chosen.routes, sum(p.evaluations for p in plans), chosen.leave_by)
