"""The choice during the day on held-out days: run it, store it, read it back.

For every held-out day, a :class:`~hyperdvrp.selection.SliceChoice` is
fitted on the per-day labels of the days of *other* sources (the grouped
hold-out of the per-day choice: no variant of the day's benchmark in
training), and a :class:`~hyperdvrp.algorithms.Switching` algorithm plays the
day with the portfolio's *members*, the arm of every ``every``-th slice
chosen from the rest of the day's features.

The members share one simulation: the settings of the first member (with
the day's cut-off and the command's budget), each member keeping its own
parameters.  A run is stored like any other, under the algorithm name
``switch`` and the hash of those settings and the switching parameters
(members, selector, decision interval, held-out source), so a second call
resumes; the record's parameters add ``slice_arms``, the member of every
slice (an outcome, outside the hash).
"""

from __future__ import annotations

import socket
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..algorithms._registry import make_algorithm
from ..algorithms._switching import Switching
from ..core._simulation import SimulationConfig, simulate
from ..core._validate import check_schedule
from ..selection._choice import ForestSelector
from ..selection._inday import SliceChoice
from ._arms import Arm
from ._corpus import CorpusDay, load_day
from ._portfolio import _penalty
from ._portfolio_report import CANDIDATES, Training, training
from ._runner import ExperimentError, _now
from ._store import ResultsStore, RunRecord, config_hash

__all__ = ["ALGORITHM", "InDay", "held_out_days", "run_in_day", "in_day_scores"]

#: the algorithm name of an in-day run in the store
ALGORITHM = "switch"


@dataclass(frozen=True)
class InDay:
    """What defines the in-day choice: the members (arms of the portfolio), the decision interval, the budget."""

    members: tuple[Arm, ...]
    every: int = 10
    budget: int | None = None
    n_refs: int = 50

    def __post_init__(self) -> None:
        if len(self.members) < 2:
            raise ExperimentError("the choice during the day needs at least two members")
        if self.every < 1:
            raise ExperimentError(f"--every must be a positive number of slices, got {self.every}")

    @property
    def names(self) -> list[str]:
        return [a.name for a in self.members]

    def config(self, day: CorpusDay) -> SimulationConfig:
        """The day's one simulation: the first member's settings, the day's cut-off, the budget."""
        return self.members[0].config(cutoff=day.cutoff if day.family == "variant" else None, budget=self.budget)

    def settings(self) -> str:
        cfg = self.members[0].config(budget=self.budget)
        return f"{cfg.slices} slices, advance {cfg.advance:g}, {cfg.dispatch} dispatch"

    def _policy_params(self, source: str) -> dict:
        return {
            "selector": ForestSelector(weighted=True).name,
            "arms": self.names,
            "every": self.every,
            "n_refs": self.n_refs,
            "held_out": source,
        }

    def params(self, day: CorpusDay) -> dict:
        members = {a.name: {"algorithm": a.algorithm, **a.full_params()} for a in self.members}
        return {"members": members, "policy": self._policy_params(day.source)}

    def digest(self, day: CorpusDay) -> str:
        return config_hash(self.config(day).to_dict(), self.params(day))


def held_out_days(t: Training, step: int) -> list[CorpusDay]:
    """Every ``step``-th day of the training set in key order: the days the in-day choice is run on."""
    if step < 1:
        raise ExperimentError(f"--step must be a positive whole number, got {step}")
    return sorted((d.day for d in t.scores), key=lambda d: d.key)[::step]


def _fit(t: Training, names: list[str], source: str) -> ForestSelector:
    keys = [k for k in t.means if t.groups[k] != source]
    X = np.array([[float(t.features[k][c]) for c in CANDIDATES] for k in keys])
    Y = np.array([[t.means[k][a] / t.means[k][names[0]] for a in names] for k in keys])
    w = np.array([t.means[k][names[0]] for k in keys])
    return ForestSelector(weighted=True).fit(X, Y, names, list(CANDIDATES), weights=w)


def run_in_day(
    store: str | Path,
    inday: InDay,
    *,
    step: int = 3,
    seed: int = 1,
    progress: Callable[[str], None] | None = None,
) -> tuple[int, int]:
    """Run the choice during the day on every ``step``-th day with runs of every member; ``(run, already stored)``."""
    t = training(store, inday.members, budget=inday.budget, n_refs=inday.n_refs)
    days = held_out_days(t, step)
    with ResultsStore(store, create=False) as db:
        stored = db.keys()
    done = skipped = 0
    fitted: dict[str, ForestSelector] = {}
    for day in days:
        digest = inday.digest(day)
        if any(k.instance == day.key and k.algorithm == ALGORITHM and k.config_hash == digest and k.seed == seed for k in stored):
            skipped += 1
            continue
        if day.source not in fitted:
            fitted[day.source] = _fit(t, inday.names, day.source)
        record = _run(day, inday, fitted[day.source], seed)
        with ResultsStore(store) as db:
            db.add(record)
        done += 1
        if progress is not None:
            progress(f"{day.key}: {record.total_distance:.1f} ({', '.join(_spans(record.params['slice_arms']))})")
    return done, skipped


def _spans(arms: Sequence[str]) -> list[str]:
    """``2mpso x10, hgs x30``: the members of consecutive slices."""
    out: list[list] = []
    for a in arms:
        if out and out[-1][0] == a:
            out[-1][1] += 1
        else:
            out.append([a, 1])
    return [f"{a} x{n}" for a, n in out]


def _run(day: CorpusDay, inday: InDay, selector: ForestSelector, seed: int) -> RunRecord:
    inst = load_day(day.key)
    members = {a.name: make_algorithm(a.algorithm, **dict(a.params)) for a in inday.members}
    policy = SliceChoice(
        selector, inday.names, CANDIDATES, every=inday.every, n_refs=inday.n_refs, info={"held_out": day.source}
    )
    algo = Switching(members, policy)
    config = inday.config(day)
    started = _now()
    result = simulate(inst, algo, config, seed=seed)
    check_schedule(inst, result.schedule, config)
    params = inday.params(day)
    digest = config_hash(config.to_dict(), params)
    if algo.params() != params:
        raise RuntimeError(f"{day.key}: the switching run reports other parameters than planned")
    return RunRecord(
        instance=day.key,
        algorithm=ALGORITHM,
        config_hash=digest,
        seed=seed,
        simulation=config.to_dict(),
        params={**params, "slice_arms": list(algo.choices)},
        total_distance=result.total_distance,
        vehicles=result.vehicles,
        evaluations=result.evaluations,
        wall_time_s=result.wall_time_s,
        routes=result.schedule.to_list(),
        rejected=[r.to_dict() for r in result.schedule.rejected],
        version=__version__,
        started_at=started,
        finished_at=_now(),
        host=socket.gethostname(),
    )


@dataclass(frozen=True)
class InDayScore:
    """A stored in-day run: its score (as :mod:`._portfolio` scores), wall time and the member of every slice."""

    score: float
    wall_time: float
    slice_arms: tuple[str, ...]


def in_day_scores(store: str | Path, days: Sequence[CorpusDay], inday: InDay, seed: int = 1) -> dict[str, InDayScore]:
    """The stored in-day runs of ``inday`` on ``days``, by day key."""
    with ResultsStore(store, create=False) as db:
        records = [r for r in db.runs(schedules=True) if r.algorithm == ALGORITHM and r.seed == seed]
    by_key = {(r.instance, r.config_hash): r for r in records}
    out = {}
    for day in days:
        rec = by_key.get((day.key, inday.digest(day)))
        if rec is not None:
            arms = tuple(str(a) for a in rec.params.get("slice_arms", ()))
            out[day.key] = InDayScore(rec.total_distance + _penalty(day, rec.rejected), rec.wall_time_s, arms)
    return out


def switched(scores: dict[str, InDayScore]) -> float:
    """The share of in-day runs whose member changed at least once."""
    return statistics.fmean(len(set(s.slice_arms)) > 1 for s in scores.values()) if scores else 0.0
