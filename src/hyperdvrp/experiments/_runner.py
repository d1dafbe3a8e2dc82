"""Experiment grids: plan the runs, run them in parallel, store each one as it finishes.

A grid is every ``(instance, algorithm, seed)`` of a set of instances and
algorithms, each algorithm with its own simulation settings (its published
defaults plus the overrides) and parameters.  Run ``k`` of a cell has seed
``seed_start + k``.  :func:`run_experiment` skips the runs already in the
store, runs the others on local worker processes or on a Dask cluster, and
writes every finished run from the calling process only, so the database
has one writer however many workers there are.

Design choices
--------------
* Local runs use :class:`concurrent.futures.ProcessPoolExecutor` rather
  than a Dask ``LocalCluster``: runs are coarse and independent, so Dask's
  scheduling buys nothing locally, while the standard library pool starts in
  a fraction of the time, opens no ports, and reports a crashed worker as
  :class:`~concurrent.futures.process.BrokenProcessPool` instead of
  retrying it.  Dask is used where it earns its keep: a cluster the user
  already runs (``scheduler="tcp://host:8786"``).
* Workers are *spawned*, not forked: the parent runs a progress thread and
  may hold an SQLite connection, neither of which survives a fork safely.
* Runs are submitted round by round (every cell's run 0, then every cell's
  run 1, ...), so an experiment stopped half-way has a balanced table.
* Workers ignore ``SIGINT`` and ``SIGTERM`` and exit when the parent dies,
  so Ctrl-C, or a service manager's SIGTERM to the process group, reaches
  the parent alone (which cancels the queue and kills the workers: a run cut
  short is worth nothing) and a ``SIGKILL`` of the parent leaves no orphans
  computing for nobody.
"""

from __future__ import annotations

import math
import os
import signal
import socket
import threading
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from datetime import UTC, datetime
from functools import cache
from multiprocessing import get_context
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

from .. import __version__
from ..algorithms._registry import make_algorithm
from ..algorithms._solve import default_config, solve
from ..core._errors import HyperdvrpError, path_is_dir, printable, shorten
from ..core._instance import BENCHMARKS, Instance, instance_key, load_key
from ..core._limits import MAX_CONNECT_TIMEOUT, MAX_GRID_RUNS, MAX_RUNS_PER_CELL, check_budget, check_seed, check_slices
from ..core._simulation import Result, SimulationConfig
from ._corpus import DAY_PREFIX, load_day
from ._store import (
    ResultsStore,
    RunKey,
    RunRecord,
    StoreError,
    StoreWriteError,
    append_side_file,
    check_store,
    config_hash,
)

if TYPE_CHECKING:
    from rich.progress import Progress

__all__ = [
    "PAPER_RUNS",
    "DEFAULT_RUNS",
    "ExperimentError",
    "SchedulerError",
    "RunSpec",
    "ExperimentReport",
    "ExperimentInterrupted",
    "plan_grid",
    "execute_run",
    "run_experiment",
    "default_workers",
    "probe_scheduler",
]

#: runs per benchmark in the paper's Table 3
PAPER_RUNS: dict[str, int] = {"2mpso": 20, "memso": 30}
#: runs per benchmark of an algorithm the paper did not run
DEFAULT_RUNS = 30


class ExperimentError(HyperdvrpError):
    """An experiment that cannot be planned or run as asked."""


class SchedulerError(ExperimentError):
    """A Dask scheduler address that is malformed or cannot be reached."""


@dataclass(frozen=True)
class RunSpec:
    """One run to do: everything a worker needs, and the key it will be stored under.

    ``params`` is the algorithm's full parameter set (not only the values
    given), so the key's hash is known before the run and a resumed
    experiment can skip it.
    """

    instance: str
    algorithm: str
    seed: int
    config: SimulationConfig
    params: dict[str, Any]
    config_hash: str

    @property
    def key(self) -> RunKey:
        return RunKey(self.instance, self.algorithm, self.config_hash, self.seed)

    def __str__(self) -> str:
        return f"{self.instance} {self.algorithm} seed {self.seed} (config {self.config_hash})"


@dataclass
class ExperimentReport:
    """What :func:`run_experiment` did.

    Attributes
    ----------
    planned
        Distinct runs of the grid.
    skipped
        Runs already in the store before this call.
    stored
        Runs finished and committed by this call.
    failures
        Runs that raised, with a one-line description; they are not stored,
        so running the experiment again retries them.
    duplicates
        Runs computed here but stored meanwhile by another process writing
        to the same store (kept once: theirs).
    imported
        Runs of an earlier experiment's side file moved into the store first.
    unsaved
        Runs finished here that the store could not take (after a retry):
        they are kept in :attr:`side_file`, which the next run imports.
    side_file
        Where those runs are, or ``None``.

    ``stored + skipped + duplicates + len(failures) + unsaved == planned``
    once the experiment has run to the end.
    """

    planned: int
    skipped: int
    stored: int = 0
    failures: list[tuple[RunSpec, str]] = field(default_factory=list)
    duplicates: int = 0
    imported: int = 0
    unsaved: int = 0
    side_file: Path | None = None

    def summary(self, store: str | Path) -> str:
        """The one line the command prints: every count, adding up to the planned runs."""
        parts = [f"{self.stored} runs stored", f"{self.skipped} already in the store"]
        if self.duplicates:
            parts.append(f"computed here but already stored by another process: {self.duplicates}")
        if self.unsaved:
            parts.append(f"{self.unsaved} kept in {self.side_file} (the store could not be written)")
        parts.append(f"{len(self.failures)} failed")
        line = ", ".join(parts) + f", of {self.planned} planned ({store})"
        if self.imported:
            line += f"; {self.imported} runs of an earlier side file imported first"
        return line


class ExperimentInterrupted(KeyboardInterrupt):
    """Ctrl-C during :func:`run_experiment`; ``report`` says what was stored before it."""

    def __init__(self, report: ExperimentReport):
        super().__init__("interrupted")
        self.report = report


def _runs_for(algorithm: str, runs: int | Mapping[str, int] | None) -> int:
    if runs is None:
        n = PAPER_RUNS.get(algorithm, DEFAULT_RUNS)
    elif isinstance(runs, Mapping):
        if algorithm not in runs:
            raise ExperimentError(f"no number of runs given for algorithm {algorithm!r}")
        n = runs[algorithm]
    else:
        n = runs
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ExperimentError(f"the number of runs must be a positive integer, got {n!r} for {algorithm}")
    if n > MAX_RUNS_PER_CELL:
        raise ExperimentError(
            f"{n} runs of {algorithm} per instance are more than the {MAX_RUNS_PER_CELL} one experiment "
            "plans; run several experiments into the same store, each with its own --seed-start"
        )
    return n


def plan_grid(
    instances: Iterable[str] = BENCHMARKS,
    algorithms: Iterable[str] = ("2mpso", "memso"),
    runs: int | Mapping[str, int] | None = None,
    *,
    seed_start: int = 1,
    params: Mapping[str, Mapping[str, Any]] | None = None,
    **overrides: Any,
) -> list[RunSpec]:
    """The runs of a grid, in the order they should be submitted.

    Every name is checked here, before anything touches a store or a
    cluster, so a typo costs nothing.

    Parameters
    ----------
    instances
        Shipped benchmark names (:data:`hyperdvrp.core._instance.BENCHMARKS`) or
        paths of instance files; a file's runs are stored under its absolute
        path (:func:`hyperdvrp.core._instance.instance_key`), which workers read, so
        on a cluster every worker must see the file at that path.
    algorithms
        Registry names (:data:`hyperdvrp.algorithms.ALGORITHMS`).
    runs
        Runs per instance: one number for every algorithm, a mapping
        ``{algorithm: runs}``, or ``None`` for the paper's counts
        (:data:`PAPER_RUNS`; :data:`DEFAULT_RUNS` for other algorithms).
    seed_start
        Seed of run 0 of every cell; run ``k`` has seed ``seed_start + k``.
    params
        Algorithm parameters by algorithm name; unset ones take their defaults.
    **overrides
        Simulation settings (``budget``, ``slices``, ``cutoff``, ``advance``,
        ``dispatch``) applied over each algorithm's published defaults;
        ``None`` values are ignored.

    Raises
    ------
    hyperdvrp.core._instance.UnknownInstanceError, hyperdvrp.algorithms.UnknownAlgorithmError
        For a name that is neither a file nor shipped, or not registered.
    hyperdvrp.core._instance.InstanceFormatError
        For an instance file that cannot be read.
    ExperimentError
        For an empty grid or a bad number of runs.
    hyperdvrp.core._simulation.ConfigError
        For a simulation setting out of range.
    """
    if isinstance(instances, str) or isinstance(algorithms, str):
        raise TypeError("instances and algorithms are collections of names, not one string")
    if not isinstance(instances, Iterable) or not isinstance(algorithms, Iterable):
        raise TypeError("instances and algorithms are collections of names")
    if runs is not None and not isinstance(runs, (int, Mapping)):
        raise TypeError(f"runs must be an integer, a mapping {{algorithm: runs}} or None, got {type(runs).__name__}")
    seed_start = check_seed(seed_start, "seed_start")
    if overrides.get("slices") is not None:
        overrides["slices"] = check_slices(overrides["slices"])
    if overrides.get("budget") is not None:
        overrides["budget"] = check_budget(overrides["budget"])
    insts = list(dict.fromkeys(instance_key(name) for name in instances))
    algs = list(dict.fromkeys(a.lower() for a in algorithms))
    if not insts or not algs:
        raise ExperimentError("the grid is empty: give at least one instance and one algorithm")
    for key in insts:
        if key not in BENCHMARKS:
            _instance(key)  # a bad file fails here, with the reader's file:line message
    params = {k.lower(): dict(v) for k, v in (params or {}).items()}
    stray = set(params) - set(algs)
    if stray:
        raise ExperimentError(f"parameters given for algorithms not in the grid: {', '.join(sorted(stray))}")
    cells = []
    for alg in algs:
        full = make_algorithm(alg, **params.get(alg, {})).params()  # raises UnknownAlgorithmError
        config = default_config(alg, **overrides)
        cells.append((alg, config, full, config_hash(config.to_dict(), full), _runs_for(alg, runs)))
    rounds = max(cell[-1] for cell in cells)
    total = len(insts) * sum(cell[-1] for cell in cells)
    if total > MAX_GRID_RUNS:
        raise ExperimentError(
            f"the grid has {total} runs, more than the {MAX_GRID_RUNS} one experiment plans; split it "
            "into several experiments (fewer instances or runs each, --seed-start for later seeds)"
        )
    return [
        RunSpec(inst, alg, seed_start + k, config, full, digest)
        for k in range(rounds)
        for inst in insts
        for alg, config, full, digest, n in cells
        if k < n
    ]


@cache
def _instance(name: str) -> Instance:
    """Instances are read once per worker process: a worker runs many runs of few instances.

    ``name`` is a run key (a benchmark name, an absolute path, or a corpus
    day key that :func:`hyperdvrp.experiments._corpus.load_day` rebuilds),
    read as such whatever files the worker's working directory holds.
    """
    return load_day(name) if name.startswith(DAY_PREFIX) else load_key(name)


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def run_record(
    instance: str,
    algorithm: str,
    digest: str,
    seed: int,
    result: Result,
    params: dict[str, Any],
    started: str,
    finished: str | None = None,
) -> RunRecord:
    """The store's record of a finished run (``finished`` now unless given)."""
    return RunRecord(
        instance=instance,
        algorithm=algorithm,
        config_hash=digest,
        seed=seed,
        simulation=result.config.to_dict(),
        params=params,
        total_distance=result.total_distance,
        vehicles=result.vehicles,
        evaluations=result.evaluations,
        wall_time_s=result.wall_time_s,
        routes=result.schedule.to_list(),
        rejected=[r.to_dict() for r in result.schedule.rejected],
        version=__version__,
        started_at=started,
        finished_at=finished or _now(),
        host=socket.gethostname(),
    )


def execute_run(spec: RunSpec) -> RunRecord:
    """Run ``spec`` and return its record: the function workers execute.

    Raises
    ------
    RuntimeError
        If the run's configuration hash differs from the planned one (an
        algorithm whose parameters change while it runs): storing it under
        another key would make a resumed experiment run it forever.
    """
    started = _now()
    result = solve(_instance(spec.instance), spec.algorithm, spec.seed, config=spec.config, params=spec.params)
    finished = _now()
    simulation = result.config.to_dict()
    digest = config_hash(simulation, result.params)
    if digest != spec.config_hash:
        raise RuntimeError(f"{spec}: the run reports configuration {digest}, planned {spec.config_hash}")
    return run_record(spec.instance, spec.algorithm, digest, spec.seed, result, result.params, started, finished)


def default_workers() -> int:
    """One worker per core this process may use (its CPU affinity, where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(1.0)
    os._exit(1)


def _init_worker() -> None:
    """Leave Ctrl-C and SIGTERM to the parent, and die with it.

    A worker killed by a signal to the whole group would break the pool
    before the parent could stop it in order.  A pool worker blocked on its
    task queue would wait forever once the parent is killed (it holds a copy
    of the queue's write end).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True).start()


Outcome = tuple[RunSpec, RunRecord | Exception]


class _LocalPool:
    """Runs on worker processes of this machine."""

    def __init__(self, workers: int):
        self.workers = workers
        self._executor: ProcessPoolExecutor | None = None

    def __enter__(self) -> _LocalPool:
        return self

    def outcomes(self, specs: Sequence[RunSpec]) -> Iterator[Outcome]:
        self._executor = ProcessPoolExecutor(
            max_workers=min(self.workers, len(specs)), mp_context=get_context("spawn"), initializer=_init_worker
        )
        futures: dict[Future, RunSpec] = {self._executor.submit(execute_run, s): s for s in specs}
        for future in as_completed(futures):
            spec = futures.pop(future)
            try:
                yield spec, future.result()
            except BrokenProcessPool as exc:
                raise ExperimentError(
                    f"a worker process died while running {spec} (out of memory?); "
                    "finished runs are stored, run the experiment again to resume"
                ) from exc
            except Exception as exc:  # the run's own error: report it, go on with the others
                yield spec, exc

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._executor is None:
            return
        if exc_type is None:
            self._executor.shutdown(wait=True)
            return
        # interrupted: drop the queue and kill the runs in progress (they ignore SIGTERM) rather than wait
        kill = getattr(self._executor, "kill_workers", None)  # Python >= 3.14
        if kill is not None:
            kill()
            return
        processes = list((self._executor._processes or {}).values())
        self._executor.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.kill()


def _check_address(address: str, *, inproc: bool = True) -> tuple[str, int] | None:
    """``(host, port)`` of a ``tcp://HOST:PORT`` scheduler address; any other address is a one-line error.

    ``inproc://`` addresses (a scheduler in this very process, as a
    ``LocalCluster(processes=False)`` makes) give ``None`` when ``inproc``
    is true; from the command line they can never work.
    """
    from distributed.comm.addressing import get_address_host_port, parse_address

    shown = shorten(address)
    if not isinstance(address, str):
        raise SchedulerError(
            f"the scheduler address must be a string like tcp://HOST:PORT, got {type(address).__name__}"
        )
    try:
        scheme, _ = parse_address(address, strict=True)
    except ValueError:
        raise SchedulerError(f"bad scheduler address {shown!r}: expected tcp://HOST:PORT") from None
    if scheme == "inproc" and inproc:
        return None
    if scheme != "tcp":
        why = {
            "inproc": "an in-process address names a scheduler inside another Python process",
            "tls": "TLS needs client certificates, which hyperdvrp does not pass",
            "ucx": "UCX needs the ucx-py transport",
            "ws": "websocket transports are not supported",
            "wss": "websocket transports are not supported",
        }.get(scheme, "only TCP is supported")
        raise SchedulerError(f"scheduler address {shown!r}: {scheme}:// is not supported ({why}); use tcp://HOST:PORT")
    try:
        host, port = get_address_host_port(address)
    except (ValueError, TypeError):
        raise SchedulerError(f"bad scheduler address {shown!r}: expected tcp://HOST:PORT") from None
    if not host or port is None or not 0 < int(port) < 65536:
        raise SchedulerError(f"bad scheduler address {shown!r}: expected tcp://HOST:PORT with a port in 1..65535")
    return host, int(port)


def _check_timeout(timeout: object) -> float:
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)):
        raise SchedulerError(f"the connect timeout must be a number of seconds, got {type(timeout).__name__}")
    t = float(timeout)
    if not math.isfinite(t) or t <= 0 or t > MAX_CONNECT_TIMEOUT:
        raise SchedulerError(
            f"the connect timeout must be a number of seconds in (0, {MAX_CONNECT_TIMEOUT:g}], got {t!r}"
        )
    return t


def _recv_exactly(sock: socket.socket, n: int, deadline: float) -> bytes | str:
    """``n`` bytes from ``sock`` before ``deadline`` (monotonic), or why not: ``"timeout"`` or ``"closed"``."""
    data = b""
    while len(data) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            return "timeout"
        sock.settimeout(left)
        try:
            chunk = sock.recv(n - len(data))
        except TimeoutError:
            return "timeout"
        except OSError:
            return "closed"
        if not chunk:
            return "closed"
        data += chunk
    return data


#: a Dask comm's first message is its handshake: 8 bytes of length, then frames holding these keys
_HANDSHAKE_MARKS = (b"pickle-protocol", b"compression")


def probe_scheduler(address: str, timeout: float) -> None:
    """Check within ``timeout`` seconds that a Dask scheduler answers at ``address``.

    A Dask TCP server speaks first: it sends its handshake (a length-prefixed
    msgpack message naming its compression and pickle protocol) as soon as
    a connection is accepted.  Anything else -- no listener, an HTTP server
    such as the dashboard, a listener that stays silent, other bytes -- is
    told apart here, without handing the socket to Dask (which waits for
    ever on a silent peer, and on other bytes may try to allocate whatever
    length they spell).

    Raises
    ------
    SchedulerError
        With one line saying what answered, if not a scheduler.
    """
    where = _check_address(address, inproc=False)
    assert where is not None
    host, port = where
    timeout = _check_timeout(timeout)
    shown = shorten(address)
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except TimeoutError:
        raise SchedulerError(f"no answer from {shown} within {timeout:g} s (--connect-timeout)") from None
    except OSError as exc:
        raise SchedulerError(f"cannot reach the Dask scheduler at {shown}: {exc.strerror or exc}") from None
    with sock:
        header = _recv_exactly(sock, 8, deadline)
        if header == "closed":
            raise SchedulerError(f"{shown} closed the connection without a Dask handshake: it is not a Dask scheduler")
        if isinstance(header, str):
            raise SchedulerError(
                f"{shown} accepted the connection but sent no Dask handshake within {timeout:g} s: it is not a "
                "Dask scheduler (an HTTP server such as the dashboard, or another service?); a scheduler "
                "listens on tcp://HOST:8786 by default"
            )
        length = int.from_bytes(header, "little")
        body = _recv_exactly(sock, length, deadline) if 16 <= length <= 1 << 16 else "not Dask"
        if isinstance(body, str) or not any(mark in body for mark in _HANDSHAKE_MARKS):
            raise SchedulerError(f"{shown} answered, but not as a Dask scheduler (another protocol?)")


class _DaskCluster:
    """Runs on the workers of an existing Dask cluster, through its scheduler."""

    def __init__(self, address: str, connect_timeout: float):
        _check_address(address)
        self.connect_timeout = _check_timeout(connect_timeout)
        self.address = address
        self._futures: list = []

    def __enter__(self) -> _DaskCluster:
        from distributed import Client

        started = time.monotonic()
        if _check_address(self.address) is not None:  # an inproc scheduler is in this process: no socket
            probe_scheduler(self.address, self.connect_timeout)
        left = max(1.0, self.connect_timeout - (time.monotonic() - started))
        try:
            self._client = Client(self.address, timeout=left, set_as_default=False)
        except Exception as exc:  # noqa: BLE001 -- whatever Dask raises, the user gets one line
            raise SchedulerError(
                f"cannot connect to the Dask scheduler at {shorten(self.address)} within "
                f"{self.connect_timeout:g} s: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
            ) from None
        return self

    def outcomes(self, specs: Sequence[RunSpec]) -> Iterator[Outcome]:
        from distributed import as_completed as dask_completed

        # explicit keys: a resubmitted run (another client, a resume) is the same task to the scheduler
        by_key = {}
        for s in specs:
            key = f"hyperdvrp-{s.instance}-{s.algorithm}-{s.config_hash}-{s.seed}"
            future = self._client.submit(execute_run, s, key=key, pure=False)
            self._futures.append(future)
            by_key[future.key] = s
        for future in dask_completed(self._futures, loop=self._client.loop):
            spec = by_key[future.key]
            try:
                yield spec, future.result()
            except Exception as exc:
                yield spec, exc
            finally:
                future.release()

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if exc_type is not None:
            self._client.cancel(self._futures)
        self._client.close()


def _progress(enabled: bool) -> Progress:
    """A bar on stderr (stdout stays for results): done/total, elapsed, ETA."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("elapsed"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        disable=not enabled,
        speed_estimate_period=3600.0,  # runs may take minutes: estimate from the whole session
    )


def run_experiment(
    specs: Sequence[RunSpec],
    store: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    connect_timeout: float = 10.0,
    progress: bool = True,
) -> ExperimentReport:
    """Run the runs of ``specs`` that ``store`` does not hold yet, storing each as it ends.

    Parameters
    ----------
    specs
        The grid, from :func:`plan_grid`.
    store
        Path of the results store; created if missing.
    workers
        Local worker processes (default: :func:`default_workers`).  Not
        allowed with ``scheduler``: the cluster has its own workers.
    scheduler
        Address of a Dask scheduler (``tcp://HOST:PORT``) to run on instead.
    connect_timeout
        Seconds to wait for the scheduler before giving up.
    progress
        Show a progress bar (done/total, elapsed, ETA) and each failure on stderr.

    Returns
    -------
    ExperimentReport
        Counts and failures.  A run the store cannot take (read-only, locked,
        full) is retried once, then kept in the store's side file
        (:func:`hyperdvrp.experiments._store.side_file_path`), which the next call
        imports first; the report says where it is.

    Raises
    ------
    hyperdvrp.experiments._store.NotAResultsStoreError
        If ``store`` is some other file; checked before anything else, and
        nothing is written to it.
    SchedulerError
        If the scheduler cannot be reached; the store is not created then.
    ExperimentError
        For a bad ``workers`` or if a local worker process dies.
    hyperdvrp.experiments._store.StoreError
        If the store's folder does not exist, or the store is damaged.
    ExperimentInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``): the workers are stopped, every
        run finished before is in the store, and ``report`` counts them.
    """
    if not isinstance(store, (str, Path)):
        raise TypeError(f"store must be a path, got {type(store).__name__}")
    if isinstance(specs, (str, bytes)) or not all(isinstance(s, RunSpec) for s in specs):
        raise TypeError("specs must be a sequence of RunSpec, as plan_grid returns")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ExperimentError(f"workers must be a positive integer, got {workers!r}")
    if workers is not None and scheduler is not None:
        raise ExperimentError("workers cannot be set with a scheduler: the Dask cluster has its own workers")
    unique = list({s.key: s for s in specs}.values())
    if not check_store(store):
        parent = Path(store).parent
        if not path_is_dir(parent if str(parent) else Path(".")):
            raise StoreError(f"{shorten(store)}: directory {shorten(parent)} does not exist")
    backend = _DaskCluster(scheduler, connect_timeout) if scheduler else _LocalPool(workers or default_workers())
    with backend, ResultsStore(store) as db:
        imported = _import_side_file(db)
        done = db.keys()
        todo = [s for s in unique if s.key not in done]
        report = ExperimentReport(planned=len(unique), skipped=len(unique) - len(todo), imported=imported)
        if not todo:
            return report
        try:
            with _progress(progress) as bar:
                task = bar.add_task("runs", total=report.planned, completed=report.skipped)
                for spec, outcome in backend.outcomes(todo):
                    if isinstance(outcome, RunRecord):
                        _keep(db, outcome, report, bar if progress else None)
                        bar.advance(task)
                    else:
                        line = f"{type(outcome).__name__}: {outcome}".splitlines()[0]
                        report.failures.append((spec, line))
                        if progress:
                            bar.console.print(f"failed: {spec}: {printable(line)}", markup=False, highlight=False)
        except KeyboardInterrupt:
            raise ExperimentInterrupted(report) from None
        if report.unsaved:
            _retry_side_file(db, report)
    return report


def _import_side_file(db: ResultsStore) -> int:
    """Runs an earlier experiment could not store, moved into the store now (0 if it still cannot)."""
    try:
        stored, _ = db.import_side_file()
    except StoreWriteError:
        return 0
    return stored


#: seconds between the two tries of writing a run
_RETRY_PAUSE = 1.0


def _keep(db: ResultsStore, record: RunRecord, report: ExperimentReport, bar: Progress | None) -> None:
    """Store ``record``, retrying once; if the store still refuses it, keep it in the side file.

    Once the store has refused a run, later runs go to the side file straight
    away (each try may wait :attr:`ResultsStore.BUSY_TIMEOUT` for a lock);
    the side file is offered to the store again at the end.
    """
    if report.side_file is None:
        for attempt in range(2):
            try:
                if db.add(record):
                    report.stored += 1
                else:  # another process stored this key meanwhile
                    report.duplicates += 1
                return
            except StoreWriteError as exc:
                error = exc
                if attempt == 0:
                    time.sleep(_RETRY_PAUSE)
        if bar is not None:
            bar.console.print(
                f"hyperdvrp: {printable(error)}; keeping finished runs in a side file", markup=False, highlight=False
            )
    report.side_file = append_side_file(db.path, record)
    report.unsaved += 1


def _retry_side_file(db: ResultsStore, report: ExperimentReport) -> None:
    """At the end, offer the side file to the store once more; whatever it takes is counted as stored."""
    try:
        stored, present = db.import_side_file()
    except StoreWriteError:
        return
    report.stored += stored
    report.duplicates += present
    report.unsaved = 0
    report.side_file = None
