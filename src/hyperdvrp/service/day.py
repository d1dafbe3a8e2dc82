"""One working day in the service: a :class:`~hyperdvrp.simulation.DaySimulation` driven from outside.

The simulation decides everything (admission, reveal, planning, commitment);
this module only feeds it the posted requests and the slice boundaries,
writes what it decided to :class:`~hyperdvrp.service.storage.ServiceStorage`
and then reports it.  Fed the same requests in the same order between the
same slices with the same seed, it is exactly :func:`hyperdvrp.simulation.simulate`.

Concurrency: everything here runs on the event loop except
:meth:`Day._plan_sync` (one slice), which runs in a worker thread that
plans in-process or waits on the day's planner process
(:mod:`~hyperdvrp.service.planner`).  Request rows go to disk through the
service's group writer, off the loop.  The HTTP answers are built from
:class:`DayView`, which only the event loop updates, and only after the
storage holds what it shows; the simulation itself is touched by one side
at a time, guarded by :attr:`Day.cond`.
While a real-clock slice plans, a post is answered at once when the
simulation can tell its admission without the plan
(:meth:`DaySimulation.plan_free_admission`), and submitted when the slice
is done; otherwise the post waits for the slice.
"""

from __future__ import annotations

import asyncio
import logging
import math
import time as _time
from collections.abc import AsyncIterator
from dataclasses import dataclass, field
from typing import Any

from ..core import Admission, CommittedStop, Request, SimulationConfig, max_visits
from ..core.constants import SLACK
from .planner import Planner, make_planner
from .storage import DayRow, GroupCommit, RequestRow, ServiceStorage, SliceRow

__all__ = ["ServiceError", "Event", "DayView", "Day", "REASON_CUTOFF", "REASON_CLOSED"]

log = logging.getLogger("hyperdvrp.service")

REASON_CUTOFF = "it was posted at {t:g}, after the cut-off {cut:g} (cutoff {cutoff:g} of the day {T:g})"
REASON_CLOSED = "the day closed before it could be planned"


class ServiceError(Exception):
    """A request the service refuses: ``status`` is the HTTP code, the message one sentence."""

    def __init__(self, status: int, message: str):
        super().__init__(message)
        self.status = status


@dataclass(frozen=True)
class Event:
    """One server-sent event: ``id`` counts from 1 within the day."""

    id: int
    name: str
    data: dict[str, Any]


@dataclass
class _Req:
    id: int
    body: dict[str, float]
    posted: float
    accepted: bool
    slice: int | None
    reason: str | None
    stop: CommittedStop | None = None

    def admission(self) -> dict[str, Any]:
        if self.accepted:
            return {"request": self.id, "status": "accepted", "slice": self.slice}
        return {"request": self.id, "status": "rejected", "reason": self.reason}


@dataclass
class DayView:
    """What the GET endpoints show, updated only with what the storage already holds."""

    depot: tuple[float, float]
    n_slices: int
    requests: dict[int, _Req] = field(default_factory=dict)
    vehicles: list[list[CommittedStop]] = field(default_factory=list)
    tentative: list[list[int]] = field(default_factory=list)
    planned: int = 0
    distance: float = 0.0
    result: dict[str, Any] | None = None
    events: list[Event] = field(default_factory=list)
    subscribers: set[asyncio.Queue] = field(default_factory=set)

    @property
    def closed(self) -> bool:
        return self.planned >= self.n_slices

    def emit(self, name: str, data: dict[str, Any]) -> None:
        ev = Event(len(self.events) + 1, name, data)
        self.events.append(ev)
        for q in self.subscribers:
            q.put_nowait(ev)

    def add_request(self, row: RequestRow) -> None:
        req = _Req(row.id, row.body, row.posted, row.accepted, row.slice, row.reason)
        self.requests[row.id] = req
        self.emit("accepted" if row.accepted else "rejected", {**req.admission(), "posted": row.posted})

    def _point(self, request: int | None) -> tuple[float, float]:
        if request is None:
            return self.depot
        b = self.requests[request].body
        return (b["x"], b["y"])

    def apply_slice(self, row: SliceRow, result: dict[str, Any] | None = None) -> None:
        self.planned = row.slice + 1
        self.emit("slice", {"slice": row.slice, "time": row.time, "evaluations": row.evaluations, "late": row.late})
        for c in row.commits:
            while len(self.vehicles) <= c.vehicle:
                self.vehicles.append([])
            route = self.vehicles[c.vehicle]
            prev = self._point(route[-1].request if route else None)
            self.distance += math.dist(prev, self._point(c.request))
            route.append(c)
            self.requests[c.request].stop = c
            self.emit(
                "committed", {"vehicle": c.vehicle, "request": c.request, "depart": c.depart, "arrival": c.arrival}
            )
        self.tentative = row.tentative
        if result is not None:
            self.result = result
            self.emit("closed", {"total_distance": result["total_distance"], "vehicles": result["vehicles"]})

    # -- what the endpoints answer ------------------------------------------------------------------

    def state(self, req: _Req, now: float) -> str:
        if not req.accepted:
            return "rejected"
        if req.stop is not None:
            return "served" if req.stop.arrival <= now + SLACK else "committed"
        return "pending" if req.slice is not None and req.slice < self.planned else "known"

    def counts(self, now: float) -> dict[str, int]:
        out = {"pending": 0, "committed": 0, "served": 0, "rejected": 0}
        for req in self.requests.values():
            s = self.state(req, now)
            if s in out:
                out[s] += 1
        return out

    def request_list(self, now: float) -> list[dict[str, Any]]:
        return [
            {
                "id": r.id,
                **r.body,
                "posted": r.posted,
                "state": self.state(r, now),
                "slice": r.slice,
                "reason": r.reason,
            }
            for r in self.requests.values()
        ]

    def position(self, k: int, now: float) -> tuple[float, float]:
        """Where vehicle ``k`` is at ``now``: along the committed leg it drives, or where it waits."""
        prev = self.depot
        for c in self.vehicles[k]:
            here = self._point(c.request)
            if now < c.depart:
                return prev
            if now < c.arrival:
                f = (now - c.depart) / (c.arrival - c.depart)
                return (prev[0] + f * (here[0] - prev[0]), prev[1] + f * (here[1] - prev[1]))
            prev = here
        if self.result is not None and self.vehicles[k]:  # the day is over: it drives back to the depot
            last = self.vehicles[k][-1]
            leave = last.arrival + self.requests[last.request].body["service"]
            back = leave + math.dist(prev, self.depot)
            if now >= back:
                return self.depot
            if now > leave:
                f = (now - leave) / (back - leave)
                return (prev[0] + f * (self.depot[0] - prev[0]), prev[1] + f * (self.depot[1] - prev[1]))
        return prev

    def vehicle(self, k: int, now: float) -> dict[str, Any]:
        committed = self.vehicles[k] if k < len(self.vehicles) else []
        tentative = self.tentative[k] if k < len(self.tentative) else []
        x, y = self.position(k, now) if k < len(self.vehicles) else self.depot
        return {
            "vehicle": k,
            "committed": [{"request": c.request, "depart": c.depart, "arrival": c.arrival} for c in committed],
            "tentative": list(tentative),
            "position": {"x": x, "y": y},
        }

    def n_vehicles(self) -> int:
        """Vehicles with committed stops, then the planned ones that have not left yet."""
        return max(len(self.vehicles), sum(1 for k, t in enumerate(self.tentative) if t or k < len(self.vehicles)))


class Day:
    """A day in progress: its simulation, its view, its clock, and the lock between them."""

    def __init__(
        self, row: DayRow, storage: ServiceStorage, writer: GroupCommit | None = None, planner: str = "thread"
    ):
        spec = row.spec
        self.id = row.id
        self.spec = spec
        self.storage = storage
        self.writer = writer
        self.created = row.created
        self.config = SimulationConfig(**spec["config"])
        self.day_length = float(spec["day_length"])
        self.mode: str = spec["clock"]["mode"]
        self.speed: float = float(spec["clock"].get("speed", 1.0))
        self.time_limit: float | None = spec.get("time_limit")
        self.view = DayView((spec["depot"]["x"], spec["depot"]["y"]), self.config.slices)
        self.manual_time = row.time
        self.cond = asyncio.Condition()
        self.planning: int | None = None
        self._backlog: list[tuple[Request, Admission]] = []
        self._inflight: dict[int, tuple[RequestRow, asyncio.Future]] = {}  # decided, not yet on disk
        self._seq = 0
        self.planner_kind = planner
        self.sim: Planner | None = None  # the day's simulation, wherever it runs
        self.task: asyncio.Task | None = None
        self.late_slices = 0

    # -- construction -------------------------------------------------------------------------------

    def start_planner(self) -> None:
        """Start the day's simulation (blocking: a planner process takes seconds to start)."""
        self.sim = make_planner(self.spec, self.planner_kind)

    def restore(self) -> None:
        """Rebuild the view from the storage, then the simulation (blocking: run it in a thread).

        An open manual-clock day's simulation is recomputed slice by slice
        with the same seed and checked against every stored admission and
        commitment.  When it cannot be (a real clock stopped slices early),
        the stored plans are replayed instead (:class:`~.planner.Resumed`):
        the commitments stay exactly as they were.
        """
        requests = self.storage.requests(self.id)
        slices = self.storage.slices(self.id)
        self._seq = max((r.seq for r in requests), default=0)
        # the event history in the order it happened: a slice's requests come before it
        by_slice: dict[int, list[RequestRow]] = {}
        for r in requests:
            s = r.slice if r.slice is not None else self._slice_of(r.posted)
            by_slice.setdefault(min(s, self.config.slices), []).append(r)
        result = self.stored_result()
        for s in range(self.config.slices + 1):
            for r in by_slice.get(s, []):
                self.view.add_request(r)
            if s < len(slices):
                last = slices[s].slice == self.config.slices - 1
                self.view.apply_slice(slices[s], result if last else None)
        self.late_slices = sum(1 for s in slices if s.late)
        if self.view.closed:
            return
        self.start_planner()
        assert self.sim is not None
        why = self.sim.restore([r for r in requests if r.source == "sim"], slices, exact=self.mode == "manual")
        if why is not None and self.mode == "manual":
            log.warning(
                "day %s: %s; restored from its stored plans instead (it keeps every commitment but "
                "will no longer equal an offline run)",
                self.id,
                why,
            )
        log.info("day %s restored at slice %d of %d", self.id, self.sim.next_slice, self.config.slices)

    def stored_result(self) -> dict[str, Any] | None:
        for row in self.storage.days():
            if row.id == self.id:
                return row.result
        return None

    # -- time ---------------------------------------------------------------------------------------

    def now(self) -> float:
        """The day's time: the manual clock's, or wall time since the start times the speed."""
        if self.mode == "manual":
            return self.manual_time
        return min(max(0.0, (_time.time() - self.created) * self.speed), self.day_length)

    def _slice_of(self, t: float) -> int:
        """The slice a request posted at ``t`` is revealed at: the first boundary ``t_s >= t``."""
        return min(math.ceil(t * self.config.slices / self.day_length), self.config.slices)

    def wall_of(self, t: float) -> float:
        """The wall time (time.time()) at which the real clock reads ``t``."""
        return self.created + t / self.speed

    # -- requests -----------------------------------------------------------------------------------

    def first_admissions(self, requests: list[Request]) -> list[RequestRow]:
        """Submit the requests known at creation (slice 0) and return their rows (not stored yet)."""
        assert self.sim is not None
        rows = []
        for req in requests:
            adm = self.sim.submit(req)
            self._seq += 1
            rows.append(
                RequestRow(
                    self.id, self._seq, req.id, _body(req), 0.0, "sim", adm.accepted, adm.slice, adm.reason or None
                )
            )
        return rows

    async def post(self, requests: list[Request]) -> list[dict[str, Any]]:
        """Admit posted requests, idempotent by id; the answer once every row it reports is on disk.

        Admission is decided under :attr:`cond`, in the order posts come;
        the rows go to the group writer and the lock is released while
        they are written, so other posts are decided meanwhile.
        """
        assert self.writer is not None
        async with self.cond:
            if self.view.closed and any(r.id not in self.view.requests for r in requests):
                raise ServiceError(409, f"day {self.id} is closed: no request can be added")
            bodies: dict[int, dict[str, float]] = {}
            for req in requests:
                known = self._known_body(req.id)
                known = known if known is not None else bodies.setdefault(req.id, _body(req))
                if known != _body(req):
                    raise ServiceError(409, f"request {req.id} was already posted with other content")
            self._check_room(len(bodies))
            answers: list[RequestRow | dict[str, Any]] = []
            waits: list[asyncio.Future] = []
            rows: list[RequestRow] = []
            for req in requests:
                old = self.view.requests.get(req.id)
                if old is not None:
                    answers.append(old.admission())
                    continue
                if req.id in self._inflight:
                    row, fut = self._inflight[req.id]
                    answers.append(row)
                    waits.append(fut)
                    continue
                admitted = await self._admit(req, rows, waits)
                if admitted is None:
                    answers.append({"request": req.id, "status": "rejected", "reason": REASON_CLOSED})
                    continue
                rows.append(admitted)
                answers.append(admitted)
            self._enqueue(rows, waits)
        if waits:
            await asyncio.gather(*waits)
        return [self._row_admission(a) if isinstance(a, RequestRow) else a for a in answers]

    def _check_room(self, fresh: int) -> None:
        """Refuse a post whose new requests would take the day past the visits an instance may hold.

        The night job replays the day as an instance file, which the reader
        limits to :func:`max_visits` visits; a day that held more could never
        be replayed, nor learned from.
        """
        limit = max_visits()
        held = len(self.view.requests) + len(self._inflight)
        if held + fresh > limit:
            raise ServiceError(
                409,
                f"day {self.id} holds {held} requests and {fresh} more would pass the {limit} a day may hold "
                "(HYPERDVRP_MAX_VISITS)",
            )

    def _known_body(self, rid: int) -> dict[str, float] | None:
        old = self.view.requests.get(rid)
        if old is not None:
            return old.body
        if rid in self._inflight:
            return self._inflight[rid][0].body
        return None

    def _enqueue(self, rows: list[RequestRow], waits: list[asyncio.Future]) -> None:
        """Hand the decided rows to the writer (nothing is reported before they are on disk)."""
        if rows:
            assert self.writer is not None
            batch = list(rows)
            fut = self.writer.enqueue(batch)
            for row in batch:
                self._inflight[row.id] = (row, fut)
            # shown once written, even if the poster has gone: a slice may commit them
            fut.add_done_callback(lambda f: self._written(batch, f))
            waits.append(fut)
            rows.clear()

    def _written(self, rows: list[RequestRow], fut: asyncio.Future) -> None:
        if fut.cancelled() or fut.exception() is not None:
            return
        for row in rows:
            self._inflight.pop(row.id, None)
            if row.id not in self.view.requests:
                self.view.add_request(row)

    @staticmethod
    def _row_admission(row: RequestRow) -> dict[str, Any]:
        if row.accepted:
            return {"request": row.id, "status": "accepted", "slice": row.slice}
        return {"request": row.id, "status": "rejected", "reason": row.reason}

    async def _admit(self, req: Request, rows: list[RequestRow], waits: list[asyncio.Future]) -> RequestRow | None:
        """Decide one request (``cond`` held); ``None`` when the day closed meanwhile."""
        t = self.now()
        cut = self.config.cutoff * self.day_length
        if t > cut:
            self._seq += 1
            reason = REASON_CUTOFF.format(t=t, cut=cut, cutoff=self.config.cutoff, T=self.day_length)
            return RequestRow(self.id, self._seq, req.id, _body(req), t, "service", False, None, reason)
        while True:
            if self.sim is None or self.sim.closed and self.planning is None:
                return None
            target = self._slice_of(self.now())
            nxt = self.sim.next_slice if self.planning is None else self.planning + 1
            target = max(target, nxt)
            if target >= self.config.slices:
                return None
            if self.planning is None and target == self.sim.next_slice:
                adm = self.sim.submit(req)
                break
            if self.planning is not None and target == self.planning + 1:
                pred = self.sim.plan_free_admission(req, target)
                if pred is not None:
                    self._backlog.append((req, pred))
                    adm = pred
                    break
            self._enqueue(rows, waits)  # what is decided goes to disk while this one waits for the planner
            await self.cond.wait()
        self._seq += 1  # posted: when it came, even if it then waited for the planner
        return RequestRow(self.id, self._seq, req.id, _body(req), t, "sim", adm.accepted, adm.slice, adm.reason or None)

    # -- planning -----------------------------------------------------------------------------------

    async def _flush(self) -> None:
        """Every request the slice will reveal is on disk before it is planned."""
        if self.writer is not None:
            await self.writer.flush()

    def _plan_sync(self, deadline: float | None, next_wall: float | None) -> tuple[SliceRow, dict | None]:
        """Plan the next slice and store it with its commitments (worker thread)."""
        assert self.sim is not None
        planned = self.sim.plan(deadline)
        report = planned.report
        late = next_wall is not None and _time.time() > next_wall
        row = SliceRow(report.slice, report.time, report.evaluations, planned.tentative, late, list(report.committed))
        self.storage.add_slice(self.id, row, _time.time(), planned.result)
        return row, planned.result

    def _after_slice(self, row: SliceRow, result: dict | None) -> None:
        """Show a stored slice, then submit the requests answered while it planned (``cond`` held)."""
        assert self.sim is not None
        self.view.apply_slice(row, result)
        if row.late:
            self.late_slices += 1
        backlog, self._backlog = self._backlog, []
        for req, pred in backlog:
            adm = self.sim.submit(req)
            if (adm.accepted, adm.slice, adm.reason) != (pred.accepted, pred.slice, pred.reason):
                raise RuntimeError(
                    f"request {req.id}: admitted otherwise than answered while slice {row.slice} planned"
                )

    async def advance(self, t: float) -> None:
        """Manual clock: plan every slice boundary before ``t`` (all of them from the end of the day)."""
        if self.mode != "manual":
            raise ServiceError(409, f"day {self.id} runs on the real clock; only a manual clock can be set")
        async with self.cond:
            if self.view.closed:
                raise ServiceError(409, f"day {self.id} is closed")
            if t < self.manual_time - SLACK:
                raise ServiceError(409, f"the clock reads {self.manual_time:g}; it cannot go back to {t:g}")
            target = self.config.slices if t >= self.day_length else self._slice_of(t)
            assert self.sim is not None
            while self.sim.next_slice < target:
                self.planning = self.sim.next_slice
                try:
                    await self._flush()
                    row, result = await asyncio.to_thread(self._plan_sync, None, None)
                finally:
                    self.planning = None
                self._after_slice(row, result)
            self.manual_time = min(max(t, self.manual_time), self.day_length)
            await asyncio.to_thread(self.storage.set_time, self.id, self.manual_time)

    async def run_real_clock(self, margin: float = 0.05) -> None:
        """Real clock: plan slice ``s`` from the wall time of ``t_s``, due before ``t_{s+1}``.

        The deadline is the next boundary less ``margin`` (at most a tenth of
        a slice), or ``time_limit`` after the start if that comes first.
        """
        assert self.sim is not None
        slice_wall = self.day_length / self.config.slices / self.speed
        margin = min(margin, 0.1 * slice_wall)
        while not self.sim.closed:
            s = self.sim.next_slice
            wait = self.wall_of(self.sim.slice_time(s)) - _time.time()
            if wait > 0:
                await asyncio.sleep(wait)
            next_wall = self.wall_of(self.sim.slice_time(s + 1))
            due = next_wall - margin
            if self.time_limit is not None:
                due = min(due, _time.time() + self.time_limit)
            deadline = _time.monotonic() + max(0.0, due - _time.time())
            async with self.cond:
                self.planning = s
                self.cond.notify_all()
            try:
                await self._flush()
                row, result = await asyncio.to_thread(self._plan_sync, deadline, next_wall)
            except BaseException:
                async with self.cond:
                    self.planning = None
                    self.cond.notify_all()
                raise
            async with self.cond:
                self.planning = None
                self._after_slice(row, result)
                self.cond.notify_all()

    # -- reading ------------------------------------------------------------------------------------

    def status(self) -> dict[str, Any]:
        now = self.now()
        return {
            "id": self.id,
            "name": self.spec["name"],
            "time": now,
            "day_length": self.day_length,
            "slice": self.view.planned,
            "n_slices": self.config.slices,
            "algorithm": self.spec["chosen"],
            "choice": self.spec.get("choice"),
            "closed": self.view.closed,
            "counts": self.view.counts(now),
            "distance_committed": self.view.distance,
        }

    def plan(self) -> dict[str, Any]:
        now = self.now()
        return {
            "time": now,
            "depot": {"x": self.view.depot[0], "y": self.view.depot[1]},
            "vehicles": [self.view.vehicle(k, now) for k in range(self.view.n_vehicles())],
        }

    async def events(self, since: int = 0, heartbeat: float = 15.0) -> AsyncIterator[Event | None]:
        """Every event after id ``since``, then the new ones as they come; ``None`` is a heartbeat."""
        q: asyncio.Queue = asyncio.Queue()
        history = list(self.view.events[since:])
        self.view.subscribers.add(q)
        try:
            for ev in history:
                yield ev
                if ev.name == "closed":
                    return
            while True:
                try:
                    ev = await asyncio.wait_for(q.get(), heartbeat)
                except TimeoutError:
                    yield None
                    continue
                yield ev
                if ev.name == "closed":
                    return
        finally:
            self.view.subscribers.discard(q)


def _body(req: Request) -> dict[str, float]:
    return {"x": float(req.x), "y": float(req.y), "demand": float(req.demand), "service": float(req.service)}


def request_from(x: Any) -> Request:
    """A :class:`Request` from a validated ``RequestIn`` (or anything with its fields)."""
    return Request(int(x.id), float(x.x), float(x.y), float(x.demand), float(x.service))
