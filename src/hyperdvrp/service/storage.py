"""The service's durable state: days, requests, planned slices and committed stops, in SQLite.

The tables live in the results store's file (opened through
:class:`hyperdvrp.store.ResultsStore` first, so a foreign file is refused
and a missing one is created as a proper store), next to its ``runs`` table,
so that ``hyperdvrp train`` finds the finished days and stores its runs in
one place.  WAL with ``synchronous=FULL``: every write below is committed,
and on disk, when the call returns.  The service calls them *before* it
answers or emits the event that reports what they record; that is the whole
of its crash safety.

Rows are only ever inserted, except a day's clock time, its closing and
its result.
"""

from __future__ import annotations

import asyncio
import json
import sqlite3
import threading
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core import CommittedStop
from ..experiments import ResultsStore

__all__ = ["DayRow", "RequestRow", "SliceRow", "ServiceStorage", "GroupCommit"]

_SCHEMA = """
CREATE TABLE IF NOT EXISTS service_days (
    id         TEXT PRIMARY KEY,
    seq        INTEGER NOT NULL,            -- creation order
    spec       TEXT    NOT NULL,            -- JSON: the normalized POST /days body and the settings used
    created    REAL    NOT NULL,            -- wall time (time.time()) the day started: the real clock's origin
    time       REAL    NOT NULL DEFAULT 0,  -- the manual clock's time
    closed     INTEGER NOT NULL DEFAULT 0,
    result     TEXT                         -- JSON of Result.to_dict() once closed
);
CREATE TABLE IF NOT EXISTS service_requests (
    day        TEXT    NOT NULL,
    seq        INTEGER NOT NULL,            -- order of submission to the simulation
    id         INTEGER NOT NULL,
    body       TEXT    NOT NULL,            -- JSON {x, y, demand, service}
    posted     REAL    NOT NULL,            -- day time it was posted at
    source     TEXT    NOT NULL,            -- 'sim': submitted to the DaySimulation; 'service': refused before
    accepted   INTEGER NOT NULL,
    slice      INTEGER,
    reason     TEXT,
    PRIMARY KEY (day, id)
);
CREATE TABLE IF NOT EXISTS service_slices (
    day         TEXT    NOT NULL,
    slice       INTEGER NOT NULL,
    time        REAL    NOT NULL,
    evaluations INTEGER NOT NULL,
    tentative   TEXT    NOT NULL,           -- JSON: DaySimulation.tentative() right after planning
    planned_at  REAL    NOT NULL,           -- wall time planning ended
    late        INTEGER NOT NULL DEFAULT 0, -- real clock: finished after the next boundary
    PRIMARY KEY (day, slice)
);
CREATE TABLE IF NOT EXISTS service_commits (
    day        TEXT    NOT NULL,
    slice      INTEGER NOT NULL,
    seq        INTEGER NOT NULL,            -- order within the slice
    vehicle    INTEGER NOT NULL,
    request    INTEGER NOT NULL,
    depart     REAL    NOT NULL,
    arrival    REAL    NOT NULL,
    PRIMARY KEY (day, request)
);
"""


@dataclass(frozen=True)
class DayRow:
    id: str
    spec: dict[str, Any]
    created: float
    time: float
    closed: bool
    result: dict[str, Any] | None


@dataclass(frozen=True)
class RequestRow:
    day: str
    seq: int
    id: int
    body: dict[str, float]
    posted: float
    source: str
    accepted: bool
    slice: int | None
    reason: str | None


@dataclass(frozen=True)
class SliceRow:
    slice: int
    time: float
    evaluations: int
    tentative: list[list[int]]
    late: bool
    commits: list[CommittedStop]


class ServiceStorage:
    """One connection, shared by the event loop and the planning threads under a lock."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        ResultsStore(self.path).close()  # refuses a foreign file, creates a missing store
        self._conn = sqlite3.connect(self.path, timeout=30.0, isolation_level=None, check_same_thread=False)
        self._conn.execute("PRAGMA journal_mode = WAL")
        self._conn.execute("PRAGMA synchronous = FULL")
        self._conn.executescript(_SCHEMA)
        self._lock = threading.Lock()

    def close(self) -> None:
        with self._lock:
            self._conn.close()

    def _tx(self, statements: Iterable[tuple[str, tuple]]) -> None:
        with self._lock:
            self._conn.execute("BEGIN IMMEDIATE")
            try:
                for sql, args in statements:
                    self._conn.execute(sql, args)
            except BaseException:
                self._conn.execute("ROLLBACK")
                raise
            self._conn.execute("COMMIT")

    # -- writes ------------------------------------------------------------------------------------

    def add_day(self, day_id: str, spec: dict[str, Any], created: float, requests: list[RequestRow]) -> None:
        """The day and its morning requests, in one transaction: a day exists with all of them or not at all."""
        seq = "(SELECT coalesce(max(seq), 0) + 1 FROM service_days)"
        self._tx(
            [
                (
                    f"INSERT INTO service_days (id, seq, spec, created) VALUES (?, {seq}, ?, ?)",
                    (day_id, json.dumps(spec), created),
                )
            ]
            + [_request_insert(r) for r in requests]
        )

    def add_requests(self, rows: list[RequestRow]) -> None:
        if rows:
            self._tx([_request_insert(r) for r in rows])

    def add_slice(self, day: str, row: SliceRow, planned_at: float, result: dict[str, Any] | None = None) -> None:
        """A planned slice with its commits (and, for the last one, the day's result), atomically."""
        statements: list[tuple[str, tuple]] = [
            (
                "INSERT INTO service_slices (day, slice, time, evaluations, tentative, planned_at, late) "
                "VALUES (?, ?, ?, ?, ?, ?, ?)",
                (day, row.slice, row.time, row.evaluations, json.dumps(row.tentative), planned_at, int(row.late)),
            ),
        ] + [
            (
                "INSERT INTO service_commits (day, slice, seq, vehicle, request, depart, arrival) "
                "VALUES (?, ?, ?, ?, ?, ?, ?)",
                (day, row.slice, k, c.vehicle, c.request, c.depart, c.arrival),
            )
            for k, c in enumerate(row.commits)
        ]
        if result is not None:
            statements.append(
                ("UPDATE service_days SET closed = 1, result = ? WHERE id = ?", (json.dumps(result), day))
            )
        self._tx(statements)

    def set_time(self, day: str, time: float) -> None:
        self._tx([("UPDATE service_days SET time = ? WHERE id = ?", (time, day))])

    # -- reads -------------------------------------------------------------------------------------

    def _rows(self, sql: str, args: tuple = ()) -> list[tuple]:
        with self._lock:
            return self._conn.execute(sql, args).fetchall()

    def days(self, closed: bool | None = None) -> list[DayRow]:
        sql = "SELECT id, spec, created, time, closed, result FROM service_days"
        if closed is not None:
            sql += f" WHERE closed = {int(closed)}"
        return [
            DayRow(i, json.loads(spec), created, time, bool(c), json.loads(res) if res else None)
            for i, spec, created, time, c, res in self._rows(sql + " ORDER BY seq")
        ]

    def requests(self, day: str) -> list[RequestRow]:
        rows = self._rows(
            "SELECT day, seq, id, body, posted, source, accepted, slice, reason "
            "FROM service_requests WHERE day = ? ORDER BY seq",
            (day,),
        )
        return [RequestRow(d, s, i, json.loads(b), p, src, bool(a), sl, r) for d, s, i, b, p, src, a, sl, r in rows]

    def slices(self, day: str) -> list[SliceRow]:
        commits: dict[int, list[CommittedStop]] = {}
        for s, v, r, dep, arr in self._rows(
            "SELECT slice, vehicle, request, depart, arrival FROM service_commits WHERE day = ? ORDER BY slice, seq",
            (day,),
        ):
            commits.setdefault(s, []).append(CommittedStop(v, r, dep, arr))
        return [
            SliceRow(s, t, ev, json.loads(tent), bool(late), commits.get(s, []))
            for s, t, ev, tent, late in self._rows(
                "SELECT slice, time, evaluations, tentative, late FROM service_slices WHERE day = ? ORDER BY slice",
                (day,),
            )
        ]


def _request_insert(r: RequestRow) -> tuple[str, tuple]:
    return (
        "INSERT INTO service_requests (day, seq, id, body, posted, source, accepted, slice, reason) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
        (r.day, r.seq, r.id, json.dumps(r.body), r.posted, r.source, int(r.accepted), r.slice, r.reason),
    )


class GroupCommit:
    """Request rows written off the event loop, many posts to one transaction (one fsync).

    :meth:`enqueue` returns a future that is done once the rows are
    committed; a post answers only then.  Rows are written in the order
    they were enqueued.  One writer for the whole service: under load, 20
    concurrent posts share one fsync instead of queueing behind 20.
    """

    def __init__(self, storage: ServiceStorage):
        self.storage = storage
        self._rows: list[RequestRow] = []
        self._waiters: list[asyncio.Future] = []
        self._task: asyncio.Task | None = None

    def enqueue(self, rows: list[RequestRow]) -> asyncio.Future:
        fut = asyncio.get_running_loop().create_future()
        self._rows.extend(rows)
        self._waiters.append(fut)
        if self._task is None or self._task.done():
            self._task = asyncio.create_task(self._drain())
        return fut

    async def _drain(self) -> None:
        while self._waiters:
            rows, waiters = self._rows, self._waiters
            self._rows, self._waiters = [], []
            try:
                await asyncio.to_thread(self.storage.add_requests, rows)
            except Exception as exc:  # every post of the batch fails, none is answered as accepted
                for w in waiters:
                    if not w.done():
                        w.set_exception(exc)
                continue
            for w in waiters:
                if not w.done():
                    w.set_result(None)

    async def flush(self) -> None:
        """Wait until every row enqueued so far is on disk (before a slice reveals them)."""
        await self.enqueue([])  # batches are written in order: once this one is done, so are all before it
