"""The night job: every finished day, replayed offline by the algorithms that did not plan it.

This is the paper's activity diagram (Fig. 1): in the morning the model
chooses, during the day the chosen algorithm plans, at night the other one
runs on the same day so that the next fit learns how the two compare on it.

A day becomes an instance file (``STORE.days/DAY.vrp`` next to the store,
Kilby format): the requests the simulation saw, numbered in the order they
were submitted, each available at the time it was posted (0 for the
morning's).  Played by :func:`hyperdvrp.simulation.simulate` that file is
the day again: same reveals, same order.  Runs are the experiment runner's
(:func:`hyperdvrp.experiment.execute_run` on
:func:`hyperdvrp.hyperheuristic.published_spec` at the day's budget),
stored under the file's absolute path, so :class:`HyperHeuristic.fit`
reads them back like any other run.  The algorithm that planned the day is
stored from the day itself when it ran the published settings (it *is*
that run); otherwise it is run offline too.  Already stored keys are
skipped, so the job can run every night.
"""

from __future__ import annotations

import socket
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from .. import __version__
from ..experiments import LABELS, ResultsStore, RunRecord, execute_run, published_spec
from .storage import DayRow, RequestRow, ServiceStorage

__all__ = ["NightRun", "day_file", "write_day_file", "train"]


@dataclass(frozen=True)
class NightRun:
    """What the night job did for one day and one algorithm: ``"ran"``, ``"from the day"``, ``"stored already"``."""

    day: str
    algorithm: str
    instance: str
    outcome: str
    total_distance: float | None = None


def day_file(store: Path, day_id: str) -> Path:
    return (store.parent / f"{store.stem}.days" / f"{day_id}.vrp").resolve()


def _submitted(rows: list[RequestRow]) -> list[RequestRow]:
    """The requests the simulation saw (those it rejected too: the offline run rejects them alike)."""
    return [r for r in rows if r.source == "sim"]


def write_day_file(path: Path, day: DayRow, rows: list[RequestRow]) -> None:
    """The day as a Kilby-format instance: visit ``k`` is the ``k``-th submitted request."""
    spec = day.spec
    n = len(rows)
    fmt = repr
    lines = [
        "VRPTEST 1.0",
        f"COMMENT: day {day.id} of the hyperdvrp dispatch service ({spec['algorithm']} -> {spec['chosen']})",
        f"NAME: {spec['name']}",
        "NUM_DEPOTS: 1",
        "NUM_CAPACITIES: 1",
        f"NUM_VISITS: {n}",
        f"NUM_LOCATIONS: {n + 1}",
        f"NUM_VEHICLES: {n}",
        f"CAPACITIES: {fmt(float(spec['capacity']))}",
        "DATA_SECTION",
        "DEPOTS",
        "  0",
        "DEMAND_SECTION",
        *(f"  {k} {fmt(-float(r.body['demand']))}" for k, r in enumerate(rows, 1)),
        "LOCATION_COORD_SECTION",
        f"  0 {fmt(float(spec['depot']['x']))} {fmt(float(spec['depot']['y']))}",
        *(f"  {k} {fmt(float(r.body['x']))} {fmt(float(r.body['y']))}" for k, r in enumerate(rows, 1)),
        "DEPOT_LOCATION_SECTION",
        "  0 0",
        "VISIT_LOCATION_SECTION",
        *(f"  {k} {k}" for k in range(1, n + 1)),
        "DURATION_SECTION",
        *(f"  {k} {fmt(float(r.body['service']))}" for k, r in enumerate(rows, 1)),
        "DEPOT_TIME_WINDOW_SECTION",
        f"  0 0 {fmt(float(spec['day_length']))}",
        "TIME_AVAIL_SECTION",
        *(f"  {k} {fmt(float(r.posted))}" for k, r in enumerate(rows, 1)),
        "EOF",
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    tmp.replace(path)


def _day_record(day: DayRow, key: str, digest: str, number: dict[int, int]) -> RunRecord:
    """The day's own run as a store record, its request ids renumbered as in the day's file."""
    res = day.result
    assert res is not None
    routes = [{**r, "stops": [{**s, "request": number[s["request"]]} for s in r["stops"]]} for r in res["routes"]]
    stamp = datetime.fromtimestamp(day.created, UTC).isoformat(timespec="milliseconds")
    return RunRecord(
        instance=key,
        algorithm=res["algorithm"],
        config_hash=digest,
        seed=res["seed"],
        simulation=res["config"],
        params=res["params"],
        total_distance=res["total_distance"],
        vehicles=res["vehicles"],
        evaluations=res["evaluations"],
        wall_time_s=res["wall_time_s"],
        routes=routes,
        version=__version__,
        started_at=stamp,
        finished_at=datetime.now(UTC).isoformat(timespec="milliseconds"),
        host=socket.gethostname(),
        rejected=[{**r, "request": number[r["request"]]} for r in res.get("rejected", [])],
    )


def train(
    store: str | Path, *, algorithms: tuple[str, ...] = tuple(LABELS), report: Callable[[NightRun], None] | None = None
) -> list[NightRun]:
    """Run the paper's pair on every finished day of ``store`` and store the runs there."""
    path = Path(store)
    storage = ServiceStorage(path)
    out: list[NightRun] = []
    try:
        with ResultsStore(path) as results:
            for day in storage.days(closed=True):
                rows = _submitted(storage.requests(day.id))
                if not rows:
                    continue
                file = day_file(path, day.id)
                if not file.exists():
                    write_day_file(file, day, rows)
                key = str(file)
                number = {r.id: k for k, r in enumerate(rows, 1)}
                budget = int(day.spec["config"]["budget"])
                done = results.keys()
                for alg in algorithms:
                    spec = published_spec(key, alg, int(day.spec["seed"]), budget)
                    if spec.key in done:
                        run = NightRun(day.id, alg, key, "stored already")
                    else:
                        own = (
                            alg == day.spec["chosen"]
                            and day.result is not None
                            and day.result["config"] == spec.config.to_dict()
                            and day.result["params"] == spec.params
                        )
                        record = _day_record(day, key, spec.config_hash, number) if own else execute_run(spec)
                        results.add(record)
                        run = NightRun(day.id, alg, key, "from the day" if own else "ran", record.total_distance)
                    out.append(run)
                    if report is not None:
                        report(run)
    finally:
        storage.close()
    return out
