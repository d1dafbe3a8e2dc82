"""2MPSO: the Two-Phase Multi-Swarm Particle Swarm Optimization of Okulewicz & Mańdziuk.

At every time slice the frozen static VRP (the requests revealed and not yet
committed, the vehicles where their committed stops leave them) is optimized
in two phases, as in Okulewicz & Mańdziuk (2014, 2017):

Phase 1, division of the requests (one continuous swarm)
    A particle is ``k`` cluster centres for each of ``m̂`` vehicles, flattened
    into a vector of ``R^(2·k·m̂)``.  Each pending request goes to the vehicle
    of its nearest centre; each vehicle's requests are then ordered (cheapest
    insertion after the vehicle's committed stops) and improved by 2-OPT and
    Or-opt.  The fitness is the total length of the free parts of the routes
    plus penalties for load over the capacity and for returning after the
    end of the day.  The whole swarm is decoded and evaluated by one compiled
    call, :func:`_evaluate_centres`.
Local search of the chosen plan
    The better of the swarm's best feasible particle and the greedy
    continuation is improved by a granular local search
    (:func:`~hyperdvrp.algorithms.twompso._local.improve_plan`: each request
    tries relocating next to, swapping with and exchanging route tails with
    its ``granular`` nearest pending requests, and 2-OPT within its route,
    best improving move first), on :attr:`TwoMPSOParameters.local_share` of
    the slice's budget (capped at ``local_sweeps`` sweeps of its moves, the
    rest going to phase 1); every move evaluated counts as one evaluation.
    Requests the last slice's search left at a local optimum, in routes that
    have not changed since, are not examined again.  The search goes round
    the requests in route order; one that its budget stops resumes in the
    next slice at the position where it stopped, so that a budget smaller
    than a sweep does not leave the same routes unexamined in every slice.
Phase 2, order of the requests (one swarm per vehicle)
    A particle is a vector of request ranks (random keys) for one vehicle's
    requests; sorting it gives the route, whose length (plus a lateness
    penalty) is the fitness.  The route the local search left is one
    particle, so phase 2 never returns a longer route.

``m̂``, the number of vehicles (slots) in a particle: the existing vehicles
that can still take a pending request, plus the new routes the greedy
continuation of the previous plan uses (never fewer than the capacity bound
``ceil(total load / capacity)`` asks for), plus
:attr:`TwoMPSOParameters.spare_vehicles` empty slots that let the swarm open
another vehicle.  A slot for a vehicle with committed stops keeps that
vehicle's identity from slice to slice: its route starts where the vehicle is
free, with its committed load, and its centres are carried over; a new slot
starts at the depot at the current time.

Initial swarm and knowledge transfer: (1) the previous slice's best centres,
re-aligned with the vehicles (a new route of the previous plan that got
committed becomes that vehicle's slot, one still uncommitted stays a new
slot), with a new random centre for every slot more vehicles look necessary
for; (2) the centres of the greedy continuation of the previous plan
(previous routes, new requests inserted where cheapest, 2-OPT); (3) the
centres of the capacitated clustering heuristic
(:func:`capacitated_clustering`); the rest of the swarm are Gaussian
perturbations of these three.  The new routes of (2) and (3) are matched to
the new slots of (1) by the Hungarian method on their centroids, so that a
slot means the same region in every particle (the label-switching problem of
clustering swarms).

The plan improved by the local search is the better of the best *feasible*
particle and the greedy continuation; both count against the budget (the
greedy continuation is one evaluation).  Should it still be infeasible, it goes through
:func:`hyperdvrp.algorithms._routing.repair` and :attr:`TwoMPSO.repairs` counts it; with
the best feasible particle kept apart from the swarm's (possibly penalized)
best, this never happened on the 21 benchmarks.  With a zero budget a slice
is planned by the greedy continuation alone.

Anticipation (off by default): before the cut-off a slice can plan the
known requests together with sampled future ones
(:attr:`TwoMPSOParameters.anticipation`, :mod:`.._anticipation`), as
Okulewicz & Mańdziuk (2015, "A Monte Carlo approach") plan with artificial
requests; the samples never reach the plan, but a new vehicle whose route
held some leaves the depot in time to serve them (:attr:`Plan.leave_by`).

Measurements, the departures from the papers and how the defaults were chosen:
``docs/algorithms/twompso.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ...core._interface import Algorithm, KnownDay, Plan, SimulationConfig, Snapshot
from ...core.constants import MIN_IMPROVEMENT, SLACK
from .._anticipation import (
    anticipation_param,
    drop_samples,
    morning_weight_param,
    with_samples,
    without_sampling_defaults,
)
from .._param_validation import Interval, check_ranges, param
from .._pso import PSOParameters, Swarm
from .._routing import extend_plan, make_feasible, plan_feasible, route_cost, route_origin, routes_needed
from ._clustering import _angle_order, _chunk_means, capacitated_clustering
from ._kernels import _decode, _evaluate_centres, _evaluate_ranks, _route_cache, _zobrist_keys, route_scratch
from ._local import MOVES_PER_PAIR, granular_neighbours, improve_plan
from ._nearest import TILE, make_tiles, tile_scratch
from ._sort import sort_scratch

__all__ = ["TwoMPSOParameters", "TwoMPSO"]


@dataclass(frozen=True)
class TwoMPSOParameters:
    """Parameters of 2MPSO; each field says what it is, and ``docs/algorithms/twompso.md`` how it was set."""

    particles: int = param(30, "phase 1 swarm size", Interval(2))
    clusters: int = param(2, "k, cluster centres per vehicle", Interval(1))
    inertia: float = param(0.63, "PSO coefficient w, for both phases")
    c1: float = param(2.2, "PSO coefficient c1 (attraction to the own best), for both phases")
    c2: float = param(0.6, "PSO coefficient c2 (attraction to the neighbourhood's best), for both phases")
    neighbourhood: float = param(
        0.5, "P, the probability that a particle sees another, for both phases", Interval(0, 1)
    )
    velocity_clamp: float = param(
        0.3,
        "largest phase 1 step per coordinate, as a fraction of the extent of the instance's coordinates",
        Interval(0, None, "neither"),
    )
    spread: float = param(
        0.1,
        "standard deviation of the perturbations that fill the initial swarm (and of its initial velocities), "
        "as a fraction of that extent",
        Interval(0),
    )
    spare_vehicles: int = param(1, "empty slots added to m-hat beyond the vehicles the greedy plan uses", Interval(0))
    route_particles: int = param(10, "swarm size of each phase 2 (route) swarm", Interval(2))
    route_share: float = param(0.05, "share of each slice's budget spent in phase 2", Interval(0, 1, "left"))
    local_share: float = param(
        0.8,
        "share of each slice's budget for the granular local search of the chosen plan (one evaluation per move "
        "evaluated); what it leaves goes to phase 2",
        Interval(0, 1, "left"),
    )
    granular: int = param(10, "neighbours of a request the local search tries its moves with", Interval(1))
    phase1_iterations: int = param(
        100,
        "phase 1 keeps the budget of at least this many iterations of its swarm in each slice; the local search "
        "gets its share of the rest (none when the slice's budget is smaller)",
        Interval(0),
    )
    local_sweeps: float = param(
        2.0,
        "the local search's share is capped at this many sweeps of its moves over the pending requests, so that on "
        "small days phase 1 keeps what the search would not use",
        Interval(0),
    )
    capacity_aware: bool = param(
        True,
        "assign requests by regret to the nearest centre with room; false is the papers' plain nearest centre "
        "(capacity left to the penalty)",
    )
    or_opt: bool = param(True, "improve phase 1 routes by Or-opt as well as 2-OPT")
    capacity_penalty: float = param(
        3.0,
        "penalty per unit of load over capacity, in units of the mean depot-request-depot round trip per "
        "capacity: overloading a vehicle by a full truckload costs this many dedicated trips",
        Interval(0),
    )
    time_penalty: float = param(
        3.0,
        "penalty per time unit of returning after the end of the day (travel time equals distance, so this "
        "many distance units)",
        Interval(0),
    )
    anticipation: float = anticipation_param("the papers' 2MPSO")
    morning_weight: float = morning_weight_param()

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.route_share + self.local_share >= 1.0:
            raise ValueError(
                f"route_share + local_share must be below 1 (phase 1 needs a share), got "
                f"{self.route_share} + {self.local_share}"
            )

    def pso(self, velocity_clamp: float | None) -> PSOParameters:
        return PSOParameters(self.inertia, self.c1, self.c2, self.neighbourhood, velocity_clamp)


# ----------------------------------------------------------------------------------------------
# compiled kernels


def _plan_length(snapshot: Snapshot, routes: list[list[int]], vehicles: list[int], fresh: list[list[int]]) -> float:
    """Length of the greedy continuation (vehicle routes, then new ones): one fitness evaluation."""
    nveh = len(snapshot.vehicles)
    return sum(route_cost(snapshot, i, r) for i, r in zip(vehicles, routes)) + sum(
        route_cost(snapshot, nveh, r) for r in fresh
    )


class TwoMPSO(Algorithm):
    """2MPSO of Okulewicz & Mańdziuk: cluster-centre PSO, then a route PSO per vehicle.

    Attributes
    ----------
    repairs
        How many slices of the day returned a plan that needed
        :func:`hyperdvrp.algorithms._routing.repair` (a penalized particle won).
    greedy_wins
        How many slices the greedy continuation beat or tied the swarm's best
        feasible particle (mostly after the cut-off, when no request is new
        and the carried plan is already the best the swarm finds).
    local_moves
        How many moves the local search evaluated over the day (each one
        evaluation of the budget).
    sampled
        How many sampled future requests the day's slices planned with
        (:attr:`TwoMPSOParameters.anticipation`).
    """

    name = "2mpso"
    label = "2MPSO"
    column = "twompso"
    parameters: TwoMPSOParameters
    config_defaults = {"slices": 40, "advance": 0.04, "dispatch": "late"}
    parameters_class = TwoMPSOParameters

    def start(self, day: KnownDay, config: SimulationConfig, rng: np.random.Generator) -> None:
        super().start(day, config, rng)
        self._pen_t = self.parameters.time_penalty
        self._zobrist = np.zeros((0, 2), dtype=np.int64)
        self._plan: list[list[int]] = []
        self._vehicles = 0
        self._centres: list[np.ndarray | None] = []
        self._planned = -1
        # the last plan's successor of each request (0: the depot), (start, first request) of each route,
        # and the requests the local search left settled (see improve_plan)
        self._succ: dict[int, int] = {}
        self._heads: set[tuple[int, int]] = set()
        self._settled: set[int] = set()
        self._settled_now: set[int] = set()
        self._cursor = 0
        self.repairs = 0
        self.greedy_wins = 0
        self.handovers = 0
        self.local_moves = 0
        self.sampled = 0

    def params(self) -> dict:
        """The parameters, without ``anticipation`` while off, ``morning_weight`` at 1: stored runs keep their hash."""
        return without_sampling_defaults(super().params())

    # -- slices ----------------------------------------------------------------------------

    def _know(self, day: KnownDay) -> None:
        """Take this slice's arrays, and the scales of the search from what has been revealed.

        The search box is the bounding box of the depot and the revealed
        requests; the capacity penalty is scaled by their mean round trip.
        """
        self._day = day
        self._D = day.distances
        self._xy = np.ascontiguousarray(day.coords, dtype=np.float64)
        self._demand = np.ascontiguousarray(day.demand, dtype=np.float64)
        self._service = np.ascontiguousarray(day.service, dtype=np.float64)
        self._lo = self._xy.min(axis=0)
        self._hi = self._xy.max(axis=0)
        self._extent = float((self._hi - self._lo).max())
        trip = 2.0 * float(self._D[0, 1:].mean()) if day.n_requests else 1.0
        self._pen_q = self.parameters.capacity_penalty * trip / float(day.capacity)
        if self._zobrist.shape[0] < day.n_requests + 1:
            self._zobrist = _zobrist_keys(day.n_requests + 1)

    def optimize(self, snapshot: Snapshot) -> Plan:
        """Plan one time slice, with sampled future requests before the cut-off if asked.

        With :attr:`TwoMPSOParameters.anticipation` above 0 the samples of
        :func:`~.._anticipation.sampled_day` are planned like known requests,
        then left out of the plan and of what the next slice carries: their
        routes keep room where requests are expected, and a new vehicle whose
        route holds samples leaves the depot in time to serve them too
        (:attr:`Plan.leave_by`).
        """
        self._known, self._given = snapshot.day.n_requests, snapshot
        snapshot = with_samples(snapshot, self.parameters.anticipation, self.rng, self.parameters.morning_weight)
        self.sampled += snapshot.day.n_requests - self._known
        return self._optimize(snapshot)

    def _optimize(self, snapshot: Snapshot) -> Plan:
        """Plan one time slice: phase 1 over the division, phase 2 over each route's order."""
        self._know(snapshot.day)
        self._snapshot = snapshot
        self._settled_now = set()
        nveh = len(snapshot.vehicles)
        if snapshot.handover(self._planned):  # another arm planned the last slice: its plan, no centres
            self._plan, self._vehicles = [list(r) for r in snapshot.previous], nveh
            self._centres = [None] * len(self._plan)
            self._succ, self._heads, self._settled = {}, set(), set()  # nothing the search settled holds
            self.handovers += 1
        baseline = extend_plan(snapshot, self._plan, self._vehicles)
        if snapshot.pending.size == 0:
            return self._finish(snapshot, [[] for _ in range(nveh)], [None] * nveh, 0)
        if snapshot.budget < 2:
            centres = [self._route_centres(snapshot, i, r) if r or i < nveh else None for i, r in enumerate(baseline)]
            return self._finish(snapshot, baseline, centres, 0)

        p = self.parameters
        open_v = self._open_vehicles(snapshot, baseline)
        base_fresh = [r for r in baseline[nveh:] if r]
        n_new = max(len(base_fresh), routes_needed(snapshot, baseline[:nveh])) + p.spare_vehicles
        n_new = max(n_new, 0 if open_v else 1)
        m = len(open_v) + n_new
        vehicles = [snapshot.vehicles[i] for i in open_v]
        start = np.array([v.position for v in vehicles] + [0] * n_new, dtype=np.int64)
        ready = np.array([max(v.free_at, snapshot.time) for v in vehicles] + [snapshot.time] * n_new)
        load0 = np.array([v.load for v in vehicles] + [0.0] * n_new)
        req = snapshot.pending.astype(np.int64)
        args = (
            self._D,
            self._xy,
            req,
            np.argsort(-self._D[0, req], kind="stable").astype(np.int64),
            start,
            ready,
            load0,
            self._demand,
            self._service,
            float(self._day.capacity),
            float(self._day.day_length),
            p.clusters,
            self._pen_q,
            self._pen_t,
            p.capacity_aware,
            p.or_opt,
            self._zobrist,
            _route_cache(),
        )

        # the three seeds of the swarm, slot-aligned with the transferred centres
        carried_v, carried_fresh = self._carried_centres(snapshot)
        fresh = carried_fresh[:n_new]
        fresh += [self._random_centres(snapshot) for _ in range(n_new - len(fresh))]
        carry = np.array([carried_v.get(i, self._route_centres(snapshot, i, baseline[i])) for i in open_v] + fresh)
        base, base_slots = self._encode(carry, [baseline[i] for i in open_v], base_fresh, ordered=True)
        nv = len(open_v)
        labels = capacitated_clustering(self._day, req, start[:nv], self._day.capacity - load0[:nv], n_new)
        groups = [req[labels == j] for j in range(m)]
        cc, _ = self._encode(carry, groups[:nv], [g for g in groups[nv:] if g.size], ordered=False)

        sweep = MOVES_PER_PAIR * min(p.granular, req.size - 1) * req.size
        budget1 = snapshot.budget - 1 - int(p.route_share * snapshot.budget)
        local = min(
            int(p.local_share * snapshot.budget),
            int(p.local_sweeps * sweep),
            max(0, budget1 - p.phase1_iterations * p.particles),
        )
        budget1 -= local
        best_x, best_f, used = self._phase1(args, [carry, base, cc], budget1)
        base_cost = _plan_length(snapshot, [baseline[i] for i in open_v], open_v, base_fresh)
        used += 1
        if best_f < base_cost - MIN_IMPROVEMENT:
            slot_routes = self._decode(best_x, args, m)
            slot_centres = best_x.reshape(m, p.clusters, 2)
        else:
            self.greedy_wins += 1
            slot_routes = [baseline[i] for i in open_v] + [[] for _ in range(n_new)]
            for g, slot in enumerate(base_slots):
                slot_routes[slot] = base_fresh[g]
            slot_centres = base
        if local > 0:  # the search takes its share and what phase 1 left over
            slot_routes, spent, _ = self._local_search(
                slot_routes, start, ready, load0, snapshot.budget - used - int(p.route_share * snapshot.budget)
            )
            used += spent
        else:
            self._settled_now = set()
        slot_routes, used = self._phase2(slot_routes, start, ready, snapshot.budget - used, used)

        out: list[list[int]] = [[] for _ in range(nveh)]
        out_centres: list[np.ndarray | None] = [None] * nveh
        for j, i in enumerate(open_v):
            out[i] = slot_routes[j]
            out_centres[i] = slot_centres[j]
        out += slot_routes[len(open_v) :]
        out_centres += list(slot_centres[len(open_v) :])
        return self._finish(snapshot, out, out_centres, used)

    def _phase1(self, args: tuple, seeds: list[np.ndarray], budget: int) -> tuple[np.ndarray, float, int]:
        """Run the cluster-centre swarm on at most ``budget`` evaluations.

        Returns the best feasible position (``inf`` fitness if none was
        feasible or the budget is too small for a swarm of two) and the
        evaluations spent.
        """
        p = self.parameters
        S = min(p.particles, budget)
        if S < 2:
            return seeds[0].reshape(-1), np.inf, 0
        X = self._initial_swarm(seeds, S)
        f, ok = _evaluate_centres(X, *args)
        used = S
        best_x, best_f = self._feasible_best(X, f, ok, X[0], np.inf)
        d = X.shape[1]
        swarm = Swarm(
            X,
            f,
            p.pso(p.velocity_clamp),
            self.rng,
            np.tile(self._lo, d // 2),
            np.tile(self._hi, d // 2),
            velocities=self.rng.normal(0.0, p.spread * self._extent, size=X.shape),
        )
        while used + S <= budget and not self._late():
            X = swarm.ask()
            f, ok = _evaluate_centres(X, *args)
            swarm.tell(f)
            used += S
            best_x, best_f = self._feasible_best(X, f, ok, best_x, best_f)
        return best_x, best_f, used

    def _finish(self, snapshot: Snapshot, routes: list[list[int]], centres: list, used: int) -> Plan:
        """Repair if needed, drop the sampled requests, remember the plan and centres for the next slice."""
        routes, centres = self._repaired(snapshot, routes, centres)
        k = self._known
        leave_by: dict[int, float] = {}
        if snapshot.day.n_requests > k:  # fewer stops only shorten a route, if the repair placed every request
            routes, leave_by = drop_samples(snapshot, routes, k)
            self._settled_now = {r for r in self._settled_now if r <= k}
            if not plan_feasible(self._given, routes):  # the samples took the room a known request needed
                routes, centres = self._repaired(self._given, routes, centres)
                leave_by = {}
        self._plan, self._vehicles, self._centres = routes, len(snapshot.vehicles), centres
        self._planned = snapshot.slice_index
        self._succ = {a: b for r in routes for a, b in zip(r, [*r[1:], 0])}
        self._heads = {(route_origin(snapshot, i)[0], r[0]) for i, r in enumerate(routes) if r}
        self._settled = self._settled_now
        del self._D, self._day, self._snapshot, self._given  # the slice's distance matrix is not kept (one at a time)
        return Plan(routes=[list(map(int, r)) for r in routes], evaluations=used, leave_by=leave_by)

    def _repaired(self, snapshot: Snapshot, routes: list[list[int]], centres: list) -> tuple[list[list[int]], list]:
        """``routes`` made feasible on ``snapshot`` (:func:`make_feasible`), with centres for as many routes."""
        fixed, repaired = make_feasible(snapshot, routes, self._plan, self._vehicles)
        if not repaired:
            return routes, centres
        self.repairs += 1
        self._settled_now = set()
        return fixed, (centres + [None] * len(fixed))[: len(fixed)]

    # -- pieces ----------------------------------------------------------------------------

    def _late(self) -> bool:
        """Whether the slice's deadline has passed (the real clock's limit on top of the budget)."""
        return self._snapshot.out_of_time()

    def _open_vehicles(self, snapshot: Snapshot, baseline: list[list[int]]) -> list[int]:
        """Existing vehicles with planned stops or that could still serve a pending request alone."""
        D = self._D
        req = snapshot.pending
        T, Q = float(self._day.day_length), float(self._day.capacity)
        out = []
        for i, v in enumerate(snapshot.vehicles):
            t = max(v.free_at, snapshot.time)
            back = t + D[v.position, req] + self._service[req] + D[req, 0]
            if baseline[i] or np.any((back <= T + SLACK) & (v.load + self._demand[req] <= Q + SLACK)):
                out.append(i)
        return out

    def _carried_centres(self, snapshot: Snapshot) -> tuple[dict[int, np.ndarray], list[np.ndarray]]:
        """Previous centres aligned like :func:`hyperdvrp.algorithms._routing.carry_over` aligns routes.

        Returns the centres of existing vehicles by vehicle index and those of
        still uncommitted new routes, non-empty routes first.
        """
        owner = {r: i for i, v in enumerate(snapshot.vehicles) for r in v.committed}
        by_vehicle: dict[int, np.ndarray] = {}
        busy: list[np.ndarray] = []
        idle: list[np.ndarray] = []
        for q, (route, c) in enumerate(zip(self._plan, self._centres)):
            if c is None:
                continue
            vehicle = q if q < self._vehicles else next((owner[r] for r in route if r in owner), None)
            if vehicle is not None:
                by_vehicle[vehicle] = c
            else:
                (busy if route else idle).append(c)
        return by_vehicle, busy + idle

    def _random_centres(self, snapshot: Snapshot) -> np.ndarray:
        """``k`` centres at one random pending request, preferring the newly revealed ones."""
        pool = snapshot.new if snapshot.new.size else snapshot.pending
        r = int(pool[self.rng.integers(pool.size)])
        return np.repeat(self._xy[r][None, :], self.parameters.clusters, axis=0)

    def _route_centres(self, snapshot: Snapshot, i: int, route) -> np.ndarray:
        """``k`` centres of a route: the means of ``k`` consecutive chunks of its stops."""
        if len(route) == 0:
            node = snapshot.vehicles[i].position if i < len(snapshot.vehicles) else 0
            return np.repeat(self._xy[node][None, :], self.parameters.clusters, axis=0)
        return _chunk_means(self._xy[np.asarray(route, dtype=np.int64)], self.parameters.clusters)

    def _encode(self, carry: np.ndarray, vehicle_groups: list, fresh_groups: list, ordered: bool):
        """Centres of a candidate division, slot-aligned with ``carry``.

        Vehicle slots take the centres of their group (their carried centres
        if it is empty); the new groups are matched to the new slots of
        ``carry`` by the Hungarian method on centroid distance, unmatched
        slots keep their carried centres.  ``ordered`` groups are routes
        (chunked along the route), unordered ones are swept by angle.
        Returns the centres and, for each new group, its slot.
        """
        out = carry.copy()
        nv = len(vehicle_groups)
        for j, g in enumerate(vehicle_groups):
            if len(g):
                out[j] = self._group_centres(g, ordered)
        slots = np.zeros(len(fresh_groups), dtype=np.int64)
        if fresh_groups:
            slot_means = carry[nv:].mean(axis=1)
            group_means = np.array([self._xy[np.asarray(g, dtype=np.int64)].mean(axis=0) for g in fresh_groups])
            cost = np.linalg.norm(slot_means[:, None, :] - group_means[None, :, :], axis=2)
            rows, cols = linear_sum_assignment(cost)
            for s, g in zip(rows, cols):
                out[nv + s] = self._group_centres(fresh_groups[g], ordered)
                slots[g] = nv + s
        return out, slots

    def _group_centres(self, group, ordered: bool) -> np.ndarray:
        """``k`` centres of a group of requests: the means of ``k`` chunks of it."""
        nodes = np.asarray(group, dtype=np.int64)
        if not ordered:
            nodes = _angle_order(self._xy, nodes)
        return _chunk_means(self._xy[nodes], self.parameters.clusters)

    def _initial_swarm(self, seeds: list[np.ndarray], S: int) -> np.ndarray:
        """The seeds, then Gaussian perturbations of them in turn, as flat rows."""
        flat = np.array([s.reshape(-1) for s in seeds])[:S]
        around = flat[np.arange(S - len(flat)) % len(flat)]
        noise = self.rng.normal(0.0, self.parameters.spread * self._extent, size=around.shape)
        return np.concatenate([flat, around + noise])

    @staticmethod
    def _feasible_best(X, f, ok, best_x, best_f) -> tuple[np.ndarray, float]:
        """The best feasible position so far: the swarm's own best may be a penalized one."""
        if ok.any():
            q = int(np.argmin(np.where(ok, f, np.inf)))
            if f[q] < best_f:
                return X[q].copy(), float(f[q])
        return best_x, best_f

    def _decode(self, x: np.ndarray, args: tuple, m: int) -> list[list[int]]:
        """The routes (one per slot) of one particle."""
        req = args[2]
        tours = np.empty((m, req.size + 2), dtype=np.int64)
        sizes = np.empty(m, dtype=np.int64)
        tiles = make_tiles(args[1], args[2], TILE)
        _decode(
            np.ascontiguousarray(x).reshape(1, -1),
            np.empty(1),
            np.empty(1, dtype=np.bool_),
            *args[:-1],
            _route_cache(),
            np.empty(req.size, dtype=np.int64),
            np.empty(req.size),
            np.empty(m),
            np.empty(m),
            np.empty(m, dtype=np.int64),
            np.empty(m),
            tours,
            sizes,
            tiles,
            tile_scratch(tiles, m),
            *route_scratch(req.size),
            *sort_scratch(req.size),
        )
        return [tours[j, 1 : sizes[j] - 1].tolist() for j in range(m)]

    def _local_search(
        self, routes: list[list[int]], start: np.ndarray, ready: np.ndarray, load0: np.ndarray, budget: int
    ) -> tuple[list[list[int]], int, float]:
        """Improve the plan by :func:`improve_plan` on at most ``budget`` evaluations.

        Returns the routes, the evaluations and the length saved.
        """
        req = np.array([r for route in routes for r in route], dtype=np.int64)
        if budget <= 0 or req.size < 2:
            self._settled_now = set()
            return routes, 0, 0.0
        m = len(routes)
        tours = np.zeros((m, req.size + 2), dtype=np.int64)
        sizes = np.empty(m, dtype=np.int64)
        for j, r in enumerate(routes):
            tours[j, 0] = start[j]
            tours[j, 1 : len(r) + 1] = r
            sizes[j] = len(r) + 2
        neigh = granular_neighbours(self._D, req, self.parameters.granular)
        first = self._cursor % req.size
        heads = self._heads
        dirty = np.array(
            [bool(r) and ((int(start[j]), r[0]) not in heads or self._moved(r)) for j, r in enumerate(routes)],
            dtype=np.bool_,
        )
        settled = np.array([r in self._settled for r in req.tolist()], dtype=np.bool_)
        used, saved, stop = improve_plan(
            self._D,
            tours,
            sizes,
            ready.astype(np.float64),
            load0.astype(np.float64),
            self._demand,
            self._service,
            float(self._day.capacity),
            float(self._day.day_length),
            req,
            neigh,
            dirty,
            settled,
            budget,
            first,
        )
        self._cursor = first if stop < 0 else stop
        self._settled_now = set(req[settled].tolist())
        self.local_moves += int(used)
        return [tours[j, 1 : sizes[j] - 1].tolist() for j in range(m)], int(used), float(saved)

    def _moved(self, route: list[int]) -> bool:
        """Whether some request of ``route`` has another successor than in the last plan (0: the depot)."""
        succ = self._succ
        return any(succ.get(a) != b for a, b in zip(route, [*route[1:], 0]))

    def _phase2(
        self, routes: list[list[int]], start: np.ndarray, ready: np.ndarray, budget: int, used: int
    ) -> tuple[list[list[int]], int]:
        """One rank PSO per route of 3 or more requests.

        Each route gets the budget left in proportion to its share of the
        requests still to optimize, so what one swarm leaves over goes to the next.
        """
        p = self.parameters
        cand = [j for j, r in enumerate(routes) if len(r) >= 3]
        left_n = sum(len(routes[j]) for j in cand)
        out = [list(r) for r in routes]
        T = float(self._day.day_length)
        pso = p.pso(None)
        for j in cand:
            n = len(routes[j])
            share = budget * n // left_n
            left_n -= n
            S = min(p.route_particles, share)
            if S < 2:
                continue
            nodes = np.asarray(routes[j], dtype=np.int64)
            busy = float(self._service[nodes].sum())
            R0 = self.rng.random((S, n))
            R0[0] = np.arange(n) / n
            args = (self._D, nodes, int(start[j]), float(ready[j]), busy, T, self._pen_t)
            f0 = _evaluate_ranks(R0, *args)
            spent = S
            swarm = Swarm(
                R0, f0, pso, self.rng, np.zeros(n), np.ones(n), velocities=self.rng.normal(0.0, 1.0 / n, size=(S, n))
            )
            while spent + S <= share and not self._late():
                swarm.tell(_evaluate_ranks(swarm.ask(), *args))
                spent += S
            used += spent
            budget -= spent
            x, fx = swarm.best()
            if fx < f0[0] - MIN_IMPROVEMENT:
                out[j] = nodes[np.argsort(x)].tolist()
        return out, used
