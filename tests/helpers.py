"""What the tests share: simulating with an algorithm, running the CLI in-process, and made-up results stores.

The stores are filled with made-up runs, so that tests need not solve 21 x 2 x 20 days: each
instance gets runs of MEMSO and 2MPSO around the paper's Table 3 averages (``avg - spread, avg,
avg + spread``, spread 1% of the average), as proper :class:`~hyperdvrp.experiments.RunRecord`
rows of the published configurations at the budget: exactly what ``experiment run`` would store,
minus the schedules' content.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

import numpy as np

from hyperdvrp import __version__
from hyperdvrp.algorithms import column, default_config, make_algorithm
from hyperdvrp.cli import main
from hyperdvrp.core import (
    Algorithm,
    Instance,
    KnownDay,
    Plan,
    SimulationConfig,
    Snapshot,
    load_instance,
    paper_table3,
    simulate,
)
from hyperdvrp.experiments import ResultsStore, RunRecord, config_hash, published_spec


def simulate_algorithm(algorithm: str, name: str, budget: int, seed: int = 1, **params):
    """``(instance, config, algorithm, result)``, so a test can read the algorithm's counters afterwards."""
    inst = load_instance(name)
    cfg = default_config(algorithm, budget=budget)
    algo = make_algorithm(algorithm, **params)
    return inst, cfg, algo, simulate(inst, algo, cfg, seed=seed)


def known_day(name: str) -> KnownDay:
    """Every request of benchmark ``name`` known, as an algorithm's pieces see a day (node ``i`` is request ``i``)."""
    inst = load_instance(name)
    return KnownDay(
        inst.capacity, inst.day_length, inst.coords, inst.demand, inst.service, inst.available, inst.distance_matrix()
    )


def run_cli(capsys, argv):
    """``(exit status, stdout, stderr)`` of ``hyperdvrp ARGV``."""
    rc = main(argv)
    out, err = capsys.readouterr()
    return rc, out, err


def one_line_error(rc, err):
    """Assert a user error (status 2, one ``hyperdvrp: error:`` line) and return that line."""
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("hyperdvrp: error: ")
    return lines[0]


def record(instance="c50", algorithm="memso", seed=1, total=600.0, budget=1000, params=None) -> RunRecord:
    """A synthetic row: the store does not care where the numbers come from."""
    simulation = {"slices": 25, "cutoff": 0.5, "advance": 0.0, "budget": budget, "dispatch": "late"}
    params = params or {}
    return RunRecord(
        instance=instance,
        algorithm=algorithm,
        config_hash=config_hash(simulation, params),
        seed=seed,
        simulation=simulation,
        params=params,
        total_distance=total,
        vehicles=5,
        evaluations=budget,
        wall_time_s=0.5,
        routes=[],
        version=__version__,
        started_at="2024-01-01T00:00:00.000+00:00",
        finished_at="2024-01-01T00:00:00.500+00:00",
        host="test",
    )


def snapshot(path: Path) -> tuple[bytes, int]:
    """A file's bytes and modification time, to show that a command left it alone."""
    return path.read_bytes(), path.stat().st_mtime_ns


def records(instance: str, algorithm: str, runs: list[float], budget: int, seed_start: int = 1) -> list[RunRecord]:
    """Records of ``algorithm`` on ``instance`` with these totals, at the published settings."""
    spec = published_spec(instance, algorithm, seed_start, budget)
    return [
        RunRecord(
            instance=instance, algorithm=algorithm, config_hash=spec.config_hash, seed=seed_start + k,
            simulation=spec.config.to_dict(), params=spec.params, total_distance=total, vehicles=1,
            evaluations=budget, wall_time_s=0.01, routes=[], version=__version__,
            started_at="2024-01-01T00:00:00.000+00:00", finished_at="2024-01-01T00:00:01.000+00:00",
            host="test",
        )
        for k, total in enumerate(runs)
    ]


def paper_like_runs(instance: str, algorithm: str, n: int = 3) -> list[float]:
    """``n`` totals centred on the paper's average, 1% apart: the mean is the paper's."""
    avg = paper_table3()[instance][f"{column(algorithm)}_avg"]
    half = (n - 1) / 2
    return [avg * (1 + 0.01 * (k - half)) for k in range(n)]


def fill(path: Path, instances, budget: int = 10**6, algorithms=("memso", "2mpso")) -> Path:
    """A store at ``path`` with paper-like runs of ``algorithms`` on ``instances``."""
    with ResultsStore(path) as store:
        for inst in instances:
            for alg in algorithms:
                for rec in records(inst, alg, paper_like_runs(inst, alg), budget):
                    store.add(rec)
    return path


def twin(instance: Instance, t: float, seed: int = 7) -> Instance:
    """``instance`` with every request arriving after ``t`` (and before the cut-off) moved and resized.

    The new locations lie up to three times the day's extent away, so a scale
    taken from the whole day's locations would change; the new demands are
    drawn anew within the capacity.
    """
    rng = np.random.default_rng(seed)
    late = (instance.available > t) & (instance.available <= 0.5 * instance.day_length)
    late[0] = False
    coords = instance.coords.copy()
    lo, hi = coords.min(axis=0), coords.max(axis=0)
    coords[late] = lo + rng.uniform(-1.0, 3.0, size=(late.sum(), 2)) * (hi - lo)
    demand = instance.demand.copy()
    demand[late] = rng.integers(1, int(instance.capacity) // 2, size=late.sum())
    return replace(instance, coords=coords, demand=demand)


@contextmanager
def live_server(store: Path, **kw) -> Iterator[str]:
    """Serve ``store`` with the dispatch service on a free loopback port, in a thread; yields the base URL."""
    import threading
    import time

    import uvicorn

    from hyperdvrp.service.app import create_app

    config = uvicorn.Config(
        create_app(store, **kw), host="127.0.0.1", port=0, log_level="warning", timeout_graceful_shutdown=1,
        lifespan="on",
    )
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 60
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            raise RuntimeError("the test server did not start")
        time.sleep(0.02)
    port = server.servers[0].sockets[0].getsockname()[1]
    try:
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(30)

# --------------------------------------------------------------------------- hand-built days for the rule tests
#
# The scripted algorithm refers to requests only through ``snapshot.pending``,
# ``snapshot.new`` and ``snapshot.vehicles``, never by a hard-coded id, so it
# plans in known indices; the days number their requests in reveal order.
# Tests assert on the schedule, which is in file request ids.


def day(
    points: list[tuple[float, float]],
    *,
    available: list[float] | None = None,
    demand: list[float] | None = None,
    service: list[float] | None = None,
    capacity: float = 100.0,
    length: float = 100.0,
    depot: tuple[float, float] = (0.0, 0.0),
) -> Instance:
    """A day with the depot at ``depot`` and request ``i`` (1-based) at ``points[i-1]``.

    Defaults: every request known at the start (``a_i = 0``), demand 1, service 0.
    """
    n = len(points)

    def col(values: list[float] | None, default: float) -> np.ndarray:
        return np.array([0.0, *(values if values is not None else [default] * n)], dtype=np.float64)

    return Instance(
        name="hand",
        capacity=float(capacity),
        day_length=float(length),
        coords=np.array([depot, *points], dtype=np.float64),
        demand=col(demand, 1.0),
        service=col(service, 0.0),
        available=col(available, 0.0),
    )


class Scripted(Algorithm):
    """Plans by a fixed rule over the snapshot's pending requests, spending a fixed share of the budget.

    rule
        ``"chain"``: every pending request, in order, on one route: after the
        first vehicle on the road if there is one, else on a new vehicle.
        ``"alone"``: every pending request alone on a new vehicle.
        ``"chain-then-alone"``: ``"chain"`` at the first slice, ``"alone"`` after:
        a request still pending at the second slice moves to a vehicle of its own,
        so the schedule shows whether the first slice committed it.
        Protocol breaches: ``"nothing"`` plans no request, ``"twice"`` chains every
        pending request twice, ``"unknown"`` chains them and six indices past the
        known day, ``"float"`` chains them as floats.
    spend
        Evaluations reported per slice: ``snapshot.budget + spend`` (0: exactly the budget).

    ``budgets`` and ``news`` record, per slice, the budget offered and how many
    requests were revealed; ``snapshots`` the snapshots themselves.
    """

    name = "scripted"

    def __init__(self, rule: str = "chain", spend: int = 0) -> None:
        super().__init__()
        self.rule, self.spend = rule, spend
        self.budgets: list[int] = []
        self.news: list[int] = []
        self.snapshots: list[Snapshot] = []

    def optimize(self, snapshot: Snapshot) -> Plan:
        self.budgets.append(snapshot.budget)
        self.news.append(len(snapshot.new))
        self.snapshots.append(snapshot)
        pending = [int(r) for r in snapshot.pending]
        routes: list[list[int]] = [[] for _ in snapshot.vehicles]
        rule = self.rule
        if rule == "chain-then-alone":
            rule = "chain" if snapshot.slice_index == 0 else "alone"
        if rule == "chain" and pending:
            if routes:
                routes[0] = pending
            else:
                routes.append(pending)
        elif rule == "alone":
            routes += [[r] for r in pending]
        elif rule == "twice" and pending:
            routes.append(pending + pending)
        elif rule == "unknown":
            n = snapshot.day.n_requests
            routes.append(pending + list(range(n + 1, n + 7)))
        elif rule == "float":
            routes.append([float(r) for r in pending])
        return Plan(routes=routes, evaluations=snapshot.budget + self.spend)


def run(instance: Instance, rule: str = "chain", spend: int = 0, **config) -> tuple:
    """``(result, algorithm)`` of one simulated day with :class:`Scripted`; ``config`` as SimulationConfig."""
    algo = Scripted(rule, spend)
    cfg = SimulationConfig(**config)
    return simulate(instance, algo, cfg, seed=0), algo


def departures(result) -> dict[int, float]:
    """Request id -> when its vehicle left the depot, for days of single-stop routes."""
    return {s.request: r.depart for r in result.schedule.routes for s in r.stops}


def routes_of(result) -> list[list[int]]:
    """The served requests of every route, in file request ids."""
    return [r.requests for r in result.schedule.routes]


#: a toy static CVRPLIB instance (6 nodes, depot 1), for the converter of static instances to days
CVRPLIB = """NAME : toy-n6-k2
COMMENT : a toy CVRPLIB instance
TYPE : CVRP
DIMENSION : 6
EDGE_WEIGHT_TYPE : EUC_2D
CAPACITY : 30
NODE_COORD_SECTION
1 50 50
2 10 20
3 80 90
4 30 70
5 60 10
6 90 40
DEMAND_SECTION
1 0
2 12
3 7
4 9
5 14
6 3
DEPOT_SECTION
1
-1
EOF
"""
