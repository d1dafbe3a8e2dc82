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

from ..core._errors import HyperdvrpError
from ._runner import ExperimentReport, plan_grid, run_experiment
from ..algorithms._registry import column, label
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
from ..core._instance import BENCHMARKS
from ..core._reference import paper_table2, paper_table3
from ._report import Column, render_table
from ..selection import (
    MEMSO,
    PAPER_LISTING1_EXCLUDED,
    PAPER_MODEL_FEATURES,
    PAPER_NOT_SIGNIFICANT,
    TWOMPSO,
    FittedModel,
    LooResult,
    fit_model,
    leave_one_out,
    paper_features,
    paper_results,
)
from ._store import ResultsStore

__all__ = [
    "PAPER_CONCLUSIONS",
    "PAPER_ACCURACY",
    "MEASURES",
    "FILES",
    "TABLE2_COLUMNS",
    "TABLE3_COLUMNS",
    "Improvements",
    "Table3",
    "improvement",
    "improvements",
    "run_missing",
    "build",
    "write",
    "plot_predictions",
    "plot_gains",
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
    ("vs_twompso_avg_all_right", "averages vs 2MPSO, every choice right",
     "a maximum of 1.5% improvement if all the predictions were accurate"),
    ("vs_memso_avg", "averages vs MEMSO", "2.8% in comparison with the MEMSO performance"),
    ("vs_twompso_best", "bests (min) vs 2MPSO", "the best performance has been improved by 0.2% ... with 2MPSO"),
    ("vs_memso_best", "bests (min) vs MEMSO", "... and by 2.8% in comparison with MEMSO"),
)

#: what :func:`write` writes into its directory (the figures only with leave-one-out)
FILES: tuple[str, ...] = (
    "table2.md", "table2.tex", "table3.md", "table3.tex", "hyperheuristic.md", "hyperheuristic.tex",
    "hh_predicted_vs_actual.png", "hh_gain.png",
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


def _tf(flag: bool | None) -> str | None:
    return None if flag is None else ("T" if flag else "F")


def _yes(flag: bool | None) -> str | None:
    return None if flag is None else ("yes" if flag else "no")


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
    paper3, paper2 = paper_table3(), paper_table2()
    loo_rows = {r.instance: r for r in loo.rows} if loo else {}
    rows = []
    for k in keys:
        m, t = results[k]["memso_runs"], results[k]["twompso_runs"]
        p = _welch(m, t)
        paper = paper3.get(k, {})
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
        lr = loo_rows.get(k)
        if lr is not None:
            row.update(prediction=lr.prediction, chosen=lr.chosen, correct=lr.correct, gain=lr.gain)
        rows.append(row)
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


def _table2_rows(t3: Table3) -> list[dict[str, Any]]:
    paper = paper_table2()
    out = []
    for key, row in t3.features.items():
        r: dict[str, Any] = {"instance": key, "m_v": row["m_v"], "k_gap": row["k_gap"]}
        for f in PAPER_MODEL_FEATURES:
            r[f] = row[f]
            r[f"paper_{f}"] = paper.get(key, {}).get(f)
        out.append(r)
    return out


TABLE2_COLUMNS: tuple[Column, ...] = (
    Column("instance", "instance"),
    *(c for f in PAPER_MODEL_FEATURES for c in (Column(f, f, ".2f", "r"), Column(f"paper_{f}", "paper", ".2f", "r"))),
    Column("m_v", "m_v", "d", "r"),
    Column("k_gap", "k_gap", "d", "r"),
)

TABLE3_COLUMNS: tuple[Column, ...] = (
    Column("instance", "instance"),
    Column("runs", "runs 2MPSO/MEMSO", "", "r"),
    Column("twompso_min", "2MPSO min", ".2f", "r"),
    Column("paper_twompso_min", "paper", ".2f", "r"),
    Column("twompso_avg", "2MPSO avg", ".2f", "r"),
    Column("paper_twompso_avg", "paper", ".2f", "r"),
    Column("memso_min", "MEMSO min", ".2f", "r"),
    Column("paper_memso_min", "paper", ".2f", "r"),
    Column("memso_avg", "MEMSO avg", ".2f", "r"),
    Column("paper_memso_avg", "paper", ".2f", "r"),
    Column("p_value", "Welch p", ".3g", "r"),
    Column("significant_s", "significant"),
    Column("paper_significant_s", "paper"),
    Column("ratio", "ratio", ".4f", "r"),
    Column("prediction", "predicted", ".4f", "r"),
    Column("chosen", "chosen"),
    Column("paper_chosen", "paper"),
    Column("correct_s", "T/F"),
    Column("paper_correct_s", "paper"),
    Column("gain", "gain [%]", ".2f", "r"),
    Column("paper_gain", "paper", ".2f", "r"),
)


def _table3_display(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows with their flags as the paper prints them (T/F, yes/no)."""
    return [
        {
            **r,
            "significant_s": _yes(r["significant"]),
            "paper_significant_s": _yes(r["paper_significant"]),
            "correct_s": _tf(r.get("correct")),
            "paper_correct_s": _tf(r["paper_correct"]),
        }
        for r in rows
    ]


def _percent(k: int, n: int) -> str:
    return f"{k / n:.0%} ({k} of {n})"


#: the accuracy table of the summary, keys of :func:`_accuracy_rows`
ACCURACY_COLUMNS: tuple[Column, ...] = (
    Column("measure", "measure"), Column("ours", "ours", "", "r"), Column("paper", "paper", "", "r"),
)

#: the Conclusions' improvements, keys of :func:`_improvement_rows`
IMPROVEMENT_COLUMNS: tuple[Column, ...] = (
    Column("measure", "measure"),
    Column("ours", "ours [%]", ".2f", "r"),
    Column("table", "paper's Table 3, same formula [%]", ".3f", "r"),
    Column("text", "paper's text [%]", ".1f", "r"),
)


def _accuracy_rows(t3: Table3) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = [
        {"measure": "accuracy", "paper": _percent(*PAPER_ACCURACY["overall"])},
        {"measure": "accuracy on significant cases", "paper": _percent(*PAPER_ACCURACY["significant"])},
    ]
    if t3.loo:
        sig = [r for r in t3.loo.rows if r.significant]
        rows[0]["ours"] = _percent(sum(r.correct for r in t3.loo.rows), len(t3.loo.rows))
        rows[1]["ours"] = _percent(sum(r.correct for r in sig), len(sig)) if sig else None
    return rows


def _improvement_rows(t3: Table3) -> list[dict[str, Any]]:
    recomputed = improvements(paper_table3().values()).as_dict()
    ours = t3.improvements.as_dict() if t3.improvements else {}
    return [
        {"measure": what, "ours": ours.get(key), "table": recomputed[key], "text": PAPER_CONCLUSIONS[key]}
        for key, what, _ in MEASURES
    ]


def _summary_tex(t3: Table3) -> str:
    """The accuracy and the improvements as two LaTeX tabulars, for a paper's appendix."""
    return "\n".join([
        "% The hyper-heuristic's accuracy and the Conclusions' improvements, written by hyperdvrp experiment table3",
        render_table(_accuracy_rows(t3), ACCURACY_COLUMNS, "latex", missing="n/a"),
        render_table(_improvement_rows(t3), IMPROVEMENT_COLUMNS, "latex", missing="n/a"),
    ])


def _summary(t3: Table3, figures: list[str]) -> str:
    tr = t3.training
    lines = [
        "# The hyper-heuristic: leave-one-out accuracy and the Conclusions' improvements",
        "",
        "Written by `hyperdvrp experiment table3` from the results store, next to the paper's values.",
        "",
        f"- Source: {tr.source}; budget {tr.budget} evaluations per run.",
        "- Configurations: " + "; ".join(str(c) if c else f"{a}: none" for a, c in tr.configs.items()) + ".",
        f"- Instances: {len(t3.rows)} (runs per instance 2MPSO/MEMSO: "
        + ", ".join(sorted({r['runs'] for r in t3.rows}))
        + f"); features computed here (gap statistic seed {t3.random_state}); "
        f"significance: Welch's t-test, p < {t3.alpha:g}.",
        "",
        "## Accuracy",
        "",
    ]
    lines += [render_table(_accuracy_rows(t3), ACCURACY_COLUMNS, "md", missing="n/a"),
              "## Improvements (the Conclusions)", ""]
    lines += [
        "Improvement over algorithm A = 100 · mean over instances of (A_i − HH_i) / HH_i, where HH_i is the "
        "value of the algorithm the leave-one-out model chose (its average; its minimum for bests), and "
        "HH_i = min(MEMSO avg, 2MPSO avg) for 'every choice right'. This is the paper's convention: its "
        "'2MPSO outperforms MEMSO by 2.22% on average' is mean((MEMSO − 2MPSO) / 2MPSO) over Table 3. "
        "The paper's text truncates the first three to one decimal; no formula tried reproduces its two "
        "figures on bests exactly (see `hyperdvrp.experiments._table3`).",
        "",
    ]
    lines += [render_table(_improvement_rows(t3), IMPROVEMENT_COLUMNS, "md", missing="n/a")]
    if t3.conventions:
        lines += _convention_section(t3)
    if t3.model is not None:
        lines += _model_section(t3)
    if t3.notes:
        lines += ["## Notes", "", *(f"- {n}" for n in t3.notes), ""]
    lines += ["## Files", "", "- Table 2: `table2.md`, `table2.tex`", "- Table 3: `table3.md`, `table3.tex`",
              "- Accuracy and improvements: `hyperheuristic.tex`"]
    lines += [f"- Figure: `{f}`" for f in figures]
    return "\n".join(lines) + "\n"


CONVENTION_COLUMNS = (
    Column("convention", "features"),
    Column("accuracy", "accuracy", "", "r"),
    Column("significant", "accuracy on significant cases", "", "r"),
    Column("vs_twompso_avg", "gain vs 2MPSO (averages) [%]", ".2f", "r"),
    Column("vs_memso_avg", "gain vs MEMSO (averages) [%]", ".2f", "r"),
)

_CONVENTION_TEXT = {
    "paper": "paper: min-max over all of the day's locations (reproduces Table 2; reads the future)",
    "morning": "morning: min-max over the depot and the requests known at t = 0 (what a dispatcher knows)",
}


def _convention_section(t3: Table3) -> list[str]:
    """Leave-one-out accuracy and gains with the features of each convention."""
    rows = []
    for c, (loo, imp) in t3.conventions.items():
        sig = [r for r in loo.rows if r.significant]
        rows.append({
            "convention": _CONVENTION_TEXT[c],
            "accuracy": _percent(sum(r.correct for r in loo.rows), len(loo.rows)),
            "significant": _percent(sum(r.correct for r in sig), len(sig)) if sig else None,
            "vs_twompso_avg": imp.vs_twompso_avg,
            "vs_memso_avg": imp.vs_memso_avg,
        })
    return [
        "",
        "## Features from the morning, or from the whole day",
        "",
        "The tables above scale the coordinates as the paper does, over every location of the day, "
        "which reproduces its Table 2 but uses requests not known in the morning. `hh solve` and the "
        "dispatch service choose with the morning convention, which scales over the depot and the "
        "requests known at t = 0 only (or a declared service area). The same leave-one-out in both:",
        "",
        render_table(rows, CONVENTION_COLUMNS, "md", missing="n/a"),
    ]


def _model_section(t3: Table3) -> list[str]:
    """Our model next to Listing 1, and how often each variable survives selection in a fold."""
    paper_f, paper_r = paper_features(), paper_results()
    listing = fit_model(paper_f, paper_r, instances=[n for n in paper_r if n != PAPER_LISTING1_EXCLUDED])
    paper_loo = leave_one_out(paper_f, paper_r)
    lines = [
        "## The model (the paper's Listing 1)",
        "",
        f"Selected by backward step-AIC and fitted on all {len(t3.model.instances)} instances of ours:",
        "",
        "```",
        t3.model.summary().strip(),
        "```",
        "",
        f"The paper's Listing 1 (refitted here on its Tables 2 and 3, all benchmarks but "
        f"{PAPER_LISTING1_EXCLUDED}) selects {', '.join(listing.selected)}. "
        "How often each candidate variable is selected in the leave-one-out folds:",
        "",
    ]
    folds = t3.loo.rows if t3.loo else []
    rows = [
        {
            "variable": name,
            "ours": f"{sum(name in r.selected for r in folds)} of {len(folds)}" if folds else None,
            "ours_all": "yes" if name in t3.model.selected else "no",
            "paper": f"{sum(name in r.selected for r in paper_loo.rows)} of {len(paper_loo.rows)}",
            "listing": "yes" if name in listing.selected else "no",
        }
        for name in PAPER_MODEL_FEATURES
    ]
    cols = (
        Column("variable", "variable"),
        Column("ours", "folds selecting it (ours)", "", "r"),
        Column("ours_all", "in our full model"),
        Column("paper", "folds selecting it (paper's tables)", "", "r"),
        Column("listing", "in Listing 1"),
    )
    return [*lines, render_table(rows, cols, "md", missing="n/a")]


def write(t3: Table3, out: str | Path) -> list[Path]:
    """Write the tables (Markdown and LaTeX), the summary and, with leave-one-out, the figures.

    Returns the paths written.  ``out`` is created if missing.
    """
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HyperdvrpError(f"cannot create {out}: {exc.strerror or exc}") from None
    written: list[Path] = []
    figures: list[str] = []
    t2_rows = _table2_rows(t3)
    t3_rows = _table3_display(t3.rows)
    files: dict[str, str] = {
        "table2.md": "# Table 2: features of the requests known at t = 0 (ours, then the paper's)\n\n"
        + render_table(t2_rows, TABLE2_COLUMNS, "md"),
        "table2.tex": "% Table 2, written by hyperdvrp experiment table3\n"
        + render_table(t2_rows, TABLE2_COLUMNS, "latex"),
        "table3.md": "# Table 3: MEMSO and 2MPSO, and the leave-one-out hyper-heuristic (ours, then the paper's)\n\n"
        + render_table(t3_rows, TABLE3_COLUMNS, "md"),
        "table3.tex": "% Table 3, written by hyperdvrp experiment table3\n"
        + render_table(t3_rows, TABLE3_COLUMNS, "latex"),
    }
    try:
        if t3.loo:
            for name, plot in (("hh_predicted_vs_actual.png", plot_predictions), ("hh_gain.png", plot_gains)):
                plot(t3.rows, out / name)
                written.append(out / name)
                figures.append(name)
        files["hyperheuristic.md"] = _summary(t3, figures)
        files["hyperheuristic.tex"] = _summary_tex(t3)
        for name, text in files.items():
            (out / name).write_text(text, encoding="utf-8")
            written.append(out / name)
    except OSError as exc:
        raise HyperdvrpError(f"cannot write into {out}: {exc.strerror or exc}") from None
    return written


# --------------------------------------------------------------------------- figures


def _significance_colour(flag: bool | None) -> str:
    return "tab:blue" if flag else "silver"


def plot_predictions(rows: Sequence[Mapping[str, Any]], path: str | Path) -> None:
    """Leave-one-out prediction against the observed ``avg(MEMSO)/avg(2MPSO)``, one point per instance.

    The diagonal is a perfect prediction; the lines at 1 split the plane
    into the four outcomes: a point is a right choice when it lies in the
    lower-left (MEMSO predicted and better) or upper-right quadrant.
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    pts = [r for r in rows if r.get("prediction") is not None]
    if not pts:
        raise ValueError("no leave-one-out predictions to plot")
    x = [r["ratio"] for r in pts]
    y = [r["prediction"] for r in pts]
    fig = Figure(figsize=(6.5, 6.0), layout="constrained")
    ax = fig.add_subplot()
    ax.scatter(x, y, c=[_significance_colour(r["significant"]) for r in pts], edgecolors="black",
               linewidths=0.5, zorder=3)
    for r, xi, yi in zip(pts, x, y):
        ax.annotate(r["instance"], (xi, yi), xytext=(3, 3), textcoords="offset points", fontsize=7)
    lo, hi = min(x + y + [1.0]), max(x + y + [1.0])
    pad = 0.05 * (hi - lo or 1.0)
    lo, hi = lo - pad, hi + pad
    ax.plot([lo, hi], [lo, hi], "--", color="grey", linewidth=0.8, label="prediction = observed")
    ax.axvline(1.0, color="black", linewidth=0.8, linestyle=":")
    ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("observed avg(MEMSO) / avg(2MPSO)")
    ax.set_ylabel("leave-one-out prediction")
    ax.set_title("MEMSO chosen below the horizontal line; MEMSO better left of the vertical one", fontsize=9)
    ax.legend(handles=[
        Line2D([], [], marker="o", linestyle="", markerfacecolor=_significance_colour(True),
               markeredgecolor="black", label="significant difference"),
        Line2D([], [], marker="o", linestyle="", markerfacecolor=_significance_colour(False),
               markeredgecolor="black", label="not significant"),
        Line2D([], [], linestyle="--", color="grey", label="prediction = observed"),
        Line2D([], [], linestyle=":", color="black", label="ratio = 1 (decision)"),
    ], fontsize=8)
    fig.savefig(path, dpi=150)


def plot_gains(rows: Sequence[Mapping[str, Any]], path: str | Path) -> None:
    """The leave-one-out gain per instance (bars coloured by significance), the paper's as markers."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    bars = [r for r in rows if r.get("gain") is not None]
    if not bars:
        raise ValueError("no leave-one-out gains to plot")
    fig = Figure(figsize=(max(6.0, 0.4 * len(bars) + 2.0), 4.5), layout="constrained")
    ax = fig.add_subplot()
    pos = range(len(bars))
    ax.bar(pos, [r["gain"] for r in bars], color=[_significance_colour(r["significant"]) for r in bars],
           edgecolor="black", linewidth=0.5)
    paper = [(i, r["paper_gain"]) for i, r in enumerate(bars) if r.get("paper_gain") is not None]
    if paper:
        ax.scatter([i for i, _ in paper], [g for _, g in paper], marker="x", color="black", zorder=3)
    ax.axhline(0.0, color="black", linewidth=0.8)
    ax.set_xticks(list(pos), [r["instance"] for r in bars], rotation=45, ha="right")
    ax.set_ylabel("gain of the choice [%]")
    ax.legend(handles=[
        Patch(facecolor=_significance_colour(True), edgecolor="black", label="significant difference"),
        Patch(facecolor=_significance_colour(False), edgecolor="black", label="not significant"),
        Line2D([], [], marker="x", linestyle="", color="black", label="paper's gain"),
    ], fontsize=8)
    fig.savefig(path, dpi=150)
