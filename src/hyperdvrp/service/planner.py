"""Where a day's simulation lives: in the server's process, or in a planner process of its own.

The optimizers' numba kernels hold the GIL while they run, so a slice
planned in a thread of the server still stalls its event loop: with a
thousand requests in a day, for tens of milliseconds at a time.
:class:`ProcessPlanner` keeps the day's :class:`~hyperdvrp.simulation.DaySimulation`
in a child process (spawned, single-threaded, fed through a pipe), so the
event loop only ever waits on the pipe; ``hyperdvrp serve`` uses it.
:class:`LocalPlanner` keeps it in-process (a worker thread plans), which
starts instantly: the tests' default.

Both answer the same calls, which are the simulation's own: ``submit``,
``plan`` (one slice), ``restore``.  ``plan_free_admission`` reads only the
day's constants, so a planner answers it at once, even while it plans.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

from ..algorithms import make_algorithm
from ..core import Admission, Algorithm, DaySimulation, KnownDay, Plan, Request, SimulationConfig, SliceReport, Snapshot
from .storage import RequestRow, SliceRow

__all__ = [
    "Planned",
    "Planner",
    "LocalPlanner",
    "ProcessPlanner",
    "Resumed",
    "RecoveryMismatch",
    "build_simulation",
    "make_planner",
]


@dataclass(frozen=True)
class Planned:
    """One planned slice: the simulator's report, the plan's uncommitted rest, the result if it was the last."""

    report: SliceReport
    tentative: list[list[int]]
    result: dict[str, Any] | None


class RecoveryMismatch(RuntimeError):
    """Recomputing a stored day did not give the stored decisions."""


class Resumed(Algorithm):
    """The stored plans of the slices planned before a restart, then the real algorithm from scratch.

    Used to restore a day whose slices cannot be recomputed exactly (a real
    clock cut them short): the stored plan of each slice is handed back to
    the simulation, which recommits exactly the stored stops.  At the first
    new slice the algorithm starts on what is known then; what it had
    learnt before the crash is lost, the commitments are not.
    """

    parameters_class = None

    def __init__(self, inner: Algorithm, plans: dict[int, tuple[list[list[int]], int, dict[int, float]]]):
        super().__init__()
        self.inner = inner
        self.name = inner.name  # type: ignore[misc]  # the result names the algorithm that planned the day
        self._plans = plans  # slice -> (routes as known indices, evaluations, new vehicles' departures)
        self._started = False

    def optimize(self, snapshot: Snapshot) -> Plan:
        if snapshot.slice_index in self._plans:
            routes, evaluations, leave_by = self._plans[snapshot.slice_index]
            return Plan(routes=[list(r) for r in routes], evaluations=evaluations, leave_by=dict(leave_by))
        if not self._started:
            self.inner.start(snapshot.day, self.config, self.rng)
            self._started = True
        return self.inner.optimize(snapshot)

    def start(self, day: KnownDay, config: SimulationConfig, rng: Any) -> None:
        super().start(day, config, rng)

    def params(self) -> dict:
        return self.inner.params()


def build_simulation(spec: dict[str, Any], algorithm: Algorithm | None = None) -> DaySimulation:
    """The day's simulation from its stored spec (what ``POST /days`` normalized)."""
    algo = algorithm or make_algorithm(spec["chosen"], **spec.get("params", {}))
    return DaySimulation(
        (spec["depot"]["x"], spec["depot"]["y"]),
        spec["capacity"],
        spec["day_length"],
        algo,
        SimulationConfig(**spec["config"]),
        spec["seed"],
        spec["name"],
    )


def _request(row: RequestRow) -> Request:
    b = row.body
    return Request(row.id, b["x"], b["y"], b["demand"], b["service"], row.posted)


def _resubmit(sim: DaySimulation, row: RequestRow) -> None:
    if row.slice != sim.next_slice:
        raise RecoveryMismatch(f"request {row.id} was admitted for slice {row.slice}, not {sim.next_slice}")
    adm = sim.submit(_request(row))
    if adm.accepted != row.accepted or (adm.reason or None) != (row.reason or None):
        raise RecoveryMismatch(f"request {row.id} is admitted otherwise than stored")


def replay_day(sim: DaySimulation, sim_rows: list[RequestRow], slices: list[SliceRow]) -> DaySimulation:
    """Submit the stored requests between the stored slices; :class:`RecoveryMismatch` unless all agrees."""
    i = 0
    for row in slices:
        while i < len(sim_rows) and sim_rows[i].slice == row.slice:
            _resubmit(sim, sim_rows[i])
            i += 1
        report = sim.plan_slice()
        if list(report.committed) != row.commits:
            raise RecoveryMismatch(f"slice {row.slice} recommits other stops than stored")
    for r in sim_rows[i:]:
        _resubmit(sim, r)
    return sim


def resumed_algorithm(spec: dict[str, Any], sim_rows: list[RequestRow], slices: list[SliceRow]) -> Resumed:
    """The day's algorithm behind its stored plans (each slice's commitments, then its tentative rest).

    A vehicle that left the depot at a slice is given its stored departure
    as ``leave_by``, so it leaves when it did even if its plan had sent it
    before late dispatch would have.
    """
    index = {r.id: k + 1 for k, r in enumerate(x for x in sim_rows if x.accepted)}
    plans = {}
    vehicles = 0  # on the road before the slice
    for row in slices:
        by_vehicle: dict[int, list[int]] = {}
        leave_by: dict[int, float] = {}
        for c in row.commits:
            by_vehicle.setdefault(c.vehicle, []).append(c.request)
            if c.vehicle >= vehicles:
                leave_by.setdefault(c.vehicle, c.depart)
        n = max(len(row.tentative), max(by_vehicle, default=-1) + 1)
        routes = [by_vehicle.get(v, []) + (row.tentative[v] if v < len(row.tentative) else []) for v in range(n)]
        plans[row.slice] = ([[index[r] for r in route] for route in routes], row.evaluations, leave_by)
        vehicles = max(vehicles, max(by_vehicle, default=-1) + 1)
    return Resumed(make_algorithm(spec["chosen"], **spec.get("params", {})), plans)


def restore_simulation(
    spec: dict[str, Any], sim_rows: list[RequestRow], slices: list[SliceRow], exact: bool
) -> tuple[DaySimulation, str | None]:
    """The day's simulation where the storage left it, and why it could not be recomputed (``None``: it was).

    ``exact``: recompute every slice with the same seed and check it
    against the storage (a manual clock); otherwise, or if that fails,
    replay the stored plans (:class:`Resumed`).
    """
    why = "a real clock's slices are not recomputed"
    if exact:
        try:
            return replay_day(build_simulation(spec), sim_rows, slices), None
        except RecoveryMismatch as exc:
            why = str(exc)
    sim = build_simulation(spec, resumed_algorithm(spec, sim_rows, slices))
    return replay_day(sim, sim_rows, slices), why


def _plan(sim: DaySimulation, deadline: float | None) -> Planned:
    report = sim.plan_slice(deadline)
    return Planned(report, sim.tentative(), sim.result().to_dict() if sim.closed else None)


class Planner(ABC):
    """A day's simulation, wherever it runs.  One call at a time: the day's lock sees to it."""

    def __init__(self, spec: dict[str, Any]):
        self.spec = spec
        self._constants = build_simulation(spec)  # answers plan_free_admission: it reads constants only
        self.next_slice = 0

    @property
    def closed(self) -> bool:
        return self.next_slice >= self._constants.n_slices

    def slice_time(self, s: int) -> float:
        return self._constants.slice_time(s)

    def plan_free_admission(self, request: Request, s: int) -> Admission | None:
        return self._constants.plan_free_admission(request, s)

    @abstractmethod
    def submit(self, request: Request) -> Admission: ...

    @abstractmethod
    def plan(self, deadline: float | None) -> Planned:
        """Plan the next slice (blocking: call it from a worker thread)."""

    @abstractmethod
    def restore(self, sim_rows: list[RequestRow], slices: list[SliceRow], exact: bool) -> str | None:
        """Rebuild the simulation from the storage (blocking); see :func:`restore_simulation`."""

    def close(self) -> None:  # noqa: B027 -- optional hook: only a planner holding a process has something to end
        """Release what the planner holds; an in-process planner holds nothing."""


class LocalPlanner(Planner):
    """The simulation in this process; a worker thread plans (and holds the GIL in the kernels)."""

    def __init__(self, spec: dict[str, Any]):
        super().__init__(spec)
        self.sim = build_simulation(spec)

    def submit(self, request: Request) -> Admission:
        return self.sim.submit(request)

    def plan(self, deadline: float | None) -> Planned:
        out = _plan(self.sim, deadline)
        self.next_slice = self.sim.next_slice
        return out

    def restore(self, sim_rows: list[RequestRow], slices: list[SliceRow], exact: bool) -> str | None:
        self.sim, why = restore_simulation(self.spec, sim_rows, slices, exact)
        self.next_slice = self.sim.next_slice
        return why


def _watch_parent(parent: int) -> None:
    """A planner whose server was killed stops at once, rather than finish a slice for nobody."""
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)


def _child(conn: Any, spec: dict[str, Any], warm: bool) -> None:
    """The planner process: one simulation, one call at a time, until the pipe closes (the server died)."""
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True).start()
    if warm:
        warm_up()
    sim = build_simulation(spec)
    conn.send(("ready", None))
    while True:
        try:
            cmd, arg = conn.recv()
        except (EOFError, OSError):
            return
        try:
            if cmd == "submit":
                out: Any = sim.submit(arg)
            elif cmd == "plan":
                out = _plan(sim, arg)
            elif cmd == "restore":
                sim, out = restore_simulation(spec, *arg)
                out = (out, sim.next_slice)
            elif cmd == "stop":
                conn.send(("ok", None))
                return
            else:
                raise ValueError(f"unknown planner call {cmd!r}")
            conn.send(("ok", out))
        except Exception as exc:  # the server raises it where it called
            conn.send(("error", exc))


class ProcessPlanner(Planner):
    """The simulation in a spawned child process, so that planning never holds the server's GIL."""

    def __init__(self, spec: dict[str, Any], warm: bool = True):
        super().__init__(spec)
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(
            target=_child, args=(child, spec, warm), daemon=True, name=f"hyperdvrp-planner-{spec['name']}"
        )
        self._proc.start()
        child.close()
        self._lock = threading.Lock()
        if not self._conn.poll(300) or self._conn.recv()[0] != "ready":  # imports and kernels: seconds
            self._proc.kill()
            raise RuntimeError(f"the planner process of day {spec['name']!r} did not start")

    def _call(self, cmd: str, arg: Any = None) -> Any:
        with self._lock:
            self._conn.send((cmd, arg))
            status, out = self._conn.recv()
        if status == "error":
            raise out
        return out

    def submit(self, request: Request) -> Admission:
        return self._call("submit", request)

    def plan(self, deadline: float | None) -> Planned:
        out = self._call("plan", deadline)
        self.next_slice += 1
        return out

    def restore(self, sim_rows: list[RequestRow], slices: list[SliceRow], exact: bool) -> str | None:
        why, self.next_slice = self._call("restore", (sim_rows, slices, exact))
        return why

    def close(self) -> None:
        try:
            self._call("stop")
        except (OSError, EOFError, BrokenPipeError):
            pass
        self._proc.join(5)
        if self._proc.is_alive():
            self._proc.kill()
        self._conn.close()


def warm_up() -> None:
    """Plan a small day with every algorithm, so that compiling their kernels (which holds the GIL for
    seconds) happens before the server listens rather than during a real day's first slices.

    The day is c50's morning, with a budget that lets every phase of every algorithm run (2MPSO
    decodes its best particle only when it beats the greedy continuation, which on a random toy day
    it may never do): a kernel first called during a real day's slice loads after the optimizer has
    checked its deadline, and makes that slice late.
    """
    import numpy as np

    from ..algorithms import ALGORITHMS, default_config
    from ..core import instance_request, known_at_start, load_instance

    inst = load_instance("c50")
    for name in ALGORITHMS:
        cfg = default_config(name, budget=4000, slices=4)
        sim = DaySimulation(
            tuple(inst.coords[0]), inst.capacity, inst.day_length, make_algorithm(name), cfg, 0, "warm-up"
        )
        for i in np.flatnonzero(known_at_start(inst, cfg.cutoff)):
            sim.submit(instance_request(inst, int(i)))
        while not sim.closed:
            sim.plan_slice()


def make_planner(spec: dict[str, Any], kind: str) -> Planner:
    """``"process"``: a planner process of the day's own; ``"thread"``: in this process."""
    if kind == "process":
        return ProcessPlanner(spec)
    if kind == "thread":
        return LocalPlanner(spec)
    raise ValueError(f"planner must be 'process' or 'thread', got {kind!r}")
