"""Choice during the day: one algorithm per time slice, chosen by a policy from the snapshot alone.

:class:`Switching` holds several algorithms (the *members*, arms of a
portfolio) and asks a policy, at every slice, which of them plans it.  The
members hand over through the plan: a member that did not plan the previous
slice starts from :attr:`hyperdvrp.core.Snapshot.previous`, the plan the
simulator executes from (see :meth:`hyperdvrp.core.Snapshot.handover`).

All members share the day's simulation settings (slices, cut-off, advance,
dispatch) and the slice's budget, since the simulator is one; what differs
is each member's parameters.  The policy sees what the algorithms see, a
:class:`~hyperdvrp.core.Snapshot`, so the choice reads no future either.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

import numpy as np

from ..core._interface import Algorithm, KnownDay, Plan, SimulationConfig, Snapshot

__all__ = ["SlicePolicy", "Switching"]


class SlicePolicy(Protocol):
    """Which member plans a slice, from the slice's snapshot only."""

    def __call__(self, snapshot: Snapshot) -> str: ...

    def params(self) -> dict[str, Any]:
        """What defines the policy, for the results and the configuration hash."""
        ...


class Switching(Algorithm):
    """Plan each slice with the member the policy names; the members hand over through the plan.

    ``choices`` holds the member of every slice of the current day.
    """

    name = "switch"
    label = "in-day choice"

    def __init__(self, members: Mapping[str, Algorithm], policy: SlicePolicy) -> None:
        if not members:
            raise ValueError("a switching algorithm needs at least one member")
        self.parameters = None
        self.members = dict(members)
        self.policy = policy
        self.choices: list[str] = []

    def start(self, day: KnownDay, config: SimulationConfig, rng: np.random.Generator) -> None:
        """Start every member on the morning's day: each may take over at any slice."""
        super().start(day, config, rng)
        for member in self.members.values():
            member.start(day, config, rng)
        self.choices = []

    def optimize(self, snapshot: Snapshot) -> Plan:
        name = self.policy(snapshot)
        if name not in self.members:
            raise ValueError(f"the policy chose {name!r}, not a member ({', '.join(self.members)})")
        self.choices.append(name)
        return self.members[name].optimize(snapshot)

    def params(self) -> dict:
        return {
            "members": {k: {"algorithm": m.name, **m.params()} for k, m in self.members.items()},
            "policy": self.policy.params(),
        }
