"""Hand-built days and a scripted algorithm for the rule tests.

The scripted algorithm is the one place to port when the algorithm interface
changes (issue 10): it refers to requests only through ``snapshot.pending``,
``snapshot.new`` and ``snapshot.vehicles``, never through the instance and
never by a hard-coded request id, so it plans the same whether a snapshot
speaks in file ids or in local indices.  The days below number their requests
in reveal order, so "pending in order" means the same in both.  Tests assert
on the :class:`~hyperdvrp.schedule.Schedule`, which is in file request ids.
"""

from __future__ import annotations

import numpy as np

from hyperdvrp.algorithms.base import Algorithm
from hyperdvrp.instance import Instance
from hyperdvrp.simulation import Plan, SimulationConfig, Snapshot, simulate


def day(
    points: list[tuple[float, float]],
    *,
    available: list[float] | None = None,
    demand: list[float] | None = None,
    service: list[float] | None = None,
    capacity: float = 100.0,
    length: float = 100.0,
    depot: tuple[float, float] = (0.0, 0.0),
) -> Instance:
    """A day with the depot at ``depot`` and request ``i`` (1-based) at ``points[i-1]``.

    Defaults: every request known at the start (``a_i = 0``), demand 1, service 0.
    """
    n = len(points)

    def column(values: list[float] | None, default: float) -> np.ndarray:
        return np.array([0.0, *(values if values is not None else [default] * n)], dtype=np.float64)

    return Instance(
        name="hand",
        capacity=float(capacity),
        day_length=float(length),
        coords=np.array([depot, *points], dtype=np.float64),
        demand=column(demand, 1.0),
        service=column(service, 0.0),
        available=column(available, 0.0),
    )


class Scripted(Algorithm):
    """Plans by a fixed rule over the snapshot's pending requests, spending a fixed share of the budget.

    rule
        ``"chain"``: every pending request, in order, on one route: after the
        first vehicle on the road if there is one, else on a new vehicle.
        ``"alone"``: every pending request alone on a new vehicle.
        ``"chain-then-alone"``: ``"chain"`` at the first slice, ``"alone"`` after:
        a request still pending at the second slice moves to a vehicle of its own,
        so the schedule shows whether the first slice committed it.
        Protocol breaches: ``"nothing"`` plans no request, ``"twice"`` chains every
        pending request twice.
    spend
        Evaluations reported per slice: ``snapshot.budget + spend`` (0: exactly the budget).

    ``budgets`` and ``news`` record, per slice, the budget offered and how many
    requests were revealed.
    """

    name = "scripted"

    def __init__(self, rule: str = "chain", spend: int = 0) -> None:
        super().__init__()
        self.rule, self.spend = rule, spend
        self.budgets: list[int] = []
        self.news: list[int] = []

    def optimize(self, snapshot: Snapshot) -> Plan:
        self.budgets.append(snapshot.budget)
        self.news.append(len(snapshot.new))
        pending = [int(r) for r in snapshot.pending]
        routes: list[list[int]] = [[] for _ in snapshot.vehicles]
        rule = self.rule
        if rule == "chain-then-alone":
            rule = "chain" if snapshot.slice_index == 0 else "alone"
        if rule == "chain" and pending:
            if routes:
                routes[0] = pending
            else:
                routes.append(pending)
        elif rule == "alone":
            routes += [[r] for r in pending]
        elif rule == "twice" and pending:
            routes.append(pending + pending)
        return Plan(routes=routes, evaluations=snapshot.budget + self.spend)


def run(instance: Instance, rule: str = "chain", spend: int = 0, **config) -> tuple:
    """``(result, algorithm)`` of one simulated day with :class:`Scripted`; ``config`` as SimulationConfig."""
    algo = Scripted(rule, spend)
    cfg = SimulationConfig(**config)
    return simulate(instance, algo, cfg, seed=0), algo


def departures(result) -> dict[int, float]:
    """Request id -> when its vehicle left the depot, for days of single-stop routes."""
    return {s.request: r.depart for r in result.schedule.routes for s in r.stops}


def routes_of(result) -> list[list[int]]:
    """The served requests of every route, in file request ids."""
    return [r.requests for r in result.schedule.routes]
