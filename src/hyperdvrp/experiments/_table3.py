"""The paper's whole experiment from a results store: Tables 2 and 3, accuracy, the Conclusions' gains.

``experiment table3`` is the paper's Sections 5 and 6 redone: run what the
store lacks of the grid (30 MEMSO and 20 2MPSO runs of each of the 21
benchmarks at 10^6 evaluations), then tabulate from the store, each number
next to the one the paper printed:

* Table 2: the features of the requests known at ``t = 0`` (computed here).
* Table 3: min and average of both algorithms, the significance of the
  difference (Welch's t-test on the per-run totals), and the leave-one-out
  hyper-heuristic: prediction, choice, whether right, gain.
* The accuracy overall and on the significant cases, and the improvements
  of the Conclusions (:func:`improvements`).
* Two figures: leave-one-out predictions against the observed ratios, and
  the gain per instance.

Leave-one-out needs :data:`~hyperdvrp.experiments._hyperheuristic.MIN_LOO` instances; with
fewer, Tables 2 and 3 are still written (without the hyper-heuristic's
columns) and the summary says how many are needed.

The Conclusions' improvements
-----------------------------
The paper does not define them.  Section 4's "2MPSO outperforms MEMSO by
2.22% on average" is, on Table 3, ``mean_i (MEMSO_i - 2MPSO_i) / 2MPSO_i``
(2.219%; with the worse one as denominator it would be 1.66%): the authors
measure how much worse the compared algorithm is *relative to the better
one*.  With the hyper-heuristic's value ``HH_i`` (the chosen algorithm's
average, or minimum for "best") in that place, the improvement over
algorithm ``A`` is ``100 * mean_i (A_i - HH_i) / HH_i`` over all instances,
and "if all the predictions were accurate" takes ``HH_i = min(MEMSO_i,
2MPSO_i)`` on averages.  On the paper's own Table 3 this gives 0.680, 1.505
and 2.873 for the three figures on averages, printed as 0.6, 1.5 and 2.8:
the paper's digits truncated to one decimal.  The two on bests come out as
0.193 and 2.969 against the printed 0.2 and 2.8: close, but of all the
definitions tried (relative to either value, to the larger or smaller,
log-ratios, geometric means, ratios of sums, the significant subset, other
rounding, any one or two instances left out, any one or two choices
flipped), none reproduces all five printed figures, and none averaged over
all 21 instances gives 2.8 for the bests against MEMSO.  The summary therefore shows
three columns: ours, the paper's Table 3 put through the same formulas,
and the paper's text.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..algorithms._registry import column, label
from ..core._instance import BENCHMARKS
from ..core._reference import paper_table3
from ..selection import (
    MEMSO,
    PAPER_NOT_SIGNIFICANT,
    TWOMPSO,
    FittedModel,
    LooResult,
    LooRow,
    fit_model,
    leave_one_out,
)
from ..selection._features import CONVENTIONS, DEFAULT_N_REFS
from ._hyperheuristic import (
    LABELS,
    MIN_FIT,
    MIN_LOO,
    PAPER_BUDGET,
    NotEnoughInstancesError,
    TrainingData,
    computed_features,
    training_data,
)
from ._runner import ExperimentReport, plan_grid, run_experiment
from ._store import ResultsStore

__all__ = [
    "PAPER_CONCLUSIONS",
    "PAPER_ACCURACY",
    "MEASURES",
    "Improvements",
    "Table3",
    "improvement",
    "improvements",
    "run_missing",
    "build",
]

#: the improvements the paper's Conclusions print, in percent (see :class:`Improvements`)
PAPER_CONCLUSIONS: dict[str, float] = {
    "vs_twompso_avg": 0.6,
    "vs_twompso_avg_all_right": 1.5,
    "vs_memso_avg": 2.8,
    "vs_twompso_best": 0.2,
    "vs_memso_best": 2.8,
}

#: the paper's leave-one-out accuracy: (correct, instances) overall and on the significant cases
PAPER_ACCURACY: dict[str, tuple[int, int]] = {"overall": (14, 21), "significant": (14, 17)}

#: each improvement: its key, what it compares, the paper's words
MEASURES: tuple[tuple[str, str, str], ...] = (
    ("vs_twompso_avg", "averages vs 2MPSO", "0.6% improvement in comparison with the 2MPSO average performance"),
    (
        "vs_twompso_avg_all_right",
        "averages vs 2MPSO, every choice right",
        "a maximum of 1.5% improvement if all the predictions were accurate",
    ),
    ("vs_memso_avg", "averages vs MEMSO", "2.8% in comparison with the MEMSO performance"),
    ("vs_twompso_best", "bests (min) vs 2MPSO", "the best performance has been improved by 0.2% ... with 2MPSO"),
    ("vs_memso_best", "bests (min) vs MEMSO", "... and by 2.8% in comparison with MEMSO"),
)

#: label -> the prefix of its columns (``"2MPSO"`` -> ``twompso_avg``)
_PREFIX = {label(a): column(a) for a in LABELS}


# --------------------------------------------------------------------------- the Conclusions


def improvement(reference: Sequence[float], achieved: Sequence[float]) -> float:
    """``100 * mean_i (reference_i - achieved_i) / achieved_i``: how much worse ``reference`` is, in percent.

    The paper's convention (see the module notes): the difference relative
    to the value of the better method, averaged over instances.
    """
    if len(reference) != len(achieved) or not reference:
        raise ValueError("improvement needs two equally long, non-empty sequences")
    return 100.0 * statistics.fmean((r - a) / a for r, a in zip(reference, achieved))


@dataclass(frozen=True)
class Improvements:
    """The Conclusions' five improvements of the hyper-heuristic, in percent.

    Attributes
    ----------
    vs_twompso_avg, vs_memso_avg
        Averages: the chosen algorithm's average against 2MPSO's / MEMSO's.
    vs_twompso_avg_all_right
        The same against 2MPSO had every choice been right (the better average chosen).
    vs_twompso_best, vs_memso_best
        Bests: the chosen algorithm's minimum against 2MPSO's / MEMSO's.
    """

    vs_twompso_avg: float
    vs_twompso_avg_all_right: float
    vs_memso_avg: float
    vs_twompso_best: float
    vs_memso_best: float

    def as_dict(self) -> dict[str, float]:
        return {key: getattr(self, key) for key, _, _ in MEASURES}


def improvements(rows: Iterable[Mapping[str, Any]]) -> Improvements:
    """The Conclusions' improvements from Table 3 rows.

    Parameters
    ----------
    rows
        Mappings with ``twompso_min, twompso_avg, memso_min, memso_avg`` and
        ``chosen`` (``"MEMSO"`` or ``"2MPSO"``): the paper's
        :func:`~hyperdvrp.core._reference.paper_table3` rows, or :class:`Table3`'s.
    """
    rows = list(rows)
    if not rows:
        raise ValueError("no rows")

    def col(kind: str, alg: str) -> list[float]:
        return [float(r[f"{_PREFIX[alg]}_{kind}"]) for r in rows]

    def chosen(kind: str) -> list[float]:
        return [float(r[f"{_PREFIX[r['chosen']]}_{kind}"]) for r in rows]

    best_avg = [min(r["memso_avg"], r["twompso_avg"]) for r in rows]
    return Improvements(
        vs_twompso_avg=improvement(col("avg", TWOMPSO), chosen("avg")),
        vs_twompso_avg_all_right=improvement(col("avg", TWOMPSO), best_avg),
        vs_memso_avg=improvement(col("avg", MEMSO), chosen("avg")),
        vs_twompso_best=improvement(col("min", TWOMPSO), chosen("min")),
        vs_memso_best=improvement(col("min", MEMSO), chosen("min")),
    )


# --------------------------------------------------------------------------- running


def run_missing(
    store: str | Path,
    instances: Iterable[str] = BENCHMARKS,
    runs: int | Mapping[str, int] | None = None,
    budget: int = PAPER_BUDGET,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    connect_timeout: float = 10.0,
    progress: bool = True,
) -> ExperimentReport:
    """Run the runs of the paper's grid that ``store`` lacks.

    The grid is :func:`~hyperdvrp.experiments._runner.plan_grid` of MEMSO and 2MPSO
    at their published settings and ``budget``; ``runs=None`` is the
    paper's 30 MEMSO and 20 2MPSO runs per instance.  Its configurations are
    the published ones, which :func:`build` prefers, so the tables use
    exactly these runs (and any more of the same configuration).
    """
    specs = plan_grid(list(instances), tuple(LABELS), runs, budget=budget)
    return run_experiment(
        specs, store, workers=workers, scheduler=scheduler, connect_timeout=connect_timeout, progress=progress
    )


# --------------------------------------------------------------------------- the tables


@dataclass
class Table3:
    """The experiment as tabulated from a store.

    Attributes
    ----------
    training
        The store's data at the budget (configurations, per-run totals).
    features
        Computed features of the tabulated instances.
    rows
        One dict per instance, in benchmark order: ``instance``,
        ``twompso_min/avg``, ``memso_min/avg``, ``runs`` (``"2MPSO/MEMSO"``),
        ``p_value`` (Welch), ``significant``, ``ratio``, and with
        leave-one-out ``prediction, chosen, correct, gain``; each with its
        ``paper_`` counterpart where the paper has one.
    loo
        The leave-one-out result, ``None`` with fewer than
        :data:`~hyperdvrp.experiments._hyperheuristic.MIN_LOO` instances.
    improvements
        Ours (``None`` without leave-one-out).
    model
        The model selected and fitted on all the tabulated instances (the
        counterpart of the paper's Listing 1); ``None`` with too few.
    random_state, alpha
        The features' gap-statistic seed and the t-test's level, for the summary.
    conventions
        ``{convention: (leave-one-out, improvements)}`` with the features
        computed in each convention (:data:`hyperdvrp.selection._features.CONVENTIONS`);
        the tables above use the paper's, which reproduces its Table 2.
    notes
        What was left out and why.
    """

    training: TrainingData
    features: dict[str, dict[str, float]]
    rows: list[dict[str, Any]]
    loo: LooResult | None
    improvements: Improvements | None
    model: FittedModel | None
    random_state: int
    alpha: float
    conventions: dict[str, tuple[LooResult, Improvements]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


def _welch(a: Sequence[float], b: Sequence[float]) -> float | None:
    """Welch's t-test p-value (as :func:`hyperdvrp.selection.leave_one_out` computes it), ``None`` below 2 runs."""
    if len(a) < 2 or len(b) < 2:
        return None
    from scipy.stats import ttest_ind

    p = float(ttest_ind(a, b, equal_var=False).pvalue)
    return p if math.isfinite(p) else None


def _row(
    k: str, result: Mapping[str, Any], paper: Mapping[str, Any], lr: LooRow | None, alpha: float
) -> dict[str, Any]:
    """Table 3's row of instance ``k``: our runs' statistics, the paper's, and the leave-one-out's choice."""
    m, t = result["memso_runs"], result["twompso_runs"]
    p = _welch(m, t)
    row: dict[str, Any] = {
        "instance": k,
        "twompso_min": min(t),
        "twompso_avg": statistics.fmean(t),
        "memso_min": min(m),
        "memso_avg": statistics.fmean(m),
        "runs": f"{len(t)}/{len(m)}",
        "p_value": p,
        "significant": None if p is None else p < alpha,
        "paper_significant": (k not in PAPER_NOT_SIGNIFICANT) if paper else None,
        "ratio": statistics.fmean(m) / statistics.fmean(t),
        **{f"paper_{c}": paper.get(c) for c in ("twompso_min", "twompso_avg", "memso_min", "memso_avg")},
        "paper_chosen": paper.get("chosen"),
        "paper_correct": paper.get("correct"),
        "paper_gain": paper.get("gain_percent"),
    }
    if lr is not None:
        row.update(prediction=lr.prediction, chosen=lr.chosen, correct=lr.correct, gain=lr.gain)
    return row


def build(
    store: str | Path,
    instances: Iterable[str] = BENCHMARKS,
    budget: int = PAPER_BUDGET,
    *,
    random_state: int = 0,
    n_refs: int = DEFAULT_N_REFS,
    alpha: float = 0.05,
) -> Table3:
    """Tabulate the experiment from ``store``: statistics, features, leave-one-out, improvements.

    Parameters
    ----------
    store
        An existing results store.
    instances
        The instances to tabulate (those with runs of both algorithms).
    budget
        Runs of this budget only, one configuration per algorithm
        (:func:`hyperdvrp.experiments._hyperheuristic.training_data`).
    random_state, n_refs
        The gap statistic's seed and reference sets for the features.
    alpha
        Significance level of the t-test.

    Raises
    ------
    hyperdvrp.experiments._store.StoreNotFoundError
        If ``store`` does not exist.
    NotEnoughInstancesError
        If none of ``instances`` has runs of both algorithms at ``budget``.
    """
    with ResultsStore(store, create=False) as db:
        training = training_data(db, budget)
    wanted = list(dict.fromkeys(instances))
    notes: list[str] = []
    missing = [n for n in wanted if n not in training.results]
    if missing:
        notes.append(f"no runs of both algorithms at budget {budget} for {', '.join(missing)}: left out")
    keys = [n for n in wanted if n in training.results]
    by_convention = {
        c: computed_features(keys, random_state=random_state, n_refs=n_refs, convention=c) for c in CONVENTIONS
    }
    features, skipped = by_convention["paper"]
    notes.extend(f"left out {key}: {why}" for key, why in skipped.items())
    keys = [k for k in keys if k in features]
    if not keys:
        raise NotEnoughInstancesError(
            training.shortfall(1, "a table")
            or f"{training.source} holds runs of both algorithms at budget {budget} for none of {', '.join(wanted)}"
        )
    results = {k: training.results[k] for k in keys}
    loo = None
    if len(keys) >= MIN_LOO:
        loo = leave_one_out(features, results, alpha=alpha)
    else:
        notes.append(
            f"leave-one-out needs at least {MIN_LOO} instances with runs of both algorithms, "
            f"{len(keys)} here: the hyper-heuristic's columns, the accuracy, the improvements "
            "and the figures are left out"
        )
    paper3 = paper_table3()
    loo_rows = {r.instance: r for r in loo.rows} if loo else {}
    rows = [_row(k, results[k], paper3.get(k, {}), loo_rows.get(k), alpha) for k in keys]
    conventions: dict[str, tuple[LooResult, Improvements]] = {}
    for c, (feats, _) in by_convention.items():
        if loo is None or any(k not in feats for k in keys):
            continue
        c_loo = leave_one_out({k: feats[k] for k in keys}, results, alpha=alpha)
        chosen = {r.instance: r.chosen for r in c_loo.rows}
        conventions[c] = (c_loo, improvements([{**row, "chosen": chosen[row["instance"]]} for row in rows]))
    return Table3(
        training=training,
        features=features,
        rows=rows,
        loo=loo,
        improvements=improvements(rows) if loo else None,
        model=fit_model(features, results) if len(keys) >= MIN_FIT else None,
        random_state=random_state,
        alpha=alpha,
        conventions=conventions,
        notes=notes,
    )
