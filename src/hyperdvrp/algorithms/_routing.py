"""Plan-level route operations shared by the algorithms: insertion, 2-OPT, repair.

These run once per slice (not per fitness evaluation), so they are plain
Python over the compiled kernels of :mod:`hyperdvrp.algorithms._kernels`.  A plan's
routes are lists of request ids; route ``i < len(snapshot.vehicles)`` starts
where vehicle ``i`` is free, the others at the depot at ``snapshot.time``.
"""

from __future__ import annotations

import numpy as np

from ..core._interface import Snapshot
from ..core.constants import ROUNDING, SLACK
from ._kernels import cheapest_insertion, insert_at, path_length, two_opt

__all__ = [
    "extend_plan",
    "plan_feasible",
    "make_feasible",
    "carry_over",
    "seed_routes",
    "routes_needed",
    "route_origin",
    "route_cost",
    "route_feasible",
    "insert_cheapest",
    "improve",
    "repair",
    "plan_cost",
]


def route_origin(snapshot: Snapshot, i: int) -> tuple[int, float, float]:
    """``(start node, earliest leave time, committed load)`` of route ``i``."""
    if i < len(snapshot.vehicles):
        v = snapshot.vehicles[i]
        return v.position, max(v.free_at, snapshot.time), v.load
    return 0, snapshot.time, 0.0


def _tour(start: int, route: list[int], extra: int = 0) -> np.ndarray:
    t = np.zeros(len(route) + 2 + extra, dtype=np.int64)
    t[0] = start
    t[1 : len(route) + 1] = route
    return t


def route_cost(snapshot: Snapshot, i: int, route: list[int]) -> float:
    """Length of the free part of route ``i``, from its start node back to the depot."""
    start, _, _ = route_origin(snapshot, i)
    return float(path_length(snapshot.day.distances, _tour(start, route), len(route) + 2))


def plan_cost(snapshot: Snapshot, routes: list[list[int]]) -> float:
    """Total length of the free parts of all routes."""
    return sum(route_cost(snapshot, i, r) for i, r in enumerate(routes))


def route_feasible(snapshot: Snapshot, i: int, route: list[int]) -> bool:
    """Whether route ``i`` keeps within the capacity and is back by the end of the day."""
    day = snapshot.day
    _, t, load = route_origin(snapshot, i)
    load += float(day.demand[route].sum())
    back = t + route_cost(snapshot, i, route) + float(day.service[route].sum())
    return load <= day.capacity + SLACK and back <= day.day_length + SLACK


def insert_cheapest(snapshot: Snapshot, routes: list[list[int]], requests) -> list[list[int]]:
    """Insert each request, in order, where it lengthens the plan least and stays feasible.

    A request that fits in no route opens a new vehicle from the depot.
    Returns new route lists; ``routes`` is not modified.
    """
    day = snapshot.day
    D = day.distances
    T, Q = float(day.day_length), float(day.capacity)
    out = [list(r) for r in routes]
    tours, sizes, busy, loads = [], [], [], []
    for i, r in enumerate(out):
        start, t, load = route_origin(snapshot, i)
        tours.append(_tour(start, r, extra=len(requests)))
        sizes.append(len(r) + 2)
        busy.append(t + route_cost(snapshot, i, r) + float(day.service[r].sum()))
        loads.append(load + float(day.demand[r].sum()))
    for req in requests:
        req = int(req)
        d, s = float(day.demand[req]), float(day.service[req])
        best, bi, bpos = np.inf, -1, -1
        for i in range(len(out)):
            if loads[i] + d > Q + SLACK:
                continue
            pos, delta = cheapest_insertion(D, tours[i], sizes[i], 1, req)
            if delta < best and busy[i] + delta + s <= T + SLACK:
                best, bi, bpos = delta, i, pos
        if bi < 0:
            out.append([])
            tours.append(_tour(0, [], extra=len(requests)))
            sizes.append(2)
            busy.append(snapshot.time)  # an empty tour [0, 0] has length 0
            loads.append(0.0)
            bi = len(out) - 1
            bpos, best = 1, D[0, req] * 2
        sizes[bi] = insert_at(tours[bi], sizes[bi], bpos, req)
        out[bi].insert(bpos - 1, req)
        busy[bi] += best + s
        loads[bi] += d
    return out


def improve(snapshot: Snapshot, routes: list[list[int]]) -> list[list[int]]:
    """2-OPT every route's free part, its start node and the depot held fixed."""
    D = snapshot.day.distances
    out = []
    for i, r in enumerate(routes):
        if len(r) < 2:
            out.append(list(r))
            continue
        start, _, _ = route_origin(snapshot, i)
        tour = _tour(start, r)
        two_opt(D, tour, 1, len(r))
        out.append(tour[1:-1].tolist())
    return out


def repair(snapshot: Snapshot, routes: list[list[int]]) -> list[list[int]]:
    """Make a plan feasible: trim infeasible routes from the end, reinsert the removed stops."""
    out = [list(r) for r in routes]
    removed: list[int] = []
    for i, r in enumerate(out):
        while r and not route_feasible(snapshot, i, r):
            removed.append(r.pop())
    return insert_cheapest(snapshot, out, removed) if removed else out


def carry_over(snapshot: Snapshot, previous: list[list[int]], previous_vehicles: int) -> list[list[int]]:
    """Align the previous slice's plan with this snapshot's vehicles.

    ``previous`` is the plan returned at the previous slice, when there were
    ``previous_vehicles`` vehicles.  Vehicle indices are stable (commitment
    only appends vehicles), so route ``i < previous_vehicles`` continues
    vehicle ``i``; a previous new route continues the vehicle that committed
    any of its requests, or stays a new route.  Only pending requests are
    kept, in their previous order.
    """
    pending = set(snapshot.pending.tolist())
    owner = {r: i for i, v in enumerate(snapshot.vehicles) for r in v.committed}
    out: list[list[int]] = [[] for _ in snapshot.vehicles]
    fresh: list[list[int]] = []
    for k, route in enumerate(previous):
        free = [r for r in route if r in pending]
        vehicle = k if k < previous_vehicles else next((owner[r] for r in route if r in owner), None)
        if vehicle is None:
            if free:
                fresh.append(free)
        else:
            out[vehicle].extend(free)
    return out + fresh


def routes_needed(snapshot: Snapshot, routes: list[list[int]]) -> int:
    """How many routes the capacity bound asks for beyond ``routes``.

    ``ceil(total load / capacity)`` over the committed loads of the existing
    vehicles and every pending request, minus the routes already there.
    """
    day = snapshot.day
    total = float(snapshot.start_loads().sum()) + float(day.demand[snapshot.pending].sum())
    return max(0, int(np.ceil(total / day.capacity - ROUNDING)) - len(routes))


def seed_routes(snapshot: Snapshot, routes: list[list[int]], requests, k: int) -> tuple[list[list[int]], list[int]]:
    """Open ``k`` new routes, each seeded with a request far from the depot and from the others.

    Cheapest insertion alone piles requests into the first routes, since
    opening a vehicle always looks dearer than a detour; seeding the routes
    the capacity needs with spread-out requests avoids that.  Returns the
    routes with the seeds appended and the requests left to insert,
    farthest from the depot first.
    """
    day = snapshot.day
    D = day.distances
    left = [int(r) for r in requests]
    out = [list(r) for r in routes]
    anchors = [0] + [r for route in out for r in route]
    alone = servable_alone(snapshot)  # only such a request may seed a route
    for _ in range(k):
        seeds = [r for r in left if alone[r]]
        if not seeds:
            break
        gap = D[np.ix_(anchors, seeds)].min(axis=0)
        pick = seeds[int(np.argmax(gap))]
        left.remove(pick)
        out.append([pick])
        anchors.append(pick)
    left.sort(key=lambda r: -D[0, r])
    return out, left


def extend_plan(snapshot: Snapshot, previous: list[list[int]], previous_vehicles: int) -> list[list[int]]:
    """The greedy continuation: carry the previous plan over, insert the new requests, 2-OPT.

    ``previous`` is the plan of the previous slice, when there were
    ``previous_vehicles`` vehicles.  It is the greedy baseline's whole slice,
    and the other algorithms' budget-free plan and warm start.
    """
    routes = repair(snapshot, carry_over(snapshot, previous, previous_vehicles))
    known = {r for route in routes for r in route}
    new = sorted(set(snapshot.pending.tolist()) - known)
    routes, new = seed_routes(snapshot, routes, new, routes_needed(snapshot, routes))
    return improve(snapshot, insert_cheapest(snapshot, routes, new))


def plan_feasible(snapshot: Snapshot, routes: list[list[int]]) -> bool:
    """Whether every route of the plan keeps within the capacity and the day."""
    return all(route_feasible(snapshot, i, r) for i, r in enumerate(routes) if r)


def make_feasible(
    snapshot: Snapshot, routes: list[list[int]], previous: list[list[int]], previous_vehicles: int
) -> tuple[list[list[int]], bool]:
    """``routes`` if feasible; else repaired; else the greedy continuation of ``previous``; else the admitted plan.

    Late in a dynamic day a request may fit only after the committed stops of
    one vehicle on the road, which trimming and reinsertion can miss; the
    greedy continuation inserts every new request where it fits, farthest
    from the depot first.  In that order a new request can lose the last
    room it had to other new ones; :func:`admitted_plan` inserts them in the
    order the simulator admitted them, unless the snapshot holds requests
    the simulator did not admit (2MPSO's samples).  Returns the plan and
    whether it had to be fixed.
    """
    if plan_feasible(snapshot, routes):
        return routes, False
    fixed = repair(snapshot, routes)
    if not plan_feasible(snapshot, fixed):
        fixed = extend_plan(snapshot, previous, previous_vehicles)
    if not plan_feasible(snapshot, fixed) and _all_admitted(snapshot):
        fixed = admitted_plan(snapshot)
    return fixed, True


def admitted_plan(snapshot: Snapshot) -> list[list[int]]:
    """The simulator's :attr:`~Snapshot.previous` with the new requests inserted in the order they were revealed.

    That is how admission placed them: on a new vehicle of its own if one
    leaving now can serve it, else where it lengthened the plan least and
    still fitted; so the plan fits and holds every request admission accepted.
    """
    alone = servable_alone(snapshot)
    routes = [list(r) for r in snapshot.previous]
    for r in snapshot.new.tolist():
        routes = [*routes, [r]] if alone[r] else insert_cheapest(snapshot, routes, [r])
    return routes


def _all_admitted(snapshot: Snapshot) -> bool:
    """Whether the pending requests are the previous plan's and the new ones (none an algorithm added)."""
    return sum(map(len, snapshot.previous)) + snapshot.new.size == snapshot.pending.size


def servable_alone(snapshot: Snapshot) -> np.ndarray:
    """Per node, whether a vehicle leaving the depot now can serve it alone and be back by the end of the day."""
    day = snapshot.day
    return snapshot.time + 2 * day.distances[0] + day.service <= day.day_length + SLACK
