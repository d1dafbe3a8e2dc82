"""Labels for the decisions during the day, by branching: play the day to slice s, finish it with each member.

A per-day label says which arm is best for a whole day; a decision at slice
``s`` asks which arm is best for the rest of it, from the state the morning's
arm has left.  For every labelled day and decision point ``s``, the first
member plans slices ``0..s-1`` and member ``b`` the rest (a
:class:`Branch` policy): the day's score under each ``b`` is the label, the
features of the rest of the day at ``s``
(:func:`hyperdvrp.selection.rest_of_day`) its row.  The first member
finishing its own day is the first member's own run (a single arm never
hands over: the same seed gives the same day), read from the store.

The branches are replays, not copies: with the same seed the prefix is the
same day up to ``s`` in every branch, so nothing needs to be copied.  They
are stored as ordinary runs (algorithm ``switch``), the features at ``s``
kept in the record's parameters (an outcome, outside the hash).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..algorithms._registry import make_algorithm
from ..algorithms._switching import Switching
from ..core._interface import Snapshot
from ..core._simulation import simulate
from ..core._validate import check_schedule
from ..selection._inday import rest_of_day
from ._corpus import CorpusDay, load_day
from ._inday import ALGORITHM, InDay, held_out_days, stored_runs
from ._portfolio import _cell, _penalty
from ._portfolio_report import training
from ._runner import _now, run_record
from ._store import ResultsStore, RunRecord, config_hash

__all__ = ["POINTS", "Branch", "BranchRow", "branch_rows", "run_branches"]

#: the decision points labelled by branching, as slice indices
POINTS: tuple[int, ...] = (10, 20, 30)


@dataclass
class Branch:
    """The first member before slice ``at``, ``then`` from it; keeps the rest of the day's features at ``at``."""

    first: str
    then: str
    at: int
    n_refs: int = 50
    features: dict[str, float] = field(default_factory=dict)

    def __call__(self, snapshot: Snapshot) -> str:
        if snapshot.slice_index == self.at:
            self.features = rest_of_day(snapshot, n_refs=self.n_refs)
        return self.first if snapshot.slice_index < self.at else self.then

    def params(self) -> dict[str, Any]:
        return {"prefix": self.first, "then": self.then, "at": self.at}


def _params(inday: InDay, then: str, at: int) -> dict:
    members = {a.name: {"algorithm": a.algorithm, **a.full_params()} for a in inday.members}
    return {"members": members, "policy": Branch(inday.names[0], then, at).params()}


def run_branches(
    store: str | Path,
    inday: InDay,
    *,
    points: Sequence[int] = POINTS,
    step: int = 3,
    seed: int = 1,
    progress: Callable[[str], None] | None = None,
) -> tuple[int, int]:
    """Every branch of every ``step``-th day (the in-day choice's held-out days); ``(run, already stored)``."""
    t = training(store, inday.members, budget=inday.budget, n_refs=inday.n_refs)
    days = held_out_days(t, step)
    stored = stored_runs(store, seed)
    done = skipped = 0
    for day in days:
        for at in points:
            for then in inday.names[1:]:
                config = inday.config(day)
                params = _params(inday, then, at)
                digest = config_hash(config.to_dict(), params)
                if (day.key, digest) in stored:
                    skipped += 1
                    continue
                record = _run(day, inday, then, at, seed)
                with ResultsStore(store) as db:
                    db.add(record)
                done += 1
                if progress is not None:
                    progress(f"{day.key} from slice {at} with {then}: {record.total_distance:.1f}")
    return done, skipped


def _run(day: CorpusDay, inday: InDay, then: str, at: int, seed: int) -> RunRecord:
    inst = load_day(day.key)
    members = {a.name: make_algorithm(a.algorithm, **dict(a.params)) for a in inday.members}
    policy = Branch(inday.names[0], then, at, inday.n_refs)
    config = inday.config(day)
    started = _now()
    result = simulate(inst, Switching(members, policy), config, seed=seed)
    check_schedule(inst, result.schedule, config)
    params = _params(inday, then, at)
    return run_record(
        day.key,
        ALGORITHM,
        config_hash(config.to_dict(), params),
        seed,
        result,
        {**params, "features_at": {k: (v if math.isfinite(v) else None) for k, v in policy.features.items()}},
        started,
    )


@dataclass(frozen=True)
class BranchRow:
    """A labelled decision: day, source, slice, the features then, each member's score over the first's."""

    day: str
    source: str
    at: int
    features: dict[str, float]
    ratios: dict[str, float]
    weight: float


def branch_rows(
    store: str | Path, days: Sequence[CorpusDay], inday: InDay, points: Sequence[int] = POINTS, seed: int = 1
) -> list[BranchRow]:
    """The labelled decisions stored for ``days``: those whose every branch and first member's run are stored."""
    first = inday.members[0]
    with ResultsStore(store, create=False) as db:
        records = [
            r for r in db.runs(rejections=True) if r.seed == seed and r.algorithm in (ALGORITHM, first.algorithm)
        ]
    by_key = {(r.instance, r.algorithm, r.config_hash): r for r in records}
    rows = []
    for day in days:
        own = by_key.get((day.key, first.algorithm, _cell(day, first, inday.budget)[2]))
        if own is None:
            continue
        base = own.total_distance + _penalty(day, own.rejected)
        config = inday.config(day).to_dict()
        for at in points:
            recs = [
                by_key.get((day.key, ALGORITHM, config_hash(config, _params(inday, b, at)))) for b in inday.names[1:]
            ]
            if any(r is None for r in recs):
                continue
            ratios = {first.name: 1.0}
            feats: dict[str, float] = {}
            for b, r in zip(inday.names[1:], recs, strict=True):
                assert r is not None
                ratios[b] = (r.total_distance + _penalty(day, r.rejected)) / base
                feats = {k: math.nan if v is None else float(v) for k, v in r.params["features_at"].items()}
            rows.append(BranchRow(day.key, day.source, at, feats, ratios, base))
    return rows
