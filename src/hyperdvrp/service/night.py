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

import numpy as np

from .. import __version__
from ..core import Instance, write_instance
from ..experiments import LABELS, ResultsStore, RunRecord, execute_run, published_spec
from .storage import DayRow, RequestRow, ServiceStorage

__all__ = ["NightRun", "day_file", "day_instance", "write_day_file", "train"]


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


def day_instance(day: DayRow, rows: list[RequestRow]) -> Instance:
    """The day as an instance: visit ``k`` is the ``k``-th submitted request, available when it was posted."""
    spec = day.spec
    depot = [float(spec["depot"]["x"]), float(spec["depot"]["y"])]
    return Instance(
        name=spec["name"],
        capacity=float(spec["capacity"]),
        day_length=float(spec["day_length"]),
        coords=np.array([depot, *([float(r.body["x"]), float(r.body["y"])] for r in rows)]),
        demand=np.array([0.0, *(float(r.body["demand"]) for r in rows)]),
        service=np.array([0.0, *(float(r.body["service"]) for r in rows)]),
        available=np.array([0.0, *(float(r.posted) for r in rows)]),
    )


def write_day_file(path: Path, day: DayRow, rows: list[RequestRow]) -> None:
    """Write :func:`day_instance` in the Kilby format (atomically), making its folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    comment = f"day {day.id} of the hyperdvrp dispatch service ({day.spec['algorithm']} -> {day.spec['chosen']})"
    write_instance(day_instance(day, rows), path, comments=(comment,))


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
