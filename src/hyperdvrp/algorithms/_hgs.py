"""Rolling-horizon HGS: re-solve every time slice with PyVRP's Hybrid Genetic Search.

What a practitioner would pick today: at each slice the snapshot becomes a
static VRP with one vehicle type per vehicle already on the road (starting at
its last committed stop, when it is free there, with its remaining capacity)
and a type for fresh vehicles leaving the depot now, all bound to be back by
the end of the day.  PyVRP (Wouda, Lan & Kool 2024) solves it, warm-started
from the previous slice's plan, so a slice never makes the plan worse.

PyVRP works in integers: distances are scaled by :attr:`HGSParameters.scale`
and rounded, durations and times are rounded *against* feasibility (travel
and service up, the vehicle's start up, the end of the day down), so every
route PyVRP finds feasible is feasible in the simulator's real arithmetic.

The budget counts HGS iterations: each one evaluates one offspring after its
local search, so it plays the part of a fitness evaluation, although it is
far more work than one PSO evaluation.  Budgets are therefore not comparable
with 2MPSO's or MEMSO's; :attr:`HGSParameters.iterations` caps the
iterations per slice.  To compare HGS with them at the same wall time,
:attr:`HGSParameters.per_sqrt` makes the iterations of a slice grow with
the square root of the number of requests revealed so far (at a fixed
number of iterations, HGS's wall time per day grows more slowly with the
size than 2MPSO's at a fixed budget): a count and not a clock, so the same
seed gives the same day on any machine.

Anticipation (off by default), as in 2MPSO: before the cut-off a slice
solves the known requests together with sampled future ones
(:attr:`HGSParameters.anticipation`, :mod:`._anticipation`); the samples
never reach the plan, but a new vehicle whose route held some leaves the
depot in time to serve them (:attr:`Plan.leave_by`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..core._interface import Algorithm, Plan, Snapshot
from ..core.constants import ROUNDING
from ._anticipation import (
    anticipation_param,
    drop_samples,
    morning_weight_param,
    with_samples,
    without_sampling_defaults,
)
from ._param_validation import Interval, check_ranges, param
from ._routing import extend_plan, make_feasible, plan_feasible, route_origin


@dataclass(frozen=True)
class HGSParameters:
    """Parameters of the rolling-horizon HGS baseline; each field says what it is."""

    iterations: int = param(
        500, "most HGS iterations per time slice (fewer if the slice budget is smaller)", Interval(1)
    )
    scale: int = param(1000, "factor turning distances and times into PyVRP's integers", Interval(1))
    per_sqrt: float = param(
        0.0,
        "if > 0, a slice runs round(per_sqrt * sqrt(revealed requests)) iterations (at least 1, at most "
        "iterations): a deterministic way to give HGS another algorithm's wall time per day; 0: iterations",
        Interval(0),
    )
    anticipation: float = anticipation_param("the rolling horizon")
    morning_weight: float = morning_weight_param()

    def __post_init__(self) -> None:
        check_ranges(self)


#: rows of the edge matrices made at a time (a float64 block of ROWS x nodes)
ROWS = 256


def _edge_matrices(D: np.ndarray, nodes: list[int], scale: int) -> tuple[np.ndarray, np.ndarray]:
    """PyVRP's integer distance and duration matrices between ``nodes``: ``D`` scaled, rounded, and rounded up.

    Row block by row block, so no float64 copy of the nodes' matrix is made.
    """
    idx = np.asarray(nodes, dtype=np.int64)
    n = idx.size
    dist = np.empty((n, n), dtype=np.int64)
    dur = np.empty((n, n), dtype=np.int64)
    for lo in range(0, n, ROWS):
        block = D[idx[lo : lo + ROWS]][:, idx] * scale
        dist[lo : lo + ROWS] = np.rint(block)
        dur[lo : lo + ROWS] = np.ceil(block)
    return dist, dur


class HGS(Algorithm):
    """Rolling-horizon re-optimization with PyVRP's HGS, warm-started every slice."""

    name = "hgs"
    label = "HGS"
    parameters: HGSParameters
    parameters_class = HGSParameters

    def start(self, day, config, rng) -> None:
        super().start(day, config, rng)
        self._plan: list[list[int]] = []
        self._vehicles = 0
        self._planned = -1
        self.handovers = 0
        self.sampled = 0

    def optimize(self, snapshot: Snapshot) -> Plan:
        """Solve the slice from the previous plan, with sampled future requests before the cut-off if asked."""
        if snapshot.handover(self._planned):  # another arm planned the last slice: warm-start from its plan
            self._plan, self._vehicles = [list(r) for r in snapshot.previous], len(snapshot.vehicles)
            self.handovers += 1
        known = snapshot.day.n_requests
        sampled = with_samples(snapshot, self.parameters.anticipation, self.rng, self.parameters.morning_weight)
        self.sampled += sampled.day.n_requests - known
        warm = extend_plan(sampled, self._plan, self._vehicles)
        iterations = min(self.slice_iterations(known), snapshot.budget)
        if iterations > 0 and sampled.pending.size:
            plan, iterations = self._hgs(sampled, warm, iterations)
        else:
            plan, iterations = warm, 0
        leave_by: dict[int, float] = {}
        if sampled is not snapshot:
            plan, leave_by = drop_samples(sampled, plan, known)
            if not plan_feasible(snapshot, plan):  # the samples took the room a known request needed
                plan, leave_by = make_feasible(snapshot, plan, self._plan, self._vehicles)[0], {}
        self._plan, self._vehicles, self._planned = plan, len(snapshot.vehicles), snapshot.slice_index
        return Plan(routes=plan, evaluations=iterations, leave_by=leave_by)

    def params(self) -> dict:
        """The parameters; ``per_sqrt``, ``anticipation``, ``morning_weight`` only off their defaults (stored keys)."""
        out = without_sampling_defaults(super().params())
        if not out.get("per_sqrt"):
            out.pop("per_sqrt", None)
        return out

    def slice_iterations(self, revealed: int) -> int:
        """The iterations a slice may run when ``revealed`` requests are known (before the slice's budget)."""
        p = self.parameters
        if p.per_sqrt <= 0:
            return p.iterations
        return min(p.iterations, max(1, round(p.per_sqrt * math.sqrt(revealed))))

    def _hgs(self, snapshot: Snapshot, warm: list[list[int]], iterations: int) -> tuple[list[list[int]], int]:
        """PyVRP's best plan from ``warm`` within ``iterations``, and the iterations it ran."""
        import pyvrp
        from pyvrp.stop import MaxIterations, MaxRuntime, MultipleCriteria

        inst, S = snapshot.day, self.parameters.scale
        D = inst.distances
        pending = snapshot.pending.tolist()
        n_old = len(snapshot.vehicles)
        # nodes that need a location: the depot, the vehicles' positions, the pending requests
        nodes = list(dict.fromkeys([0, *(v.position for v in snapshot.vehicles), *pending]))
        model = pyvrp.Model()
        loc = {node: model.add_location(float(inst.coords[node, 0]), float(inst.coords[node, 1])) for node in nodes}
        depot = model.add_depot(loc[0])
        starts = {0: depot}
        clients: dict[int, int] = {}
        for r in pending:
            clients[r] = len(clients)
            model.add_client(
                loc[r],
                delivery=[int(round(inst.demand[r]))],
                service_duration=math.ceil(inst.service[r] * S),
            )
        end = math.floor(inst.day_length * S)
        for i in range(n_old + 1):
            node, t, load = route_origin(snapshot, i)
            if node not in starts:
                starts[node] = model.add_depot(loc[node])
            model.add_vehicle_type(
                num_available=1 if i < n_old else len(pending),
                capacity=[int(math.floor(inst.capacity - load + ROUNDING))],
                start_depot=starts[node],
                end_depot=depot,
                tw_early=math.ceil(t * S),
                tw_late=end,
            )
        # the edges as two whole matrices, not one add_edge per pair (6 million Python objects at 2,500 nodes)
        dist, dur = _edge_matrices(D, nodes, S)
        data = pyvrp.ProblemData(  # what model.data() makes of these edges, without its own matrices first
            model.locations,
            model.clients,
            model.depots,
            model.vehicle_types,
            [dist],  # type: ignore[list-item]
            [dur],  # type: ignore[list-item]
            model.groups,
            model.shipments,
        )
        del dist, dur
        initial = pyvrp.Solution(
            data,
            [pyvrp.Route(data, [clients[r] for r in route], min(i, n_old)) for i, route in enumerate(warm) if route],
        )
        seed = int(self.rng.integers(2**31 - 1))
        stop: MaxIterations | MultipleCriteria = MaxIterations(iterations)
        if snapshot.deadline is not None:
            stop = MultipleCriteria([stop, MaxRuntime(max(0.0, snapshot.deadline - time.monotonic()))])
        res = pyvrp.solve(data, stop, seed=seed, display=False, initial_solution=initial)
        best, ran = res.best, min(int(res.num_iterations), iterations)
        if not best.is_feasible():
            return warm, ran
        by_client = {c: r for r, c in clients.items()}
        out: list[list[int]] = [[] for _ in range(n_old)]
        for route in best.routes():
            visits = [by_client[a.idx] for a in route if a.is_client()]
            vt = route.vehicle_type()
            if vt < n_old:
                out[vt] = visits
            elif visits:
                out.append(visits)
        return make_feasible(snapshot, out, self._plan, self._vehicles)[0], ran
