"""Greedy baseline: cheapest insertion of the new requests, then 2-OPT, every slice.

When the capacity bound asks for more routes than the plan has, the new
routes are first seeded with spread-out requests (see
:func:`hyperdvrp.algorithms._routing.seed_routes`); the rest are inserted farthest first.

Deterministic and fast; it spends no fitness evaluations.  It is the floor any
metaheuristic must beat and a quick way to a feasible plan.
"""

from __future__ import annotations

from ..core._interface import Algorithm, Plan, Snapshot
from ._routing import extend_plan


class Greedy(Algorithm):
    """Keep the previous slice's plan, insert the new requests where they cost least, 2-OPT."""

    name = "greedy"

    def start(self, day, config, rng) -> None:
        super().start(day, config, rng)
        self._plan: list[list[int]] = []
        self._vehicles = 0
        self._planned = -1
        self.handovers = 0

    def optimize(self, snapshot: Snapshot) -> Plan:
        if snapshot.handover(self._planned):
            self._plan, self._vehicles = [list(r) for r in snapshot.previous], len(snapshot.vehicles)
            self.handovers += 1
        routes = extend_plan(snapshot, self._plan, self._vehicles)
        self._plan, self._vehicles, self._planned = routes, len(snapshot.vehicles), snapshot.slice_index
        return Plan(routes=routes, evaluations=0)
