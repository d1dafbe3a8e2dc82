"""The results store: one SQLite row per finished run, written as soon as it ends.

An experiment is a grid of independent runs, each identified by
:class:`RunKey` ``(instance, algorithm, config_hash, seed)``.  The store is the
experiment's only state: a run is in it exactly when it finished, so an
interrupted experiment resumes by skipping the keys already stored, and
several readers (``experiment summary``, the hyper-heuristic) can look at
it while a run writes.

File format
-----------
A plain SQLite database in WAL mode with ``PRAGMA application_id`` set to
:data:`APPLICATION_ID` and ``PRAGMA user_version`` to :data:`SCHEMA_VERSION`.
The application id is what tells a results store from any other file: it is
read from the file header *before* SQLite opens the file, so a text file or
somebody else's database is refused without a byte written to it.  A new
store is built under a temporary name and linked into place, so a reader
never sees a half-initialised one.

Durability
----------
Every :meth:`ResultsStore.add` is its own transaction with
``synchronous=FULL``: once it returns, the run survives the writer being
killed (``SIGKILL``) and, on a sane file system, a power cut.  Rows are never
updated; a key already present is left as it is (``INSERT OR IGNORE``).

The configuration hash covers what a run was asked to do (simulation
settings and algorithm parameters), not the code that did it: the package
version is recorded per row, but a new version does not re-run stored keys.
Use a new store to compare versions.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, Iterable, NamedTuple

from .errors import HyperdvrpError

__all__ = [
    "DEFAULT_STORE",
    "APPLICATION_ID",
    "SCHEMA_VERSION",
    "StoreError",
    "NotAResultsStoreError",
    "StoreNotFoundError",
    "RunKey",
    "RunRecord",
    "ResultsStore",
    "check_store",
    "config_hash",
]

#: where the command line keeps its results unless told otherwise (relative: the working directory)
DEFAULT_STORE = "hyperdvrp.sqlite"
#: ``PRAGMA application_id`` of a results store: ASCII ``"HDVR"``
APPLICATION_ID = 0x48445652
#: ``PRAGMA user_version``: the layout of the ``runs`` table this code reads and writes
SCHEMA_VERSION = 1

_SQLITE_MAGIC = b"SQLite format 3\x00"

_SCHEMA = """
CREATE TABLE runs (
    id             INTEGER PRIMARY KEY,
    instance       TEXT    NOT NULL,
    algorithm      TEXT    NOT NULL,
    config_hash    TEXT    NOT NULL,
    seed           INTEGER NOT NULL,
    config         TEXT    NOT NULL,  -- JSON {"simulation": {...}, "params": {...}}
    budget         INTEGER NOT NULL,
    total_distance REAL    NOT NULL,
    vehicles       INTEGER NOT NULL,
    evaluations    INTEGER NOT NULL,
    wall_time_s    REAL    NOT NULL,
    schedule       TEXT    NOT NULL,  -- JSON list of routes, or {"routes": [...], "rejected": [...]}
    version        TEXT    NOT NULL,  -- hyperdvrp version that ran it
    started_at     TEXT    NOT NULL,  -- ISO 8601, UTC
    finished_at    TEXT    NOT NULL,
    host           TEXT    NOT NULL,
    UNIQUE (instance, algorithm, config_hash, seed)
);
CREATE INDEX runs_by_cell ON runs (instance, algorithm, config_hash);
"""

_COLUMNS = (
    "instance", "algorithm", "config_hash", "seed", "config", "budget", "total_distance",
    "vehicles", "evaluations", "wall_time_s", "schedule", "version", "started_at",
    "finished_at", "host",
)


class StoreError(HyperdvrpError):
    """A results store that cannot be used as asked."""


class NotAResultsStoreError(StoreError):
    """The file exists but is not a hyperdvrp results database (or a newer layout of one)."""


class StoreNotFoundError(StoreError):
    """A store that should exist (to be read) does not."""


class RunKey(NamedTuple):
    """What identifies a run: two runs with the same key are the same run."""

    instance: str
    algorithm: str
    config_hash: str
    seed: int


def config_hash(simulation: dict[str, Any], params: dict[str, Any]) -> str:
    """Hash of a run's full configuration: simulation settings plus algorithm parameters.

    Canonical JSON (sorted keys, no spaces) through SHA-256, first 16 hex
    digits: short enough to read in a table, 64 bits against collisions
    among the handful of configurations one store ever holds.
    """
    text = json.dumps({"simulation": simulation, "params": params}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


@dataclass(frozen=True)
class RunRecord:
    """One finished run as the store holds it (a row of ``runs``).

    Built by the worker that ran it and sent to the one process that writes,
    so it holds plain data only.  ``routes`` is ``Schedule.to_list()`` and
    ``rejected`` the refused requests (``Rejection.to_dict()`` each); both are
    ``None`` on records read with ``schedules=False``.
    """

    instance: str
    algorithm: str
    config_hash: str
    seed: int
    simulation: dict[str, Any]
    params: dict[str, Any]
    total_distance: float
    vehicles: int
    evaluations: int
    wall_time_s: float
    routes: list[dict[str, Any]] | None
    version: str
    started_at: str
    finished_at: str
    host: str
    rejected: list[dict[str, Any]] | None = None

    @property
    def key(self) -> RunKey:
        return RunKey(self.instance, self.algorithm, self.config_hash, self.seed)

    @property
    def budget(self) -> int:
        return int(self.simulation["budget"])


def _read_header(path: Path) -> bytes:
    with path.open("rb") as fh:
        return fh.read(100)


def check_store(path: str | Path) -> bool:
    """Whether ``path`` holds a results store this code can use; ``False`` if it does not exist.

    Reads the file header only (SQLite is not involved), so checking a
    foreign file never modifies it.

    Raises
    ------
    NotAResultsStoreError
        If the file exists and is not a results store: not SQLite, SQLite
        with another (or no) application id, or a schema newer than this
        code's.
    """
    p = Path(path)
    if not p.exists():
        return False
    if p.is_dir():
        raise NotAResultsStoreError(f"{p} is a directory, not a results store")
    header = _read_header(p)
    if len(header) < 100 or not header.startswith(_SQLITE_MAGIC):
        raise NotAResultsStoreError(f"{p} is not a results store (not an SQLite database)")
    app_id = int.from_bytes(header[68:72], "big")
    if app_id != APPLICATION_ID:
        raise NotAResultsStoreError(
            f"{p} is an SQLite database but not a hyperdvrp results store "
            f"(application_id {app_id:#x}, expected {APPLICATION_ID:#x})"
        )
    return True


def _create(path: Path) -> None:
    """Build an empty store next to ``path`` and link it into place atomically.

    The schema and the pragmas are written in rollback-journal mode, so the
    application id is in the main file's header (where :func:`check_store`
    reads it) before the file is visible under its name.  Linking rather
    than renaming keeps a store another process created meanwhile.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.new")
    try:
        conn = sqlite3.connect(tmp)
        try:
            conn.executescript(
                f"PRAGMA application_id = {APPLICATION_ID};\n"
                f"PRAGMA user_version = {SCHEMA_VERSION};\n"
                f"BEGIN;\n{_SCHEMA}\nCOMMIT;\n"
            )
        finally:
            conn.close()
        try:
            os.link(tmp, path)
        except FileExistsError:
            pass  # created by another process meanwhile: use theirs
        except OSError:
            os.replace(tmp, path)  # a file system without hard links
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


class ResultsStore:
    """A results database: add finished runs, list what is stored, read totals.

    Parameters
    ----------
    path
        The SQLite file.
    create
        Create an empty store if ``path`` does not exist (default).  With
        ``False`` a missing store is an error: reading commands must not
        leave empty databases behind.

    Raises
    ------
    NotAResultsStoreError
        If ``path`` is some other file or a store of a newer schema.
    StoreNotFoundError
        If ``path`` does not exist and ``create`` is false.

    Examples
    --------
    >>> with ResultsStore("hyperdvrp.sqlite") as store:            # doctest: +SKIP
    ...     totals = store.totals(algorithm="memso", budget=10**6)
    ...     totals["c50", "memso"]
    [577.6, 580.1, ...]
    """

    def __init__(self, path: str | Path, *, create: bool = True):
        self.path = Path(path)
        if not check_store(self.path):
            if not create:
                raise StoreNotFoundError(f"no results store at {self.path}")
            _create(self.path)
            check_store(self.path)
        self._conn = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
        try:
            version = self._conn.execute("PRAGMA user_version").fetchone()[0]
            if version != SCHEMA_VERSION:
                raise NotAResultsStoreError(
                    f"{self.path} is a results store of schema version {version}; "
                    f"this hyperdvrp reads version {SCHEMA_VERSION}"
                )
            self._conn.execute("PRAGMA journal_mode = WAL")
            self._conn.execute("PRAGMA synchronous = FULL")
        except BaseException:
            self._conn.close()
            raise

    def close(self) -> None:
        self._conn.close()

    def __enter__(self) -> "ResultsStore":
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def __len__(self) -> int:
        return self._conn.execute("SELECT count(*) FROM runs").fetchone()[0]

    def add(self, record: RunRecord) -> bool:
        """Store one finished run and commit it; ``False`` if its key was already stored."""
        if record.routes is None:
            raise ValueError("a record without its schedule cannot be stored")
        values = (
            record.instance,
            record.algorithm,
            record.config_hash,
            record.seed,
            json.dumps({"simulation": record.simulation, "params": record.params}, sort_keys=True),
            record.budget,
            record.total_distance,
            record.vehicles,
            record.evaluations,
            record.wall_time_s,
            json.dumps({"routes": record.routes, "rejected": record.rejected} if record.rejected else record.routes),
            record.version,
            record.started_at,
            record.finished_at,
            record.host,
        )
        cur = self._conn.execute(
            f"INSERT OR IGNORE INTO runs ({', '.join(_COLUMNS)}) VALUES ({', '.join('?' * len(_COLUMNS))})",
            values,
        )
        return cur.rowcount == 1

    def keys(self) -> set[RunKey]:
        """The keys of every stored run: what a resumed experiment skips."""
        rows = self._conn.execute("SELECT instance, algorithm, config_hash, seed FROM runs")
        return {RunKey(*row) for row in rows}

    def _select(
        self,
        columns: str,
        instance: str | None,
        algorithm: str | None,
        config_hash: str | None,
        budget: int | None,
    ) -> Iterable[tuple]:
        where, args = [], []
        for column, value in (
            ("instance", instance),
            ("algorithm", algorithm),
            ("config_hash", config_hash),
            ("budget", budget),
        ):
            if value is not None:
                where.append(f"{column} = ?")
                args.append(value)
        sql = f"SELECT {columns} FROM runs"
        if where:
            sql += " WHERE " + " AND ".join(where)
        return self._conn.execute(sql + " ORDER BY instance, algorithm, config_hash, seed", args)

    def runs(
        self,
        instance: str | None = None,
        algorithm: str | None = None,
        config_hash: str | None = None,
        budget: int | None = None,
        *,
        schedules: bool = False,
    ) -> list[RunRecord]:
        """Stored runs matching every filter given, ordered by key.

        Schedules are left out (``routes=None``) unless ``schedules`` is true:
        they are most of a row's bytes and statistics never need them.
        """
        cols = [c if c != "schedule" or schedules else "NULL" for c in _COLUMNS]
        out = []
        for row in self._select(", ".join(cols), instance, algorithm, config_hash, budget):
            d = dict(zip(_COLUMNS, row))
            config = json.loads(d["config"])
            schedule = json.loads(d["schedule"]) if schedules else None
            if isinstance(schedule, list):  # a day with no rejection keeps the plain list of routes
                schedule = {"routes": schedule, "rejected": []}
            out.append(
                RunRecord(
                    instance=d["instance"],
                    algorithm=d["algorithm"],
                    config_hash=d["config_hash"],
                    seed=d["seed"],
                    simulation=config["simulation"],
                    params=config["params"],
                    total_distance=d["total_distance"],
                    vehicles=d["vehicles"],
                    evaluations=d["evaluations"],
                    wall_time_s=d["wall_time_s"],
                    routes=schedule["routes"] if schedule else None,
                    rejected=schedule["rejected"] if schedule else None,
                    version=d["version"],
                    started_at=d["started_at"],
                    finished_at=d["finished_at"],
                    host=d["host"],
                )
            )
        return out

    def totals(
        self,
        instance: str | None = None,
        algorithm: str | None = None,
        config_hash: str | None = None,
        budget: int | None = None,
    ) -> dict[tuple[str, str], list[float]]:
        """Total distances of the stored runs, by ``(instance, algorithm)``.

        Each list is ordered by configuration hash, then seed.

        This is what the hyper-heuristic trains on.  Without ``config_hash``
        (or ``budget``) runs of different configurations of one algorithm
        are pooled; pass one to compare like with like
        (:meth:`configs` lists what the store holds).
        """
        out: dict[tuple[str, str], list[float]] = {}
        for inst, alg, total in self._select(
            "instance, algorithm, total_distance", instance, algorithm, config_hash, budget
        ):
            out.setdefault((inst, alg), []).append(total)
        return out

    def configs(self) -> dict[str, dict[str, Any]]:
        """Every configuration in the store: hash -> ``{"simulation": ..., "params": ...}``."""
        rows = self._conn.execute("SELECT DISTINCT config_hash, config FROM runs ORDER BY config_hash")
        return {h: json.loads(c) for h, c in rows}
