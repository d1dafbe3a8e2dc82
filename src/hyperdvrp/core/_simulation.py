"""The dynamic simulation: time slices, cut-off, reveal, admission, commitment, execution.

The day ``[0, T]`` is cut into ``slices`` time slices of length ``T/slices``.
Requests are submitted to a :class:`DaySimulation` between two slice
boundaries and revealed at the next one: the simulator then hands the
algorithm a :class:`~hyperdvrp.core._interface.Snapshot` of what is known and asks
for a :class:`~hyperdvrp.core._interface.Plan`.  It *commits* every planned stop
that its vehicle must leave for before ``t_{s+1} + advance*T``: a committed
stop never changes vehicle or position again, and its departure and arrival
times are fixed.  After the last slice every remaining planned stop is
executed and each vehicle returns to the depot.

A request is *admitted* when it is submitted, against the state the next
slice will plan on: it is rejected, with its reason, when its demand exceeds
the capacity, or when neither a vehicle leaving the depot at the reveal time
nor any insertion into the plan of the last slice can serve it and be back by
the end of the day.  The plan with its insertion is kept as a witness, so an
accepted request always leaves a feasible plan for the algorithm to find.

Dispatch policy (:attr:`SimulationConfig.dispatch`) decides when a vehicle
that is still at the depot leaves: ``"early"`` leaves as soon as it has a
plan; ``"late"`` waits at the depot as long as its planned route still fits
in the day, or until the plan's ``leave_by`` for it if that is earlier.
Once on the road a vehicle drives on from stop to stop; a vehicle with
nothing more to do waits at its last customer until it gets new stops or
the day ends.

:func:`simulate` plays a whole :class:`~hyperdvrp.core._instance.Instance` through
a :class:`DaySimulation`; the dispatch service drives the same class from
outside, so both give the same result for the same requests and seed.
"""

from __future__ import annotations

import math
import numbers
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ._distances import distance_matrix, leg_lengths
from ._errors import HyperdvrpError
from ._instance import Instance
from ._interface import Algorithm, ConfigError, KnownDay, Plan, SimulationConfig, Snapshot, VehicleState
from ._schedule import Rejection, Route, Schedule, Stop
from .constants import SLACK

#: what the simulator holds while it makes the known day's new matrix
_NO_DISTANCES = np.zeros((0, 0))
_NO_DISTANCES.setflags(write=False)

__all__ = [
    "SimulationConfig",
    "ConfigError",
    "PlanError",
    "DayClosedError",
    "Request",
    "Admission",
    "CommittedStop",
    "SliceReport",
    "Result",
    "DaySimulation",
    "known_at_start",
    "reveal_slices",
    "simulate",
    "submission_order",
    "instance_request",
]

#: reasons a request is refused at its reveal
REASON_CAPACITY = "its demand {demand:g} exceeds the vehicle capacity {capacity:g}"
REASON_LATE = "no vehicle can serve it and be back at the depot by the end of the day ({day:g})"


class PlanError(RuntimeError):
    """An algorithm returned a plan that breaks the protocol: a bug in the algorithm."""


class DayClosedError(HyperdvrpError):
    """An operation on a day whose last slice has been planned."""


@dataclass(frozen=True)
class Request:
    """A customer request as submitted: its id, location, demand and service time.

    ``available`` is when it arrived (kept for the record; the simulator
    reveals it at the next slice boundary).
    """

    id: int
    x: float
    y: float
    demand: float
    service: float
    available: float = 0.0


@dataclass(frozen=True)
class Admission:
    """The answer to a submitted request: accepted for ``slice``, or rejected with ``reason``."""

    request: int
    accepted: bool
    slice: int
    time: float
    reason: str = ""


@dataclass(frozen=True)
class CommittedStop:
    """A stop committed at a slice: vehicle ``vehicle`` leaves at ``depart`` and arrives at ``arrival``."""

    vehicle: int
    request: int
    depart: float
    arrival: float


@dataclass(frozen=True)
class SliceReport:
    """What planning one slice did: the stops it committed and the evaluations it spent."""

    slice: int
    time: float
    revealed: tuple[int, ...]
    committed: tuple[CommittedStop, ...]
    evaluations: int


@dataclass
class Result:
    """The outcome of one simulated day."""

    instance: str
    algorithm: str
    seed: int
    config: SimulationConfig
    schedule: Schedule
    evaluations: int
    wall_time_s: float
    params: dict = field(default_factory=dict)

    @property
    def total_distance(self) -> float:
        return self.schedule.total_distance

    @property
    def vehicles(self) -> int:
        return self.schedule.vehicles

    @property
    def rejected(self) -> tuple[Rejection, ...]:
        return self.schedule.rejected

    def to_dict(self) -> dict:
        """The JSON interface: ``instance, algorithm, seed, config, total_distance, ...``."""
        return {
            "instance": self.instance,
            "algorithm": self.algorithm,
            "seed": self.seed,
            "config": self.config.to_dict(),
            "params": self.params,
            "total_distance": self.total_distance,
            "vehicles": self.vehicles,
            "evaluations": self.evaluations,
            "wall_time_s": self.wall_time_s,
            "routes": self.schedule.to_list(),
            "rejected": [r.to_dict() for r in self.schedule.rejected],
        }


def known_at_start(instance: Instance, cutoff: float = 0.5) -> np.ndarray:
    """Boolean mask over nodes of the requests known at ``t = 0``.

    Those are the requests with ``a_i > cutoff * T`` (left over from the
    previous day, by the Kilby/Montemanni convention) and any with ``a_i == 0``.
    The depot (node 0) is never a request, so its entry is ``False``.
    """
    a = instance.available
    mask = (a == 0) | (a > cutoff * instance.day_length)
    mask[0] = False
    return mask


def reveal_slices(instance: Instance, slices: int, cutoff: float) -> np.ndarray:
    """Index of the time slice at whose start each request is revealed (node 0: 0).

    A request with ``0 < a_i <= cutoff*T`` is revealed at the first slice
    boundary ``t_s = s*T/slices`` with ``t_s >= a_i``.
    """
    a = instance.available
    s = np.array([math.ceil(x * slices / instance.day_length) for x in a], dtype=np.int64)
    s[known_at_start(instance, cutoff)] = 0
    s[0] = 0
    return s


@dataclass
class _Vehicle:
    stops: list[tuple[int, float, float]] = field(default_factory=list)  # (known index, arrival, start)
    depart: float = 0.0
    load: float = 0.0


def _route_end(
    node: int, t: float, route: Sequence[int], D: np.ndarray, service: Sequence[float] | np.ndarray
) -> float:
    """When a vehicle leaving ``node`` at time ``t`` and serving ``route`` is back at the depot."""
    for r in route:
        t += D[node, r] + service[r]
        node = r
    return t + D[node, 0]


class DaySimulation:
    """One working day in progress: requests come in, slices are planned, stops committed.

    Call :meth:`submit` for the requests known before slice ``s``, then
    :meth:`plan_slice` to reveal them and plan slice ``s``; after the last
    slice, :meth:`result` gives the executed schedule.  The algorithm sees
    only what has been revealed (see :mod:`hyperdvrp.core._interface`).

    Parameters
    ----------
    depot
        ``(x, y)`` of the depot.
    capacity, day_length
        Vehicle capacity ``Q`` and end of the day ``T``.
    algorithm
        The optimizer that plans every slice.
    config
        Simulation settings.
    seed
        Seed of the algorithm's random generator.
    name
        Name of the day, for the result.
    """

    def __init__(
        self,
        depot: tuple[float, float],
        capacity: float,
        day_length: float,
        algorithm: Algorithm,
        config: SimulationConfig | None = None,
        seed: int = 0,
        name: str = "",
    ) -> None:
        if not isinstance(algorithm, Algorithm):
            raise TypeError(f"algorithm must be an Algorithm, got {type(algorithm).__name__}")
        self.config = config or SimulationConfig()
        self.algorithm = algorithm
        self.capacity = float(capacity)
        self.day_length = float(day_length)
        self.seed = seed
        self.name = name
        self.next_slice = 0
        self.evaluations = 0
        self.wall_time_s = 0.0
        self._ids: list[int] = [0]  # known index -> request id (0: the depot)
        self._coords: list[tuple[float, float]] = [(float(depot[0]), float(depot[1]))]
        self._demand: list[float] = [0.0]
        self._service: list[float] = [0.0]
        self._reveal: list[float] = [0.0]
        self._D = _NO_DISTANCES  # the known day's matrix, made at each reveal
        self._day: KnownDay | None = None
        self._staged: list[Request] = []
        self._pending: list[int] = []  # known indices, accepted and revealed, not committed
        self._vehicles: list[_Vehicle] = []
        self._witness: list[list[Request | int]] = []  # remaining plan: vehicle tails, then new routes
        self._previous: tuple[tuple[int, ...], ...] = ()  # the last plan minus its commitments, for a handover
        self._rejected: list[Rejection] = []
        self._submitted: set[int] = set()  # request ids
        self._rng = np.random.default_rng(seed)

    # -- time ----------------------------------------------------------------------------------

    @property
    def n_slices(self) -> int:
        return self.config.slices

    @property
    def closed(self) -> bool:
        """Whether the last slice has been planned (nothing can change any more)."""
        return self.next_slice >= self.n_slices

    def slice_time(self, s: int) -> float:
        """Start ``t_s`` of slice ``s``."""
        return self.config.slice_start(s, self.day_length)

    # -- admission -------------------------------------------------------------------------------

    def submit(self, request: Request) -> Admission:
        """Admit ``request`` for the next slice, or reject it with its reason.

        Raises
        ------
        DayClosedError
            After the last slice.
        ValueError
            For an id already submitted.
        """
        if self.closed:
            raise DayClosedError(f"day {self.name!r} is closed: its last slice has been planned")
        if request.id in self._submitted:
            raise ValueError(f"request {request.id} was already submitted")
        self._submitted.add(request.id)
        s, t = self.next_slice, self.slice_time(self.next_slice)
        reason = self._refusal(request, t)
        if reason:
            self._rejected.append(Rejection(request.id, t, reason))
            return Admission(request.id, False, s, t, reason)
        self._staged.append(request)
        return Admission(request.id, True, s, t)

    def _plan_free_refusal(self, req: Request, t: float) -> str | None:
        """Why ``req`` is refused at ``t`` whatever the plan.

        ``''`` if a new vehicle serves it, ``None`` if the answer depends on the plan.
        """
        if req.demand > self.capacity + SLACK:
            return REASON_CAPACITY.format(demand=req.demand, capacity=self.capacity)
        depot = self._coords[0]
        alone = t + 2 * math.hypot(req.x - depot[0], req.y - depot[1]) + req.service
        return "" if alone <= self.day_length + SLACK else None

    def plan_free_admission(self, request: Request, s: int) -> Admission | None:
        """The answer :meth:`submit` would give ``request`` before slice ``s``, when no plan can change it.

        Demand over the capacity is always refused and a request a new
        vehicle leaving at ``t_s`` can serve is always accepted, so those are
        known before slice ``s - 1`` has been planned; ``None`` when the answer
        depends on that plan (a request only the planned routes could still
        serve).  Reads only the day's constants: safe to call while another
        thread plans a slice, which is what the real-clock service does to
        answer posts at once.
        """
        t = self.slice_time(s)
        reason = self._plan_free_refusal(request, t)
        if reason is None:
            return None
        return Admission(request.id, not reason, s, t, reason)

    def _refusal(self, req: Request, t: float) -> str:
        """Why ``req`` cannot be served from the state at ``t`` ('' if it can); updates the witness."""
        free = self._plan_free_refusal(req, t)
        if free:
            return free
        T = self.day_length
        depot = self._coords[0]
        if free == "":
            self._witness.append([req])
            return ""
        best: tuple[float, int, int] | None = None
        for k, route in enumerate(self._witness):
            node, ready, load = self._witness_origin(k, t)
            if load + sum(self._stop_demand(r) for r in route) + req.demand > self.capacity + SLACK:
                continue
            points = [self._point(node)] + [self._point(r) for r in route] + [depot]
            busy = ready + sum(self._stop_service(r) for r in route)
            legs = [math.dist(a, b) for a, b in zip(points[:-1], points[1:])]
            length = sum(legs)
            p = (req.x, req.y)
            for pos in range(len(legs)):
                delta = math.dist(points[pos], p) + math.dist(p, points[pos + 1]) - legs[pos]
                if busy + length + delta + req.service <= T + SLACK and (best is None or delta < best[0]):
                    best = (delta, k, pos)
        if best is None:
            return REASON_LATE.format(day=T)
        _, k, pos = best
        self._witness[k].insert(pos, req)
        return ""

    def _witness_origin(self, k: int, t: float) -> tuple[int, float, float]:
        if k < len(self._vehicles):
            veh = self._vehicles[k]
            last, _, start = veh.stops[-1]
            return last, max(start + self._service[last], t), veh.load
        return 0, t, 0.0

    def _point(self, r: Request | int) -> tuple[float, float]:
        return (r.x, r.y) if isinstance(r, Request) else self._coords[r]

    def _stop_demand(self, r: Request | int) -> float:
        return r.demand if isinstance(r, Request) else self._demand[r]

    def _stop_service(self, r: Request | int) -> float:
        return r.service if isinstance(r, Request) else self._service[r]

    # -- planning --------------------------------------------------------------------------------

    def _reveal_staged(self, t: float) -> list[int]:
        """Give the staged requests known indices and grow the known day."""
        new = []
        for req in self._staged:
            k = len(self._ids)
            self._ids.append(req.id)
            self._coords.append((float(req.x), float(req.y)))
            self._demand.append(float(req.demand))
            self._service.append(float(req.service))
            self._reveal.append(t)
            new.append(k)
        self._staged = []
        if new or self._day is None:
            # the old matrix goes before the new one is made: one (k+1)^2 matrix at a time (the
            # algorithms keep none past their slice: the contract test checks it)
            self._D, self._day = _NO_DISTANCES, None
            xy = np.array(self._coords, dtype=np.float64)
            D = distance_matrix(xy)
            self._D = D
            self._day = KnownDay(
                capacity=self.capacity,
                day_length=self.day_length,
                coords=xy,
                demand=np.array(self._demand),
                service=np.array(self._service),
                reveal_time=np.array(self._reveal),
                distances=D,
            )
        return new

    def _state(self, veh: _Vehicle) -> VehicleState:
        r, _, start = veh.stops[-1]
        return VehicleState(
            committed=tuple(s[0] for s in veh.stops), position=r, free_at=start + self._service[r], load=veh.load
        )

    def plan_slice(self, deadline: float | None = None) -> SliceReport:
        """Reveal the staged requests, let the algorithm plan the next slice, commit.

        Parameters
        ----------
        deadline
            A :func:`time.monotonic` time by which the algorithm should have
            answered (the real clock's slice deadline); ``None``: budget only.
        """
        if self.closed:
            raise DayClosedError(f"day {self.name!r} is closed: its last slice has been planned")
        cfg = self.config
        s = self.next_slice
        now = self.slice_time(s)
        t0 = _time.perf_counter()
        new = self._reveal_staged(now)
        self._pending.extend(new)
        assert self._day is not None
        if s == 0:
            self.algorithm.start(self._day, cfg, self._rng)
        snapshot = Snapshot(
            day=self._day,
            time=now,
            slice_index=s,
            n_slices=cfg.slices,
            vehicles=tuple(self._state(v) for v in self._vehicles),
            pending=np.array(sorted(self._pending), dtype=np.int64),
            new=np.array(new, dtype=np.int64),
            budget=cfg.slice_budget(s),
            config=cfg,
            deadline=deadline,
            previous=self._previous,
        )
        plan = self.algorithm.optimize(snapshot)
        routes, leave_by = _check_plan(snapshot, plan, self.algorithm.name)
        self.evaluations += plan.evaluations
        committed = self._commit(snapshot, routes, leave_by)
        self.next_slice += 1
        self.wall_time_s += _time.perf_counter() - t0
        return SliceReport(
            slice=s,
            time=now,
            revealed=tuple(self._ids[k] for k in new),
            committed=tuple(committed),
            evaluations=plan.evaluations,
        )

    def _commit(self, snapshot: Snapshot, routes: list[list[int]], leave_by: dict[int, float]) -> list[CommittedStop]:
        """Commit every planned stop its vehicle must leave for before the horizon; keep the rest as witness."""
        cfg = self.config
        s, now, T = snapshot.slice_index, snapshot.time, self.day_length
        D, service, demand = self._D, self._service, self._demand
        last = s == cfg.slices - 1
        horizon = self.slice_time(s + 1) + cfg.advance * T
        out: list[CommittedStop] = []
        tails: list[list[int]] = [[] for _ in self._vehicles]
        fresh: list[list[int]] = []
        done: set[int] = set()
        for i, route in enumerate(routes):
            if not route:
                continue
            if i < len(snapshot.vehicles):
                veh: _Vehicle | None = self._vehicles[i]
                st = snapshot.vehicles[i]
                node, ready = st.position, max(st.free_at, now)
            else:
                veh = None
                node, ready = 0, now
            if veh is None and cfg.dispatch == "late":
                ready = max(ready, min(T - _route_end(0, 0.0, route, D, service), leave_by.get(i, math.inf)))
            vi = i  # a new vehicle gets its index when it leaves
            k = 0
            for r in route:
                if not last and ready >= horizon:
                    break
                if veh is None:
                    veh = _Vehicle(depart=ready)
                    vi = len(self._vehicles)
                    self._vehicles.append(veh)
                    tails.append([])
                arrival = ready + D[node, r]
                veh.stops.append((r, arrival, arrival))
                veh.load += demand[r]
                done.add(r)
                out.append(CommittedStop(vi, self._ids[r], float(ready), float(arrival)))
                node, ready = r, arrival + service[r]
                k += 1
            rest = list(route[k:])
            if veh is None:
                fresh.append(rest)
            else:
                tails[vi] = rest
        self._pending = [r for r in self._pending if r not in done]
        self._previous = tuple(tuple(t) for t in [*tails, *fresh])
        self._witness = [list[Request | int](t) for t in [*tails, *fresh]]
        return out

    # -- the result --------------------------------------------------------------------------------

    def schedule(self) -> Schedule:
        """The executed schedule (complete once the day is closed), in request ids."""
        ids, xy = self._ids, np.array(self._coords, dtype=np.float64)
        routes = []
        for veh in self._vehicles:
            last_node, _, start = veh.stops[-1]
            nodes = np.array([0] + [r for r, _, _ in veh.stops] + [0], dtype=np.int64)
            legs = leg_lengths(xy, nodes[:-1], nodes[1:])
            distance = float(sum(legs))
            back = start + self._service[last_node] + legs[-1]
            routes.append(
                Route(
                    depart=float(veh.depart),
                    return_time=float(back),
                    load=float(veh.load),
                    distance=distance,
                    stops=tuple(Stop(ids[r], float(a), float(b)) for r, a, b in veh.stops),
                )
            )
        return Schedule(tuple(routes), tuple(self._rejected))

    def result(self) -> Result:
        """The outcome of the day; the day must be closed."""
        if not self.closed:
            raise HyperdvrpError(f"day {self.name!r} is not over: slice {self.next_slice} of {self.n_slices} is next")
        return Result(
            instance=self.name,
            algorithm=self.algorithm.name,
            seed=self.seed,
            config=self.config,
            schedule=self.schedule(),
            evaluations=self.evaluations,
            wall_time_s=self.wall_time_s,
            params=self.algorithm.params(),
        )

    def tentative(self) -> list[list[int]]:
        """The planned, not yet committed stops as request ids: one list per vehicle, then new vehicles' routes.

        After :meth:`plan_slice` this is the algorithm's plan minus what was
        committed; requests accepted since are in it where admission placed
        them.  The service shows it as every vehicle's tentative rest.
        """
        return [[r.id if isinstance(r, Request) else self._ids[r] for r in route] for route in self._witness]

    def request_id(self, k: int) -> int:
        """The request id of known index ``k``."""
        return self._ids[k]


def _check_plan(snapshot: Snapshot, plan: object, name: str) -> tuple[list[list[int]], dict[int, float]]:
    """The plan's routes as lists of ints and its ``leave_by``, after checking the protocol; else :class:`PlanError`."""
    where = f"{name} at slice {snapshot.slice_index}"
    if not isinstance(plan, Plan):
        raise PlanError(f"{where}: optimize() returned {type(plan).__name__}, not a Plan")
    ev = plan.evaluations
    if isinstance(ev, bool) or not isinstance(ev, numbers.Integral) or ev < 0:
        raise PlanError(f"{where}: evaluations must be a non-negative integer, got {ev!r}")
    if ev > snapshot.budget:
        raise PlanError(f"{name} spent {ev} evaluations, over the slice budget {snapshot.budget}")
    try:
        routes = [[_as_index(r) for r in route] for route in plan.routes]
    except (TypeError, ValueError) as exc:
        raise PlanError(f"{where}: plan routes must be lists of known indices ({exc})") from None
    planned = [r for route in routes for r in route]
    pending = snapshot.pending.tolist()
    if sorted(planned) != sorted(pending):
        extra = sorted(set(planned) - set(pending))
        missing = sorted(set(pending) - set(planned))
        dup = len(planned) - len(set(planned))
        raise PlanError(
            f"{where}: plan must hold each pending request once "
            f"(missing {missing[:5]}, not pending {extra[:5]}, duplicates {dup})"
        )
    day = snapshot.day
    nveh = len(snapshot.vehicles)
    for i, route in enumerate(routes):
        if not route:
            continue
        if i < nveh:
            v = snapshot.vehicles[i]
            node, t, load = v.position, max(v.free_at, snapshot.time), v.load
        else:
            node, t, load = 0, snapshot.time, 0.0
        back = _route_end(node, t, route, day.distances, day.service)
        load += float(day.demand[route].sum())
        if load > day.capacity + SLACK or back > day.day_length + SLACK:
            raise PlanError(
                f"{where}: route {i} is infeasible "
                f"(load {load:g} of {day.capacity:g}, back at {back:g} of {day.day_length:g})"
            )
    return routes, _check_leave_by(plan.leave_by, nveh, len(routes), where)


def _check_leave_by(leave_by: object, nveh: int, nroutes: int, where: str) -> dict[int, float]:
    """``Plan.leave_by`` as a dict of new routes' indices to finite times; :class:`PlanError` otherwise."""
    if not isinstance(leave_by, dict):
        raise PlanError(f"{where}: leave_by must be a dict of route index to time, got {type(leave_by).__name__}")
    out = {}
    for i, t in leave_by.items():
        if isinstance(i, bool) or not isinstance(i, numbers.Integral) or not nveh <= int(i) < nroutes:
            new = f"routes {nveh}..{nroutes - 1}" if nroutes > nveh else "the plan has none"
            raise PlanError(f"{where}: leave_by names route {i!r}, not a new vehicle's ({new})")
        if isinstance(t, bool) or not isinstance(t, numbers.Real) or not math.isfinite(t):
            raise PlanError(f"{where}: leave_by of route {i} must be a finite time, got {t!r}")
        out[int(i)] = float(t)
    return out


def _as_index(r: object) -> int:
    if isinstance(r, bool) or not isinstance(r, numbers.Integral):
        raise TypeError(f"{r!r} is not an integer")
    return int(r)


def submission_order(instance: Instance, config: SimulationConfig) -> list[list[int]]:
    """The request ids revealed at each slice, in the order they are submitted.

    Requests known at the start come in id order; later ones by
    availability time, then id -- the order an order system would post them.
    """
    reveal = reveal_slices(instance, config.slices, config.cutoff)
    a = instance.available
    out: list[list[int]] = [[] for _ in range(config.slices)]
    key = sorted(range(1, instance.n_requests + 1), key=lambda r: (reveal[r], a[r] if reveal[r] else 0.0, r))
    for r in key:
        out[int(reveal[r])].append(r)
    return out


def instance_request(instance: Instance, r: int) -> Request:
    """Request ``r`` of ``instance`` as it is submitted."""
    x, y = instance.coords[r]
    return Request(
        id=r,
        x=float(x),
        y=float(y),
        demand=float(instance.demand[r]),
        service=float(instance.service[r]),
        available=float(instance.available[r]),
    )


def simulate(
    instance: Instance,
    algorithm: Algorithm,
    config: SimulationConfig | None = None,
    seed: int = 0,
    progress: Callable[[int, int], None] | None = None,
) -> Result:
    """Simulate one working day of ``instance`` with ``algorithm`` planning every slice.

    Parameters
    ----------
    progress
        Called as ``progress(done_slices, n_slices)`` after every slice.

    Returns
    -------
    Result
        The executed schedule with evaluations and wall time.  It is not
        validated here: see :func:`hyperdvrp.core._validate.check_schedule`.
    """
    config = config or SimulationConfig()
    day = DaySimulation(
        tuple(instance.coords[0]), instance.capacity, instance.day_length, algorithm, config, seed, instance.name
    )
    for s, ids in enumerate(submission_order(instance, config)):
        for r in ids:
            day.submit(instance_request(instance, r))
        day.plan_slice()
        if progress is not None:
            progress(s + 1, config.slices)
    return day.result()
