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

Damage and contention
---------------------
Every SQLite error becomes a one-line :class:`StoreError` naming the file,
and a damaged file is never repaired or rewritten.  A row whose values
cannot be read (JSON that does not parse, a text ``total_distance``) is
skipped by :meth:`ResultsStore.runs` and :meth:`ResultsStore.totals` and
listed, with its run id, in :attr:`ResultsStore.bad_rows`.  A run that
cannot be written (the file is read-only, another process holds the lock
for longer than the busy timeout, the disk is full) is kept by the caller
in a *side file* next to the store (:func:`side_file_path`, JSON lines,
:func:`append_side_file`), which :meth:`ResultsStore.import_side_file`
moves into the store the next time it can be written.

The configuration hash covers what a run was asked to do (simulation
settings and algorithm parameters), not the code that did it: the package
version is recorded per row, but a new version does not re-run stored keys.
Use a new store to compare versions.

Runs without routes
-------------------
A run imported from an archive (:mod:`._archive`) keeps every value but its
routes: its ``schedule`` is ``{"routes": null, "rejected": [...]}`` and its
record's ``routes`` is ``None`` even when read with ``schedules=True``.  It
counts as done for a resumed experiment and for every report, which read the
total distance and the rejected requests only.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import secrets
import sqlite3
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, NamedTuple

from ..core._errors import HyperdvrpError, path_exists, path_is_dir, shorten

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
    "side_file_path",
    "append_side_file",
    "read_side_file",
    "StoreWriteError",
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
    schedule       TEXT    NOT NULL,  -- JSON list of routes, or {"routes": [...] or null, "rejected": [...]}
    version        TEXT    NOT NULL,  -- hyperdvrp version that ran it
    started_at     TEXT    NOT NULL,  -- ISO 8601, UTC
    finished_at    TEXT    NOT NULL,
    host           TEXT    NOT NULL,
    UNIQUE (instance, algorithm, config_hash, seed)
);
CREATE INDEX runs_by_cell ON runs (instance, algorithm, config_hash);
"""

_COLUMNS = (
    "instance",
    "algorithm",
    "config_hash",
    "seed",
    "config",
    "budget",
    "total_distance",
    "vehicles",
    "evaluations",
    "wall_time_s",
    "schedule",
    "version",
    "started_at",
    "finished_at",
    "host",
)


class StoreError(HyperdvrpError):
    """A results store that cannot be used as asked."""


class NotAResultsStoreError(StoreError):
    """The file exists but is not a hyperdvrp results database (or a newer layout of one)."""


class StoreNotFoundError(StoreError):
    """A store that should exist (to be read) does not."""


class StoreWriteError(StoreError):
    """A run could not be written to the store (read-only, locked, full, damaged)."""


def _sqlite_error(path: Path, exc: sqlite3.Error, doing: str) -> StoreError:
    """One line for an SQLite error: what failed, on which file, and that the file is left as it is."""
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    if isinstance(exc, sqlite3.OperationalError) and (
        "locked" in text or "readonly" in text or "full" in text or "unable to open" in text or "disk I/O" in text
    ):
        return StoreWriteError(f"{shorten(path)}: cannot {doing} ({text})")
    return StoreError(
        f"{shorten(path)}: cannot {doing}: the file is damaged or not a results store ({text}); it is left untouched"
    )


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
    if not path_exists(p):
        return False
    if path_is_dir(p):
        raise NotAResultsStoreError(f"{shorten(p)} is a directory, not a results store")
    try:
        header = _read_header(p)
    except OSError as exc:
        raise StoreError(f"{shorten(p)}: cannot read ({exc.strerror or exc})") from None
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
    parent = path.parent if str(path.parent) else Path(".")
    if not path_is_dir(parent):
        raise StoreError(
            f"{shorten(path)}: directory {shorten(parent)} does not exist (a new store is "
            "created in an existing folder)"
        )
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.new")
    try:
        try:
            conn = sqlite3.connect(tmp)
        except sqlite3.Error as exc:
            raise StoreWriteError(f"{shorten(path)}: cannot create the store ({exc})") from None
        try:
            conn.executescript(
                f"PRAGMA application_id = {APPLICATION_ID};\n"
                f"PRAGMA user_version = {SCHEMA_VERSION};\n"
                f"BEGIN;\n{_SCHEMA}\nCOMMIT;\n"
            )
        except sqlite3.Error as exc:
            raise StoreWriteError(f"{shorten(path)}: cannot create the store ({exc})") from None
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

    #: seconds an SQLite call waits for another process's lock before it fails
    BUSY_TIMEOUT = 30.0

    def __init__(self, path: str | Path, *, create: bool = True):
        if not isinstance(path, (str, os.PathLike)):
            raise TypeError(f"the store's path must be a str or a Path, got {type(path).__name__}")
        self.path = Path(path)
        #: ``(run id, reason)`` of every row the last :meth:`runs` or :meth:`totals` skipped
        self.bad_rows: list[tuple[int, str]] = []
        if not check_store(self.path):
            if not create:
                raise StoreNotFoundError(f"no results store at {shorten(self.path)}")
            _create(self.path)
            check_store(self.path)
        try:
            self._conn = sqlite3.connect(self.path, timeout=self.BUSY_TIMEOUT, isolation_level=None)
        except sqlite3.Error as exc:
            raise _sqlite_error(self.path, exc, "open the results store") from None
        try:
            version = self._conn.execute("PRAGMA user_version").fetchone()[0]
            if version != SCHEMA_VERSION:
                raise NotAResultsStoreError(
                    f"{shorten(self.path)} is a results store of schema version {version}; "
                    f"this hyperdvrp reads version {SCHEMA_VERSION}"
                )
            # a damaged file is found here, before anything is written to it
            check = self._conn.execute("PRAGMA quick_check(1)").fetchone()[0]
            if check != "ok":
                raise StoreError(
                    f"{shorten(self.path)}: the results store is damaged (SQLite's check: "
                    f"{str(check).splitlines()[0][:120]}); it is left untouched"
                )
            mode = self._conn.execute("PRAGMA journal_mode").fetchone()[0]
            if str(mode).lower() != "wal":
                self._conn.execute("PRAGMA journal_mode = WAL")
            self._conn.execute("PRAGMA synchronous = FULL")
        except sqlite3.Error as exc:
            self._conn.close()
            raise _sqlite_error(self.path, exc, "open the results store") from None
        except BaseException:
            self._conn.close()
            raise

    def close(self) -> None:
        self._conn.close()

    def __enter__(self) -> ResultsStore:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def _execute(self, sql: str, args: Iterable[Any] = (), doing: str = "read the results store") -> sqlite3.Cursor:
        try:
            return self._conn.execute(sql, tuple(args))
        except sqlite3.Error as exc:
            raise _sqlite_error(self.path, exc, doing) from None

    def _rows(self, cursor: sqlite3.Cursor, doing: str = "read the results store") -> list[tuple]:
        try:
            return cursor.fetchall()
        except sqlite3.Error as exc:
            raise _sqlite_error(self.path, exc, doing) from None

    def __len__(self) -> int:
        return self._rows(self._execute("SELECT count(*) FROM runs"))[0][0]

    def add(self, record: RunRecord) -> bool:
        """Store one finished run and commit it; ``False`` if its key was already stored.

        Raises
        ------
        StoreWriteError
            If the run cannot be written (read-only file, lock held longer
            than :attr:`BUSY_TIMEOUT`, disk full); the caller keeps the record
            (:func:`append_side_file`).
        """
        if record.routes is None:
            raise ValueError("a record without its schedule cannot be stored")
        return self._insert([record], f"store the run {record.instance} {record.algorithm} seed {record.seed}") == 1

    def add_without_routes(self, records: Sequence[RunRecord]) -> int:
        """Store runs whose routes were not kept (an archive's), in one transaction; how many were new.

        A key already stored is left as it is, as by :meth:`add`; either every
        new run is stored or, if :class:`StoreWriteError` is raised, none is.
        """
        return self._insert([dataclasses.replace(r, routes=None) for r in records], f"import {len(records)} runs")

    def _insert(self, records: Sequence[RunRecord], doing: str) -> int:
        sql = f"INSERT OR IGNORE INTO runs ({', '.join(_COLUMNS)}) VALUES ({', '.join('?' * len(_COLUMNS))})"
        try:
            with self._conn:  # one transaction: committed whole or rolled back
                self._conn.execute("BEGIN")
                return sum(self._conn.execute(sql, _values(r)).rowcount for r in records)
        except sqlite3.Error as exc:
            err = _sqlite_error(self.path, exc, doing)
            raise (err if isinstance(err, StoreWriteError) else StoreWriteError(str(err))) from None

    def import_side_file(self) -> tuple[int, int]:
        """Move the runs kept in this store's side files into the store: ``(stored, already there)``.

        A side file is removed once every run in it is stored; if the store
        cannot be written, :class:`StoreWriteError` is raised and the side
        file is left as it is.
        """
        stored = present = 0
        for side in (side_file_path(self.path), _fallback_side_file(self.path)):
            if not path_exists(side):
                continue
            records = read_side_file(side)
            added = sum(self.add(r) for r in records)
            stored, present = stored + added, present + len(records) - added
            os.unlink(side)
        return stored, present

    def keys(self) -> set[RunKey]:
        """The keys of every stored run: what a resumed experiment skips."""
        rows = self._rows(self._execute("SELECT instance, algorithm, config_hash, seed FROM runs"))
        return {RunKey(*row) for row in rows}

    def _select(
        self,
        columns: str,
        instance: str | None,
        algorithm: str | None,
        config_hash: str | None,
        budget: int | None,
    ) -> list[tuple]:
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
        return self._rows(self._execute(sql + " ORDER BY instance, algorithm, config_hash, seed", args))

    def runs(
        self,
        instance: str | None = None,
        algorithm: str | None = None,
        config_hash: str | None = None,
        budget: int | None = None,
        *,
        schedules: bool = False,
        rejections: bool = False,
    ) -> list[RunRecord]:
        """Stored runs matching every filter given, ordered by key.

        Schedules are left out (``routes=None``, ``rejected=None``) unless
        ``schedules`` is true: they are most of a row's bytes and statistics
        never need them.  ``rejections`` reads the rejected requests but not
        the routes, for scores, without holding every route at once.  A row
        that cannot be read is skipped and listed in :attr:`bad_rows`.
        """
        parse = schedules or rejections
        cols = ["id"] + [c if c != "schedule" or parse else "NULL" for c in _COLUMNS]
        out = []
        self.bad_rows = []
        for row in self._select(", ".join(cols), instance, algorithm, config_hash, budget):
            run_id, d = row[0], dict(zip(_COLUMNS, row[1:]))
            try:
                out.append(_record(d, parse, keep_routes=schedules))
            except _BadRow as exc:
                self.bad_rows.append((run_id, str(exc)))
        return out

    def totals(
        self,
        instance: str | None = None,
        algorithm: str | None = None,
        config_hash: str | None = None,
        budget: int | None = None,
    ) -> dict[tuple[str, str], list[float]]:
        """Total distances of the stored runs, by ``(instance, algorithm)``.

        Each list is ordered by configuration hash, then seed.  A row whose
        total is not a finite number is skipped and listed in :attr:`bad_rows`.

        This is what the hyper-heuristic trains on.  Without ``config_hash``
        (or ``budget``) runs of different configurations of one algorithm
        are pooled; pass one to compare like with like
        (:meth:`configs` lists what the store holds).
        """
        out: dict[tuple[str, str], list[float]] = {}
        self.bad_rows = []
        for run_id, inst, alg, total in self._select(
            "id, instance, algorithm, total_distance", instance, algorithm, config_hash, budget
        ):
            if not _is_finite_number(total):
                self.bad_rows.append((run_id, "total_distance is not a finite number"))
                continue
            out.setdefault((inst, alg), []).append(float(total))
        return out

    def configs(self) -> dict[str, dict[str, Any]]:
        """Every configuration in the store: hash -> ``{"simulation": ..., "params": ...}``.

        Configurations whose JSON cannot be read are left out.
        """
        rows = self._rows(self._execute("SELECT DISTINCT config_hash, config FROM runs ORDER BY config_hash"))
        out = {}
        for h, c in rows:
            try:
                value = json.loads(c)
            except (TypeError, ValueError):
                continue
            if isinstance(value, dict):
                out[h] = value
        return out


class _BadRow(Exception):
    """A row of the runs table whose values cannot make a record."""


def _is_finite_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _record(d: dict[str, Any], schedules: bool, keep_routes: bool = True) -> RunRecord:
    """A :class:`RunRecord` from a row (a mapping of ``_COLUMNS``); :class:`_BadRow` if it cannot be one.

    ``schedules`` parses the schedule; ``keep_routes=False`` then keeps only its rejected requests.
    """
    try:
        config = json.loads(d["config"])
    except (TypeError, ValueError):
        raise _BadRow("config is not JSON") from None
    if (
        not isinstance(config, dict)
        or not isinstance(config.get("simulation"), dict)
        or not isinstance(config.get("params"), dict)
        or "budget" not in config["simulation"]
    ):
        raise _BadRow("config is not {simulation, params}")
    for column in ("total_distance", "wall_time_s"):
        if not _is_finite_number(d[column]):
            raise _BadRow(f"{column} is not a finite number")
    for column in ("seed", "vehicles", "evaluations"):
        if not isinstance(d[column], int) or isinstance(d[column], bool):
            raise _BadRow(f"{column} is not an integer")
    routes: Any = None  # the stored JSON
    rejected: Any = None
    if schedules:
        try:
            routes = json.loads(d["schedule"])
        except (TypeError, ValueError):
            raise _BadRow("schedule is not JSON") from None
        rejected = []
        kept = True
        if isinstance(routes, dict):  # {"routes": [...], "rejected": [...]}, or "routes": null when not kept
            kept = routes.get("routes") is not None
            routes, rejected = routes.get("routes"), routes.get("rejected")
            if not isinstance(rejected, list):
                raise _BadRow("schedule's rejected is not a list")
        if kept and not isinstance(routes, list):
            raise _BadRow("schedule is not a list of routes")
    return RunRecord(
        instance=d["instance"],
        algorithm=d["algorithm"],
        config_hash=d["config_hash"],
        seed=d["seed"],
        simulation=config["simulation"],
        params=config["params"],
        total_distance=float(d["total_distance"]),
        vehicles=d["vehicles"],
        evaluations=d["evaluations"],
        wall_time_s=float(d["wall_time_s"]),
        routes=routes if keep_routes else None,
        version=d["version"],
        started_at=d["started_at"],
        finished_at=d["finished_at"],
        host=d["host"],
        rejected=rejected,
    )


def _values(record: RunRecord) -> tuple:
    return (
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
        json.dumps(
            {"routes": record.routes, "rejected": record.rejected or []}
            if record.rejected or record.routes is None
            else record.routes
        ),
        record.version,
        record.started_at,
        record.finished_at,
        record.host,
    )


# --------------------------------------------------------------------------- side file


def side_file_path(store: str | Path) -> Path:
    """Where the runs that could not be written to ``store`` are kept: ``STORE.unsaved.jsonl`` beside it."""
    p = Path(store)
    return p.with_name(p.name + ".unsaved.jsonl")


def _fallback_side_file(store: str | Path) -> Path:
    """The side file's place when the store's folder cannot be written: the temporary folder."""
    digest = hashlib.sha256(str(Path(store).resolve()).encode()).hexdigest()[:12]
    return Path(tempfile.gettempdir()) / f"hyperdvrp-{digest}-{side_file_path(store).name}"


def append_side_file(store: str | Path, record: RunRecord) -> Path:
    """Keep ``record`` (one JSON line, flushed and synced) in the side file of ``store``; its path.

    If the store's folder cannot be written either, the side file goes to
    the system's temporary folder, named after the store's absolute path;
    the caller tells the user where.

    Raises
    ------
    StoreWriteError
        If neither place can be written (the run is then lost; it is reported).
    """
    line = json.dumps(dataclasses.asdict(record), sort_keys=True) + "\n"
    errors = []
    for target in (side_file_path(store), _fallback_side_file(store)):
        try:
            with target.open("a", encoding="utf-8") as fh:
                fh.write(line)
                fh.flush()
                os.fsync(fh.fileno())
            return target
        except OSError as exc:
            errors.append(f"{target}: {exc.strerror or exc}")
    raise StoreWriteError("cannot keep the run anywhere: " + "; ".join(errors))


def read_side_file(path: str | Path) -> list[RunRecord]:
    """The records of a side file; a line cut short by a crash (the last one) is skipped."""
    out = []
    names = {f.name for f in dataclasses.fields(RunRecord)}
    with Path(path).open(encoding="utf-8") as fh:
        for line in fh:
            try:
                data = json.loads(line)
            except ValueError:
                continue
            if isinstance(data, dict) and set(data) == names:
                out.append(RunRecord(**data))
    return out
