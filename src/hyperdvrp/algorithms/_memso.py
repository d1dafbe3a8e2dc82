"""MEMSO: the multi-environmental multi-swarm discrete PSO of Khouadjia et al. (2013).

Encoding
--------
A particle is an integer vector ``x`` in ``Z_m^n``: one *vehicle slot* for
each of the ``n`` free requests (revealed, not committed).  Slots
``0..len(snapshot.vehicles)-1`` are the vehicles that already have committed
stops, in the snapshot's order, so a vehicle keeps its slot from slice to
slice; the other slots are new vehicles waiting at the depot.  The particles
keep the state of the shared :class:`hyperdvrp.algorithms._pso.Swarm`
(``modulus=m``) and move by the compiled discrete step
:func:`hyperdvrp.algorithms._memso_kernels.step`: integer velocity, position
``(x + v) mod m`` when it lands on the slot of the particle's own or
neighbourhood best, else the slot of one of the request's nearest requests.

Decoding and fitness
--------------------
First every slot's route is built from its own requests, in the vector's
order (farthest from the depot first): each is inserted at the cheapest
position after the committed stops (greedy insertion); when the route would
come back after the end of the day as inserted, it is judged again after
2-OPT, the shape it will end up in; a request the route cannot take
(capacity, or back too late) is set aside.  The route is improved by 2-OPT.
Then the requests set aside, and those new in the slice, go where they
lengthen the plan least among the routes that can take them (for a request
set aside: the routes of its nearest free requests, the empty slots and the
overflow routes), a new overflow route from the depot when none can, and the
routes they went to are improved by 2-OPT again.  The fitness is the total
length of the routes' free parts.  The slot that really took each request is
written back into the particle, so a position is always the assignment it was
scored for.  A route depends only on its slot and the sequence of its
requests, so it is built once per slice and reused by every particle that has
it (the route cache of :mod:`hyperdvrp.algorithms._memso_kernels`, which
changes no result).  One compiled call decodes and scores a whole swarm
(:func:`evaluate_swarm`); each decoding is one fitness evaluation.

Swarms and knowledge transfer
-----------------------------
``swarms`` swarms of ``particles`` particles optimize each slice side by side
(stepped together, see :func:`multi_swarm`); every ``migration_period``
iterations the best particle of each swarm replaces the worst of the next one
(ring topology, :func:`migrate`).  After each step every particle also gets
``turbulence`` random relocations: a request takes the slot of one of its
``neighbours`` nearest free requests.  Between slices the whole population is
adapted (the adaptive memory): every particle's personal best keeps the slots
of the requests that are still free, committed requests leave the vector,
each depot slot whose route got committed becomes that vehicle's slot (the
alignment of :func:`hyperdvrp.algorithms._routing.carry_over`), the overflow
routes of the last plan become slots too, a share ``noise`` of the
entries of every particle but the best is redrawn, and every new request is
inserted greedily (cheapest feasible slot) into every particle by the first
decoding of the slice.

Measurements: how the simulation defaults were chosen, and each departure from the paper
with what it gained, are in ``docs/algorithms/memso.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from ..core._interface import Algorithm, KnownDay, Plan, SimulationConfig, Snapshot
from ..core.constants import ROUNDING
from ._memso_kernels import decode_routes, empty_cache, step
from ._param_validation import Interval, check_ranges, param
from ._pso import PSOParameters, Swarm
from ._routing import extend_plan, make_feasible

#: how many nearest requests' routes a request its slot cannot take tries (see ``decode``)
GRANULAR = 20
#: rows of the neighbour search done at once
_BLOCK = 256

__all__ = ["MEMSO", "MEMSOParameters", "decode", "evaluate_swarm", "multi_swarm", "migrate"]


@dataclass(frozen=True)
class MEMSOParameters:
    """Parameters of MEMSO; each field says what it is, and ``docs/algorithms/memso.md`` how it was set."""

    swarms: int = param(4, "number of cooperating swarms", Interval(1))
    particles: int = param(10, "particles per swarm", Interval(1))
    inertia: float = param(0.0, "w: share of the previous velocity kept (0: see docs/algorithms/memso.md)")
    c1: float = param(2.2, "attraction to the particle's own best")
    c2: float = param(0.6, "attraction to its neighbourhood's best")
    neighbourhood: float = param(0.5, "P: probability that a particle sees another one of its swarm", Interval(0, 1))
    velocity_clamp: float = param(
        0.5, "largest velocity per dimension, as a fraction of m", Interval(0, None, "neither")
    )
    migration_period: int = param(10, "iterations between two ring migrations", Interval(1))
    turbulence: float = param(
        1.0,
        "expected nearest-neighbour relocations per particle and step (its integer part always, one more with "
        "the fractional part's probability)",
        Interval(0),
    )
    neighbours: int = param(5, "how many nearest free requests a relocation chooses from", Interval(1))
    spare_slots: int = param(1, "depot slots beyond the capacity estimate of the routes still needed", Interval(0))
    noise: float = param(
        0.05,
        "share of the entries of every particle but the best redrawn at random at the start of each slice: "
        "around the greedy construction in the first slice, around the adapted personal bests later",
        Interval(0, 1),
    )

    def __post_init__(self) -> None:
        check_ranges(self)

    def pso(self) -> PSOParameters:
        """The velocity-update coefficients shared by every swarm."""
        return PSOParameters(self.inertia, self.c1, self.c2, self.neighbourhood, self.velocity_clamp)


def decode(
    D: np.ndarray,
    demand: np.ndarray,
    service: np.ndarray,
    capacity: float,
    day: float,
    now: float,
    req: np.ndarray,
    start_node: np.ndarray,
    start_time: np.ndarray,
    start_load: np.ndarray,
    x: np.ndarray,
    tours: np.ndarray,
    sizes: np.ndarray,
    granular: np.ndarray | None = None,
) -> float:
    """Build the routes of one particle and return their total length (one fitness evaluation).

    Parameters
    ----------
    D, demand, service, capacity, day
        The instance (node-indexed arrays, vehicle capacity, end of the day).
    now
        The current time, when overflow routes leave the depot.
    req
        The free requests, in the particle's order.
    start_node, start_time, start_load
        For each of the ``m`` slots: where its free part starts, when, with
        which load already committed.
    x
        The slot of each request; ``-1`` (a request new in this slice) asks for
        the cheapest feasible slot.  A request that makes its slot's route too
        long as inserted is kept there if 2-OPT brings the route back within
        the day: otherwise a route that is tight in time (a vehicle that left
        the depot as late as it could) could not even take back the requests
        of its own last plan.  A request its slot cannot take is inserted
        after every slot's route is built (see
        :mod:`hyperdvrp.algorithms._memso_kernels`).  Overwritten with the slot
        that took each request; an entry whose request went to an overflow
        route is left as it was, since no slot of ``Z_m`` names that route.
    tours, sizes
        Work space of shapes ``(m + n, n + 2)`` (int32: the largest array of a big day, so
        half of an int64 one) and ``(m + n,)``.  On return
        route ``j`` is ``tours[j, :sizes[j]]`` (start node, requests, depot);
        rows from ``m`` on are overflow routes from the depot, the unused ones
        of size 2.
    granular
        ``(n, K)`` vector indices of each request's nearest free requests: a
        request its slot cannot take tries only their routes, the empty slots
        and the overflow routes; by default (or ``K = 0``) every route.

    Returns
    -------
    float
        The total length of the free parts (an existing vehicle with no new
        stop still counts its way back to the depot).
    """
    if granular is None:
        granular = np.zeros((req.shape[0], 0), dtype=np.int64)
    return decode_routes(
        D, demand, service, capacity, day, now, req, start_node, start_time, start_load, x, tours, sizes,
        granular, *empty_cache(0, 0),
    )  # fmt: skip


@njit(cache=True)
def evaluate_swarm(
    D: np.ndarray,
    demand: np.ndarray,
    service: np.ndarray,
    capacity: float,
    day: float,
    now: float,
    req: np.ndarray,
    start_node: np.ndarray,
    start_time: np.ndarray,
    start_load: np.ndarray,
    granular: np.ndarray,
    keys: np.ndarray,
    meta: np.ndarray,
    paths: np.ndarray,
    X: np.ndarray,
) -> np.ndarray:
    """Decode and score every particle (row) of ``X`` through the route cache ``keys, meta, paths``.

    Rows are rewritten as in :func:`decode` (with the neighbour lists ``granular``); the cache (see
    :mod:`hyperdvrp.algorithms._memso_kernels`) must belong to this slice's
    requests and slots.
    """
    p, n = X.shape
    m = start_node.shape[0]
    tours = np.empty((m + n, n + 2), dtype=np.int32)
    sizes = np.empty(m + n, dtype=np.int64)
    out = np.empty(p)
    for k in range(p):
        out[k] = decode_routes(
            D, demand, service, capacity, day, now, req, start_node, start_time, start_load, X[k], tours, sizes,
            granular, keys, meta, paths,
        )  # fmt: skip
    return out


def multi_swarm(
    X: np.ndarray, f: np.ndarray, swarms: int, params: PSOParameters, rng: np.random.Generator, m: int
) -> Swarm:
    """``swarms`` discrete swarms of equal size held in one vectorized :class:`Swarm`.

    Particle ``k`` belongs to swarm ``k // (len(X) // swarms)``.  The random
    neighbourhood is cut to the particle's own swarm, so the swarms share
    knowledge only through :func:`migrate`; one object steps them all at once,
    which keeps the Python work of an iteration independent of their number.
    """
    return Swarm(X, f, params, rng, modulus=m, groups=np.arange(X.shape[0]) // (X.shape[0] // swarms))


def migrate(swarm: Swarm, swarms: int) -> None:
    """Ring migration: the best particle of each swarm replaces the worst of the next one.

    The swarms are the equal consecutive blocks of ``swarm`` (see
    :func:`multi_swarm`).  The migrants are taken before any replacement, so
    each swarm sends the best it had when the migration started.
    """
    if swarms < 2:
        return
    size = swarm.size // swarms
    f = swarm.best_f.reshape(swarms, size)
    offset = size * np.arange(swarms)
    best = np.argmin(f, axis=1) + offset
    worst = np.argmax(f, axis=1) + offset
    migrants = [(swarm.best_x[k].copy(), float(swarm.best_f[k])) for k in best]
    for s, (x, fx) in enumerate(migrants):
        swarm.replace(int(worst[(s + 1) % swarms]), x, fx)


class MEMSO(Algorithm):
    """Multi-environmental multi-swarm discrete PSO over request-to-vehicle assignments.

    Attributes
    ----------
    repairs
        How many plans of the current day the safety net
        (:func:`hyperdvrp.algorithms._routing.repair`) had to fix; the decoder builds
        feasible routes, so this stays 0 unless a request fits in no route.
    """

    name = "memso"
    label = "MEMSO"
    parameters: MEMSOParameters
    config_defaults = {"slices": 25, "cutoff": 0.5, "advance": 0.0, "dispatch": "late"}
    parameters_class = MEMSOParameters

    def start(self, day: KnownDay, config: SimulationConfig, rng: np.random.Generator) -> None:
        super().start(day, config, rng)
        self._capacity = float(day.capacity)
        self._day = float(day.day_length)
        # knowledge carried to the next slice
        self._memory: np.ndarray | None = None  # personal bests, one row per particle
        self._memory_slots = 0  # m of the slice that wrote the memory
        self._req = np.zeros(0, dtype=np.int64)  # the requests its columns stand for
        self._routes: list[list[int]] = []  # the last plan: one route per slot, then overflow routes
        self._vehicles = 0  # vehicles with committed stops at the last slice
        self._planned = -1  # the last slice it planned
        self.repairs = 0
        self.handovers = 0

    def optimize(self, snapshot: Snapshot) -> Plan:
        """Adapt the population to ``snapshot``, run the swarms on its budget, return the best plan."""
        p = self.parameters
        self._D = snapshot.day.distances
        self._demand = snapshot.day.demand
        self._service = snapshot.day.service
        if snapshot.handover(self._planned):  # another arm planned the last slice: a population from its plan
            self._memory, self._memory_slots, self._req = None, 0, np.zeros(0, dtype=np.int64)
            self._routes, self._vehicles = [list(r) for r in snapshot.previous], len(snapshot.vehicles)
            self.handovers += 1
        req = snapshot.pending[np.argsort(-self._D[0, snapshot.pending], kind="stable")]
        budget = snapshot.budget
        if budget == 0 or req.size == 0:
            routes = extend_plan(snapshot, self._routes, self._vehicles)
            self._remember(snapshot, None, 0, req, routes)
            return Plan(routes=routes, evaluations=0)

        size = p.swarms * p.particles
        X, n_new = self._initial(snapshot, req, size) if self._memory is None else self._adapt(snapshot, req)
        m = len(snapshot.vehicles) + n_new
        self._diversify(X, m)
        slots = (
            np.concatenate([snapshot.start_nodes(), np.zeros(n_new, dtype=np.int64)]),
            np.concatenate([snapshot.start_times(), np.full(n_new, snapshot.time)]),
            np.concatenate([snapshot.start_loads(), np.zeros(n_new)]),
        )
        args = (self._D, self._demand, self._service, self._capacity, self._day, snapshot.time, req, *slots)

        k = min(size, budget)  # a budget below the population evaluates only its first particles
        cache = self._cache(m, req.size)
        granular = self._nearest(req, GRANULAR)
        f = np.full(size, np.inf)
        f[:k] = evaluate_swarm(*args, granular, *cache, X[:k])
        used = k
        if k == size:
            # contiguous whatever the width of the lists, so that step has one compiled layout
            near = np.ascontiguousarray(granular[:, : p.neighbours])
            swarm = multi_swarm(X, f, p.swarms, p.pso(), self.rng, m)
            vmax = p.velocity_clamp * m
            iteration = 0
            while used + size <= budget and not snapshot.out_of_time():
                step(
                    swarm.x, swarm.v, swarm.best_x, swarm.best_f, swarm.neighbours,
                    p.inertia, p.c1, p.c2, vmax, near, p.turbulence, self.rng, m, granular,
                )  # fmt: skip
                swarm.tell(evaluate_swarm(*args, granular, *cache, swarm.x))
                used += size
                iteration += 1
                if iteration % p.migration_period == 0:
                    migrate(swarm, p.swarms)
            X, f = swarm.best_x, swarm.best_f
        best = int(np.argmin(f))
        routes = self._routes_of(snapshot, args, granular, X[best].copy())
        X[[0, best]] = X[[best, 0]]  # the best first: it is spared by the next slice's noise
        self._remember(snapshot, X, m, req, routes)
        return Plan(routes=routes, evaluations=used)

    # -- population --------------------------------------------------------------------------
    def _new_slots(self, snapshot: Snapshot) -> int:
        """Depot slots: the routes the capacity asks for beyond the vehicles' room, plus spares."""
        room = sum(max(0.0, self._capacity - v.load) for v in snapshot.vehicles)
        need = float(self._demand[snapshot.pending].sum()) - room
        return int(np.ceil(max(0.0, need) / self._capacity - ROUNDING)) + self.parameters.spare_slots

    def _initial(self, snapshot: Snapshot, req: np.ndarray, size: int) -> tuple[np.ndarray, int]:
        """A first population: copies of the greedy construction.

        Returns the positions and the number of depot slots.
        """
        routes = extend_plan(snapshot, self._routes, self._vehicles)
        slot = {r: j for j, route in enumerate(routes) for r in route}
        n_new = max(len(routes) - len(snapshot.vehicles), self._new_slots(snapshot))
        return np.tile(np.array([slot[r] for r in req.tolist()], dtype=np.int64), (size, 1)), n_new

    def _adapt(self, snapshot: Snapshot, req: np.ndarray) -> tuple[np.ndarray, int]:
        """The memory of the last slice moved onto this slice's requests and slots.

        A vehicle keeps its slot; a depot slot whose route in the last plan got
        committed becomes that vehicle's slot; the other depot slots follow the
        vehicles in their old order.  The overflow routes of the last plan are
        made slots too, the same way, and the first particle (the last best,
        whose plan that was) puts their requests there: a plan needing more
        routes than the capacity estimate (late in the day, when time binds)
        gets them as slots instead of reopening them in every decoding.
        Committed requests leave the vector and new ones get ``-1`` (inserted
        greedily by the first decoding).  Returns the positions and the number
        of depot slots.
        """
        owner = {r: i for i, v in enumerate(snapshot.vehicles) for r in v.committed}
        nveh = len(snapshot.vehicles)
        routes = len(self._routes)
        slot_map = np.full(max(routes, self._memory_slots) + 1, -1, dtype=np.int64)  # index -1: new stays new
        fresh = 0
        for j in range(max(routes, self._memory_slots)):
            if j < self._vehicles:
                slot_map[j] = j
                continue
            route = self._routes[j] if j < routes else []
            vehicle = next((owner[r] for r in route if r in owner), None)
            if vehicle is None:
                if route or j < self._memory_slots:
                    slot_map[j] = nveh + fresh
                    fresh += 1
            else:
                slot_map[j] = vehicle
        memory = self._memory
        assert memory is not None  # _adapt follows a slice that remembered its swarm
        old = {int(r): k for k, r in enumerate(self._req)}
        overflow = {r: j for j in range(self._memory_slots, routes) for r in self._routes[j]}
        X = np.full((memory.shape[0], req.size), -1, dtype=np.int64)
        for i, r in enumerate(req.tolist()):
            k = old.get(r)
            if k is not None:
                X[:, i] = slot_map[memory[:, k]]
                if r in overflow:
                    X[0, i] = slot_map[overflow[r]]
        return X, max(fresh, self._new_slots(snapshot))

    def _diversify(self, X: np.ndarray, m: int) -> None:
        """Redraw a share ``noise`` of the slots of every particle but the first (in place).

        The first particle is the best of the last slice (or the greedy
        construction); requests still to be inserted greedily keep ``-1``.
        """
        redraw = (self.rng.random(X.shape) < self.parameters.noise) & (X >= 0)
        redraw[0] = False
        X[redraw] = self.rng.integers(0, m, size=int(redraw.sum()))

    def _cache(self, m: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """An empty route cache for a slice of ``m`` slots and ``n`` free requests.

        Room for four routes per slot and particle; routes up to twice the
        mean length plus eight requests are stored.
        """
        size = self.parameters.swarms * self.parameters.particles
        entries = 1 << int(np.ceil(np.log2(max(1024, 4 * size * m))))
        return empty_cache(min(entries, 1 << 16), 2 + min(n, 2 * -(-n // m) + 8))

    def _nearest(self, req: np.ndarray, k: int) -> np.ndarray:
        """For each free request (by vector index), its ``max(k, neighbours)`` nearest other free requests.

        Nearest first, ties by vector index; computed a block of rows at a time, so that no
        ``n x n`` array is made besides the distance matrix.
        """
        if req.size < 2:
            return np.zeros((req.size, 1), dtype=np.int64)
        k = min(max(k, self.parameters.neighbours), req.size - 1)
        out = np.empty((req.size, k), dtype=np.int64)
        for a in range(0, req.size, _BLOCK):
            rows = np.arange(a, min(a + _BLOCK, req.size))
            d = self._D[np.ix_(req[rows], req)]
            d[np.arange(rows.size), rows] = np.inf
            # the k-th distance of each row; of the requests tied with it, the lowest indices are kept
            kth = np.partition(d, k - 1, axis=1)[:, k - 1 : k]
            tied = d == kth
            keep = (d < kth) | (tied & (np.cumsum(tied, axis=1) <= k - (d < kth).sum(axis=1, keepdims=True)))
            part = np.nonzero(keep)[1].reshape(rows.size, k)
            dist = np.take_along_axis(d, part, axis=1)
            order = np.lexsort((part, dist), axis=1)  # nearest first, ties by vector index
            out[rows] = np.take_along_axis(part, order, axis=1)
        return out

    # -- plan ---------------------------------------------------------------------------------
    def _routes_of(self, snapshot: Snapshot, args: tuple, granular: np.ndarray, x: np.ndarray) -> list[list[int]]:
        """The plan of particle ``x``: one route per slot, then any overflow routes, made feasible."""
        m, n = args[7].shape[0], args[6].shape[0]
        tours = np.empty((m + n, n + 2), dtype=np.int32)
        sizes = np.empty(m + n, dtype=np.int64)
        call: tuple[Any, ...] = (*args, x, tours, sizes, granular)
        decode(*call)
        routes = [tours[j, 1 : sizes[j] - 1].tolist() for j in range(m + n)]
        while len(routes) > m and not routes[-1]:
            routes.pop()
        routes, fixed = make_feasible(snapshot, routes, self._routes, self._vehicles)
        self.repairs += fixed
        return routes

    def _remember(
        self, snapshot: Snapshot, X: np.ndarray | None, m: int, req: np.ndarray, routes: list[list[int]]
    ) -> None:
        self._memory = X
        self._memory_slots = m
        self._req = req
        self._routes = routes
        self._vehicles = len(snapshot.vehicles)
        self._planned = snapshot.slice_index
        del self._D  # the slice's distance matrix is not kept (one at a time)
