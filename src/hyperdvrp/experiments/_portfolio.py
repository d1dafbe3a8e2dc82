"""A portfolio on a corpus: plan its runs for the runner, and read back one score per (day, arm).

The runs are ordinary runs of the results store: an arm's run on a day is
stored under the day's key, the arm's algorithm and the hash of the arm's
simulation settings (with the day's cut-off) and full parameters, so the
runner resumes a portfolio like any grid, and the score table is found
again by planning the same runs and looking their keys up.

A day's *score* under an arm is the mean over its runs of the total
distance plus, for every request the day rejected, twice that request's
distance from the depot (what a dedicated trip would cost).  A late
cut-off makes some requests unservable by any vehicle; two arms that reject
different numbers of them are compared on what they left undone too.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core import leg_lengths
from ..core._limits import MAX_GRID_RUNS
from ..core._simulation import SimulationConfig
from ._arms import Arm
from ._corpus import CorpusDay, load_day
from ._runner import ExperimentError, RunSpec, _runs_for
from ._store import ResultsStore, config_hash

__all__ = ["DayScores", "plan_portfolio", "portfolio_cells", "portfolio_scores"]


def _cell(day: CorpusDay, arm: Arm, budget: int | None) -> tuple[SimulationConfig, dict, str]:
    config = arm.config(cutoff=day.cutoff if day.family == "variant" else None, budget=budget)
    params = arm.full_params()
    return config, params, config_hash(config.to_dict(), params)


def portfolio_cells(
    days: Sequence[CorpusDay], arms: Sequence[Arm], budget: int | None = None
) -> set[tuple[str, str, str]]:
    """The ``(instance, algorithm, config_hash)`` under which the runs of ``arms`` on ``days`` are stored."""
    return {(day.key, arm.algorithm, _cell(day, arm, budget)[2]) for day in days for arm in arms}


def plan_portfolio(
    days: Sequence[CorpusDay],
    arms: Sequence[Arm],
    runs: int | Mapping[str, int] | None = 1,
    *,
    seed_start: int = 1,
    budget: int | None = None,
) -> list[RunSpec]:
    """Every run of every arm on every day, round by round (every day's run 0 first), day by day within a round.

    ``runs`` is per (day, arm): a number, ``{arm name: number}``, or ``None``
    for the paper's counts by algorithm.  ``budget`` is the budget of every
    arm that sets none (``None``: the algorithm's published 10^6).
    """
    if not days or not arms:
        raise ExperimentError("the portfolio is empty: give at least one day and one arm")
    counts = {
        arm.name: _runs_for(arm.name, runs) if isinstance(runs, Mapping) else _runs_for(arm.algorithm, runs)
        for arm in arms
    }
    # day by day, every arm of a day together: a portfolio stopped half-way has whole days
    cells = [(day, arm, *_cell(day, arm, budget), counts[arm.name]) for day in days for arm in arms]
    total = sum(c[-1] for c in cells)
    if total > MAX_GRID_RUNS:
        raise ExperimentError(f"the portfolio has {total} runs, more than the {MAX_GRID_RUNS} one experiment plans")
    rounds = max(c[-1] for c in cells)
    return [
        RunSpec(day.key, arm.algorithm, seed_start + k, config, params, digest)
        for k in range(rounds)
        for day, arm, config, params, digest, n in cells
        if k < n
    ]


@dataclass(frozen=True)
class DayScores:
    """The stored outcome of every arm on one day: per-run scores and mean wall time, by arm name."""

    day: CorpusDay
    scores: dict[str, tuple[float, ...]]
    wall_time: dict[str, float]

    def mean(self, arm: str) -> float:
        return statistics.fmean(self.scores[arm])


def _penalty(day: CorpusDay, rejected: Iterable[Mapping[str, object]] | None) -> float:
    if not rejected:
        return 0.0
    inst = load_day(day.key)
    ids = [int(r["request"]) for r in rejected if isinstance(r.get("request"), int)]  # type: ignore[call-overload]
    if not ids:
        return 0.0
    return float(2.0 * leg_lengths(inst.coords, np.zeros(len(ids), dtype=np.int64), np.array(ids)).sum())


def portfolio_scores(
    store: str | Path,
    days: Sequence[CorpusDay],
    arms: Sequence[Arm],
    *,
    seed_start: int = 1,
    runs: int | None = None,
    budget: int | None = None,
) -> list[DayScores]:
    """The days on which every arm has at least one stored run, with their scores, in ``days`` order.

    ``runs=None`` takes every stored seed from ``seed_start`` on.
    """
    with ResultsStore(store, create=False) as db:
        records = {r.key: r for r in db.runs(rejections=True)}
    by_cell: dict[tuple[str, str, str], list] = {}
    for key, rec in records.items():
        if key.seed >= seed_start and (runs is None or key.seed < seed_start + runs):
            by_cell.setdefault((key.instance, key.algorithm, key.config_hash), []).append(rec)
    out = []
    for day in days:
        scores, walls = {}, {}
        for arm in arms:
            _, _, digest = _cell(day, arm, budget)
            recs = sorted(by_cell.get((day.key, arm.algorithm, digest), []), key=lambda r: r.seed)
            if not recs:
                break
            scores[arm.name] = tuple(r.total_distance + _penalty(day, r.rejected) for r in recs)
            walls[arm.name] = statistics.fmean(r.wall_time_s for r in recs)
        else:
            if all(math.isfinite(v) for s in scores.values() for v in s):
                out.append(DayScores(day, scores, walls))
    return out
