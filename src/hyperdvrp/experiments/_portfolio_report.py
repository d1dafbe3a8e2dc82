"""The portfolio's report: every arm, the single best, the oracle, the selectors on held-out days, where each arm wins.

:func:`build` reads the scores of a portfolio from the results store
(:func:`hyperdvrp.experiments._portfolio.portfolio_scores`), computes every
day's morning features (:func:`hyperdvrp.selection._morning.morning_features`),
and lets each selector choose every day with the day's source held out
(:func:`hyperdvrp.selection._choice.grouped_choices`).  :func:`write`
renders ``portfolio.md`` and one figure per grouping, as ``experiment
table3`` renders Table 3.

Measures
--------
* a choice's **sum**: the sum over days of the chosen arm's mean score (a
  long day weighs more), and its **mean**: the mean over days of the chosen
  arm's score over the day's best (every day alike);
* the **single best** arm: the smallest sum (or mean) over all days (in
  hindsight, so a strict baseline), and the *held-out single best*: per
  fold, the arm best on the training sources;
* the **oracle**: every day's best arm;
* a selector's **captured share**: ``(single best - selector) / (single best
  - oracle)``, the part of the room the choice wins, by either measure;
* **accuracy**: the share of days the selector chose the best arm; *on
  significant cases*: among the days where the best arm is better than the
  second by Welch's t-test (p < 0.05), which needs two runs per arm.
"""

from __future__ import annotations

import itertools
import math
import statistics
import warnings
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..core._errors import HyperdvrpError
from ..plotting._wins import plot_wins
from ..selection._choice import SELECTORS, ForestSelector, PairwiseSelector, RatioSelector, grouped_choices
from ..selection._features import MOMENTS
from ..selection._morning import EXTRA_FEATURES, morning_features
from ._archive import export_runs
from ._arms import Arm
from ._corpus import CorpusDay, corpus_of, load_day, parse_day
from ._portfolio import DayScores, portfolio_cells, portfolio_scores
from ._report import Column, render_table
from ._store import ResultsStore

__all__ = [
    "CANDIDATES",
    "PortfolioReport",
    "Training",
    "build",
    "fit_choice",
    "render",
    "store_days",
    "training",
    "write",
]

#: the selectors' candidate variables: Table 2's moments and nc, then size, dynamism and tightness
CANDIDATES: tuple[str, ...] = (*MOMENTS, "nc", *EXTRA_FEATURES)
#: the pick of :meth:`PortfolioReport.measure` that is every day's best arm
ORACLE = "(oracle)"
#: the choice that runs, on each held-out day, the single best arm of the training days (a baseline, no model)
HELD_OUT_SINGLE_BEST = "held-out single best"
#: the arms file a page's Reproduce lines name unless told another (None there: the paper's pair, no file)
ARMS_FILE = "benchmarks/portfolio.toml"
#: the archive of the runs a page is made from, written beside it (``experiment import`` reads it)
RUNS = "runs.jsonl.gz"
#: Welch's test level for "significantly different"
ALPHA = 0.05


def store_days(store: str | Path) -> list[CorpusDay]:
    """The corpus days the store has runs of (benchmarks and day keys; files are left out), in key order."""
    with ResultsStore(store, create=False) as db:
        keys = sorted({k.instance for k in db.keys()})
    out = []
    for key in keys:
        try:
            out.append(parse_day(key))
        except HyperdvrpError:
            continue
    return out


@dataclass
class PortfolioReport:
    """What the report says; every figure is computed from ``days`` and ``choices``."""

    arms: tuple[Arm, ...]
    reference: str
    days: list[DayScores]
    features: dict[str, dict[str, float]]
    choices: dict[str, dict[str, str]]
    budget: int | None
    store: str
    candidates: list[str] = field(default_factory=lambda: list(CANDIDATES))
    arms_file: str | None = ARMS_FILE  # as the Reproduce lines name it
    out: str = "docs"

    @property
    def names(self) -> list[str]:
        return [a.name for a in self.arms]

    def best(self, d: DayScores) -> str:
        return min(self.names, key=d.mean)

    def sums(self) -> dict[str, float]:
        return {a: self.measure(a, "sum") for a in self.names}

    def _pick(self, pick: str | dict[str, str], d: DayScores) -> str:
        if pick == ORACLE:
            return self.best(d)
        return pick if isinstance(pick, str) else pick[d.day.key]

    def measure(self, pick: str | dict[str, str], kind: str = "sum", days: Sequence[DayScores] | None = None) -> float:
        """A choice's total: ``sum`` of its mean scores, or the ``mean`` over days of its score over the day's best.

        ``pick`` is an arm (every day), :data:`ORACLE`, or ``{day: arm}``; ``days`` a subset of the
        report's days (default: all).  The sum weighs days by their scores (a long day decides it);
        the mean weighs every day alike.
        """
        days = self.days if days is None else days
        values = [d.mean(self._pick(pick, d)) / (d.mean(self.best(d)) if kind == "mean" else 1.0) for d in days]
        return math.fsum(values) if kind == "sum" else statistics.fmean(values)

    def single_best(self, kind: str = "sum") -> str:
        return min(self.names, key=lambda a: self.measure(a, kind))

    def oracle(self) -> float:
        return self.measure(ORACLE, "sum")

    def chosen_sum(self, selector: str) -> float:
        return self.measure(self.choices[selector], "sum")

    def vs_single_best(self, pick: str | dict[str, str], kind: str = "sum") -> float:
        """How far the choice is from always running the single best arm of ``kind``, in percent."""
        sbs = self.measure(self.single_best(kind), kind)
        return 100.0 * (self.measure(pick, kind) - sbs) / sbs

    def captured(self, selector: str, kind: str = "sum") -> float | None:
        """The share of the oracle's gain over the single best that the selector captures."""
        sbs = self.measure(self.single_best(kind), kind)
        room = sbs - self.measure(ORACLE, kind)
        return (sbs - self.measure(self.choices[selector], kind)) / room if room > 0 else None

    def significant(self, d: DayScores) -> bool | None:
        """The best arm better than the second best by Welch's test; ``None`` with fewer than two runs."""
        ranked = sorted(self.names, key=d.mean)
        a, b = d.scores[ranked[0]], d.scores[ranked[1]]
        if len(a) < 2 or len(b) < 2:
            return None
        if statistics.pvariance(a) == 0.0 and statistics.pvariance(b) == 0.0:
            return statistics.fmean(a) != statistics.fmean(b)  # deterministic runs: any difference is real
        from scipy.stats import ttest_ind

        with warnings.catch_warnings():  # scipy's precision warning on nearly equal runs is not the user's
            warnings.simplefilter("ignore", RuntimeWarning)
            p = float(ttest_ind(a, b, equal_var=False).pvalue)
        return bool(math.isfinite(p) and p < ALPHA)

    def accuracy(self, selector: str, only_significant: bool = False) -> tuple[int, int]:
        """``(right, of)`` days; only the significant ones if asked (``(0, 0)`` when none is known)."""
        days = [d for d in self.days if not only_significant or self.significant(d)]
        right = sum(self.choices[selector][d.day.key] == self.best(d) for d in days)
        return right, len(days)

    def losses(self, selector: str) -> list[tuple[DayScores, float]]:
        """Each day the selector chose worse than the day's best arm, with the cost, largest first."""
        out = []
        for d in self.days:
            loss = d.mean(self.choices[selector][d.day.key]) - d.mean(self.best(d))
            if loss > 0:
                out.append((d, loss))
        return sorted(out, key=lambda x: -x[1])

    def wins(self, by: str) -> dict[str, dict[str, int]]:
        """Days each arm is best, per group of days: ``by`` is ``size``, ``dynamism`` or ``layout``."""
        out: dict[str, Counter[str]] = {}
        for label in _GROUPS[by]:
            out[label] = Counter()
        for d in self.days:
            out[_group(d.day, by)][self.best(d)] += 1
        return {g: dict(c) for g, c in out.items()}


_SIZES = ("< 100", "100-149", "150-249", "250-499", ">= 500")
_DYNAMISM = ("< 0.35", "0.35-0.55", "0.55-0.75", ">= 0.75")
_LAYOUTS = ("c (Christofides)", "f (Fisher)", "tai (Taillard)", "gen uniform", "gen clustered", "gen mixed")
_GROUPS = {"size": _SIZES, "dynamism": _DYNAMISM, "layout": _LAYOUTS}


def dynamism(day: CorpusDay) -> float:
    """The share of the day's requests revealed during the day (hindsight: for the report, never for choosing)."""
    inst = load_day(day.key)
    a = inst.available[1:]
    return float(((a > 0) & (a <= day.cutoff * inst.day_length)).mean())


def _group(day: CorpusDay, by: str) -> str:
    if by == "size":
        n = load_day(day.key).n_requests
        return _SIZES[(n >= 100) + (n >= 150) + (n >= 250) + (n >= 500)]
    if by == "dynamism":
        x = dynamism(day)
        return _DYNAMISM[(x >= 0.35) + (x >= 0.55) + (x >= 0.75)]
    if day.family == "generated":
        return f"gen {day.layout}"
    return {"c": _LAYOUTS[0], "f": _LAYOUTS[1]}.get(day.source[0], _LAYOUTS[2])


@dataclass
class Training:
    """What a selector learns from: the days with every arm's scores, their morning features and sources."""

    scores: list[DayScores]
    features: dict[str, dict[str, float]]
    means: dict[str, dict[str, float]]
    groups: dict[str, str]


def training(
    store: str | Path,
    arms: Sequence[Arm],
    *,
    budget: int | None = None,
    days: Sequence[CorpusDay] | None = None,
    n_refs: int = 50,
    min_sources: int = 3,
    runs: int | None = None,
) -> Training:
    """The stored days of ``store`` (or ``days``) on which every arm has runs, with their features.

    ``runs`` takes the first that many seeds of each arm and day (``None``: every stored seed), so a
    figure made on fewer runs than the store has grown to can be made again.

    Raises
    ------
    HyperdvrpError
        When they come from fewer than ``min_sources`` sources.
    """
    days = store_days(store) if days is None else list(days)
    scores = portfolio_scores(store, days, arms, budget=budget, runs=runs)
    names = [a.name for a in arms]
    sources = {d.day.source for d in scores}
    if len(sources) < min_sources:
        raise HyperdvrpError(
            f"{store}: {len(scores)} days of {len(sources)} sources have runs of every arm "
            f"({', '.join(names)}) at this budget; at least {min_sources} sources are needed"
        )
    features = {d.day.key: morning_features(load_day(d.day.key), d.day.cutoff, n_refs=n_refs) for d in scores}
    means = {d.day.key: {a: d.mean(a) for a in names} for d in scores}
    groups = {d.day.key: d.day.source for d in scores}
    return Training(scores, features, means, groups)


def _reference(names: Sequence[str], reference: str | None) -> str:
    """The arm ratios are taken to: ``reference``, or the first arm."""
    reference = reference or names[0]
    if reference not in names:
        raise HyperdvrpError(f"the reference arm {reference!r} is not in the portfolio ({', '.join(names)})")
    return reference


def build(
    store: str | Path,
    arms: Sequence[Arm],
    *,
    budget: int | None = None,
    reference: str | None = None,
    days: Sequence[CorpusDay] | None = None,
    candidates: Sequence[str] = CANDIDATES,
    n_refs: int = 50,
    arms_file: str | None = ARMS_FILE,
    out: str = "docs",
) -> PortfolioReport:
    """Scores, features and held-out choices of ``arms`` on the days of ``store`` (or ``days``).

    ``arms_file`` and ``out`` are how the page's Reproduce lines name the arms file and the output folder.

    Raises
    ------
    HyperdvrpError
        When fewer than three sources have runs of every arm, or ``reference`` is not an arm.
    """
    names = [a.name for a in arms]
    reference = _reference(names, reference)
    t = training(store, arms, budget=budget, days=days, n_refs=n_refs)
    choices = grouped_choices(
        t.features,
        t.means,
        t.groups,
        names,
        reference,
        candidates,
        [
            RatioSelector(),
            ForestSelector(),
            ForestSelector(weighted=True),
            PairwiseSelector(),
            PairwiseSelector(weighted=True),
        ],
    )
    choices[HELD_OUT_SINGLE_BEST] = _held_out_single_best(t.means, t.groups, names)
    return PortfolioReport(
        tuple(arms), reference, t.scores, t.features, choices, budget, str(store), list(candidates), arms_file, out
    )


def fit_choice(
    store: str | Path,
    arms: Sequence[Arm],
    *,
    budget: int | None = None,
    reference: str | None = None,
    candidates: Sequence[str] = CANDIDATES,
    selector: str = "forest",
) -> tuple[RatioSelector | ForestSelector | PairwiseSelector, Training]:
    """A selector fitted on every stored day, for choosing the arm of a new day.

    ``selector`` is ``"forest"`` (the random forest, every day weighing alike: the best selector on
    held-out days in ``docs/portfolio.md``, where weighting days by score lets the few city-sized
    days decide the fit), ``"ols"`` (per arm, step-AIC OLS: the paper's model generalised) or
    ``"pairwise"`` (SATzilla 2012's cost-sensitive pairwise forests).
    """
    if selector not in SELECTORS:
        raise HyperdvrpError(f"the selector must be one of {', '.join(SELECTORS)}, got {selector!r}")
    names = [a.name for a in arms]
    reference = _reference(names, reference)
    t = training(store, arms, budget=budget, min_sources=0)
    if len(t.scores) < 3:
        raise HyperdvrpError(f"{store}: {len(t.scores)} days have runs of every arm; the choice needs at least 3")
    keys = list(t.means)
    X = np.array([[float(t.features[k][c]) for c in candidates] for k in keys])
    Y = np.array([[t.means[k][a] / t.means[k][reference] for a in names] for k in keys])
    return SELECTORS[selector]().fit(X, Y, names, list(candidates)), t


def _held_out_single_best(means: dict[str, dict[str, float]], groups: dict[str, str], names: list[str]) -> dict:
    out = {}
    for source in set(groups.values()):
        train = [d for d in means if groups[d] != source]
        arm = min(names, key=lambda a: math.fsum(means[d][a] for d in train))
        out.update({d: arm for d in means if groups[d] == source})
    return out


# --------------------------------------------------------------------------- rendering

FIGURES = {by: f"portfolio_wins_{by}.png" for by in _GROUPS}


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.0f}%"


def hgs_resource(arm: Arm) -> str:
    """What an hgs arm's days got: a fixed count of iterations per slice, or the count matched to a wall time."""
    p = arm.full_params()
    if p.get("per_sqrt"):
        return (
            f"round({p['per_sqrt']:g} sqrt(revealed requests)) HGS iterations per slice, at most "
            f"{p['iterations']}: 2MPSO's wall time per day"
        )
    return f"{p['iterations']} HGS iterations per slice"


def _arm_rows(r: PortfolioReport) -> list[dict]:
    sums = r.sums()
    best = Counter(r.best(d) for d in r.days)
    rows = []
    for arm in r.arms:
        cfg = arm.config(budget=r.budget)
        budget = f"{cfg.budget:,} {arm.resource}" if arm.algorithm != "greedy" else "none (constructive)"
        if arm.algorithm == "hgs":
            budget = hgs_resource(arm)
        rows.append(
            {
                "arm": arm.name,
                "what": arm.describe(),
                "budget": budget,
                "settings": f"{cfg.slices} slices, advance {cfg.advance:g}, {cfg.dispatch} dispatch",
                "wall": statistics.fmean(d.wall_time[arm.name] for d in r.days),
                "sum": sums[arm.name],
                "vs": r.vs_single_best(arm.name),
                "mean": 100.0 * (r.measure(arm.name, "mean") - 1.0),
                "rel": r.vs_single_best(arm.name, "mean"),
                "best": best.get(arm.name, 0),
            }
        )
    return rows


ARM_COLUMNS = (
    Column("arm", "arm"),
    Column("what", "algorithm (settings and parameters given)"),
    Column("budget", "resource per day"),
    Column("settings", "simulation"),
    Column("wall", "mean wall time per day [s]", ".2f", "r"),
    Column("sum", "sum of mean scores", ",.1f", "r"),
    Column("vs", "sum vs single best [%]", "+.2f", "r"),
    Column("mean", "mean over days above the day's best [%]", ".2f", "r"),
    Column("rel", "mean vs single best [%]", "+.2f", "r"),
    Column("best", "days best", "d", "r"),
)

SELECTOR_COLUMNS = (
    Column("selector", "choice"),
    Column("sum", "sum of mean scores", ",.1f", "r"),
    Column("vs", "sum vs single best [%]", "+.2f", "r"),
    Column("captured", "oracle's gain captured (sum)"),
    Column("mean", "mean over days above the day's best [%]", ".2f", "r"),
    Column("rel", "mean vs single best [%]", "+.2f", "r"),
    Column("captured_mean", "oracle's gain captured (mean)"),
    Column("accuracy", "accuracy"),
    Column("accuracy_sig", "accuracy on significant cases"),
)


def _selector_rows(r: PortfolioReport) -> list[dict]:
    def row(label: str, pick: str | dict[str, str], captured: tuple[str, str], accuracy: tuple[str, str]) -> dict:
        return {
            "selector": label,
            "sum": r.measure(pick),
            "vs": r.vs_single_best(pick),
            "captured": captured[0],
            "mean": 100.0 * (r.measure(pick, "mean") - 1.0),
            "rel": r.vs_single_best(pick, "mean"),
            "captured_mean": captured[1],
            "accuracy": accuracy[0],
            "accuracy_sig": accuracy[1],
        }

    sbs, sbs_mean = r.single_best(), r.single_best("mean")
    if sbs == sbs_mean:
        rows = [row(f"single best arm in hindsight ({sbs})", sbs, ("0%", "0%"), ("", ""))]
    else:
        rows = [
            row(f"single best arm by the sum, in hindsight ({sbs})", sbs, ("0%", "-"), ("", "")),
            row(f"single best arm by the mean, in hindsight ({sbs_mean})", sbs_mean, ("-", "0%"), ("", "")),
        ]
    for name in r.choices:
        right, n = r.accuracy(name)
        sright, sn = r.accuracy(name, only_significant=True)
        rows.append(
            row(
                name,
                r.choices[name],
                (_pct(r.captured(name)), _pct(r.captured(name, "mean"))),
                (
                    f"{right / n:.0%} ({right} of {n})" if n else "n/a",
                    f"{sright / sn:.0%} ({sright} of {sn})" if sn else "n/a (needs 2 runs of the two best arms)",
                ),
            )
        )
    rows.append(row("oracle (every day's best arm)", ORACLE, ("100%", "100%"), ("100%", "")))
    return rows


def _by_size_groups(r: PortfolioReport) -> dict[str, list[DayScores]]:
    """The report's days by size band, in band order, the empty bands left out."""
    groups: dict[str, list[DayScores]] = {label: [] for label in _SIZES}
    for d in r.days:
        groups[_group(d.day, "size")].append(d)
    return {label: days for label, days in groups.items() if days}


def _by_size(r: PortfolioReport) -> list[str]:
    """Each choice's sum against the single best arm's on the days of each size: where the gain is made."""
    sbs = r.single_best()
    groups = _by_size_groups(r)
    base = {label: r.measure(sbs, days=days) for label, days in groups.items()}
    picks: dict[str, str | dict[str, str]] = {**r.choices, "oracle (every day's best arm)": ORACLE}
    rows = [
        {"choice": name}
        | {label: 100.0 * (r.measure(pick, days=days) - base[label]) / base[label] for label, days in groups.items()}
        for name, pick in picks.items()
    ]
    total = math.fsum(base.values())
    cols = (
        Column("choice", "choice"),
        *(
            Column(
                label, f"{label} ({len(groups[label])} days, {100 * base[label] / total:.0f}% of the sum)", "+.2f", "r"
            )
            for label in base
        ),
    )
    return [
        f"By size: each choice's sum of mean scores on the held-out days of a size against the single best "
        f"arm's ({sbs}) on them [%]; each heading says what share of the single best's sum those days make:",
        "",
        render_table(rows, cols, "md"),
        "",
    ]


LOSS_COLUMNS = (
    Column("day", "held-out day"),
    Column("requests", "requests", "d", "r"),
    Column("chosen", "chosen"),
    Column("best", "day's best"),
    Column("loss", "loss (chosen - best)", ",.1f", "r"),
    Column("share", "of the oracle's gain over the single best [%]", ".1f", "r"),
)


def _losses(r: PortfolioReport, k: int = 5) -> list[str]:
    """The days that cost the model nearest the goal (by the sum) the most: how much a few days weigh."""
    captured = {n: r.captured(n) for n in r.choices if n != HELD_OUT_SINGLE_BEST}
    ranked = {n: c for n, c in captured.items() if c is not None}
    if not ranked:
        return []
    name = max(ranked, key=ranked.__getitem__)
    losses = r.losses(name)
    if not losses:
        return []
    room = r.measure(r.single_best()) - r.oracle()
    rows = [
        {
            "day": d.day.key,
            "requests": load_day(d.day.key).n_requests,
            "chosen": r.choices[name][d.day.key],
            "best": r.best(d),
            "loss": loss,
            "share": 100.0 * loss / room,
        }
        for d, loss in losses[:k]
    ]
    d0, first = losses[0]
    top = math.fsum(loss for _, loss in losses[:k])
    total = math.fsum(loss for _, loss in losses)
    return [
        f"Where {name} loses most (the {len(rows)} largest of its {len(losses)} wrong choices; "
        "its loss against each day's best arm, and that loss as a share of the oracle's gain over the "
        "single best by the sum):",
        "",
        render_table(rows, LOSS_COLUMNS, "md"),
        "",
        ("This day carries" if len(rows) == 1 else f"These {len(rows)} days carry")
        + f" {100.0 * top / total:.0f}% of its loss against the oracle. The right arm on "
        f"`{d0.day.key}` alone would move its share of the oracle's gain from {_pct(ranked[name])} to "
        f"{_pct(ranked[name] + first / room)}.",
        "",
    ]


def _wins_table(r: PortfolioReport, by: str) -> str:
    wins = r.wins(by)
    cols = (Column("group", by), *(Column(a, a, "d", "r") for a in r.names), Column("days", "days", "d", "r"))
    rows = [{"group": g, **{a: w.get(a, 0) for a in r.names}, "days": sum(w.values())} for g, w in wins.items() if w]
    return render_table(rows, cols, "md")


def _wall_table(r: PortfolioReport) -> str:
    cols = (Column("group", "size"), *(Column(a, a, ".2f", "r") for a in r.names), Column("days", "days", "d", "r"))
    rows = [
        {"group": label, **{a: statistics.fmean(d.wall_time[a] for d in days) for a in r.names}, "days": len(days)}
        for label, days in _by_size_groups(r).items()
    ]
    return render_table(rows, cols, "md")


def _wall_note(r: PortfolioReport) -> list[str]:
    """Where an hgs arm matched to 2MPSO's wall time was measured at the same load."""
    if not any(a.algorithm == "hgs" and a.full_params().get("per_sqrt") for a in r.arms):
        return []
    return [
        "The stored wall times come from runs made at different times on a shared machine (the hgs arm's after "
        "the others', on a differently loaded machine), so they compare only roughly; HGS's and 2MPSO's wall "
        "times measured one after the other on the same days are in [hgs_wall_time.md](hgs_wall_time.md) "
        "(`benchmarks/hgs_wall_time.py`), which calibrated per_sqrt.",
        "",
    ]


def _runs_per_day(r: PortfolioReport) -> str:
    """How many runs each arm has of a day: one count for all arms, or one per set of arms that share it."""
    arms_by_count: dict[str, list[str]] = {}
    for arm in r.arms:
        counts = Counter(len(d.scores[arm.name]) for d in r.days)
        arms_by_count.setdefault(", ".join(f"{k} ({v} days)" for k, v in sorted(counts.items())), []).append(arm.name)
    if len(arms_by_count) == 1:
        return f"runs per day and arm: {next(iter(arms_by_count))}"
    return "runs per day: " + "; ".join(f"{c} of {', '.join(names)}" for c, names in arms_by_count.items())


def render(r: PortfolioReport, figures: Sequence[str] = (), extra: Sequence[str] = ()) -> str:
    """``portfolio.md``: the arms, the choices, where each arm wins, and what the numbers mean.

    ``extra`` are lines put after the per-day choice (the choice during the day's section).
    """
    room = {kind: -r.vs_single_best(ORACLE, kind) for kind in ("sum", "mean")}
    families = Counter(d.day.family for d in r.days)
    lines = [
        "# A portfolio of arms and the choice among them",
        "",
        "Written by `hyperdvrp experiment portfolio` from the results store.",
        "",
        f"- Days: {len(r.days)} ({families.get('benchmark', 0)} benchmarks, {families.get('variant', 0)} variants, "
        f"{families.get('generated', 0)} generated) of {len({d.day.source for d in r.days})} sources; "
        f"{_runs_per_day(r)}.",
        f"- Budget: the PSOs at {r.arms[0].config(budget=r.budget).budget:,} fitness evaluations per day "
        "(the paper's 10^6 is `experiment run` without --budget); hgs in iterations per slice (its "
        "resource below), its mean wall time per day beside the PSOs' (the machine was shared, so wall times "
        "are loaded, and runs made at different times saw different loads).",
        "- Score of a run: its total distance plus, for each request it rejected, twice that request's distance "
        "from the depot; a day's score under an arm is the mean over its runs.",
        f"- Choice: per arm, backward step-AIC OLS of its score over {r.reference}'s (the paper's model, N arms), "
        "the smallest prediction wins; beside it scikit-learn's random forest on the same ratios, and SATzilla "
        "2012's pairwise random forest classifiers (one per pair of arms, each day weighing by what the worse arm "
        "of the pair costs on it; the most votes win); all from the "
        f"morning's features only ({', '.join(r.candidates)}), on the same folds: every day of one source "
        "(a benchmark and its variants, or one generator layout) held out at a time.",
        "",
        "## The arms",
        "",
        render_table(_arm_rows(r), ARM_COLUMNS, "md"),
        "",
        "Mean wall time per day [s] by size (the resources each arm took; HGS's are not evaluations):",
        "",
        _wall_table(r),
        "",
        *_wall_note(r),
        "## The choice, on held-out days",
        "",
        render_table(_selector_rows(r), SELECTOR_COLUMNS, "md"),
        "",
        *_verdict(r, room),
        "",
        *_by_size(r),
        *_losses(r),
        *extra,
    ]
    lines += ["## Where each arm wins", ""]
    for by in _GROUPS:
        lines += [
            f"By {by}"
            + (" (share of requests revealed during the day)" if by == "dynamism" else "")
            + " (days on which the arm has the lowest mean score):",
            "",
            _wins_table(r, by),
            "",
        ]
        if FIGURES[by] in figures:
            lines += [f"![days won by each arm, by {by}]({FIGURES[by]})", ""]
    lines += _closing(r, room)
    lines += _reproduce(r)
    return "\n".join(lines) + "\n"


def _reproduce(r: PortfolioReport) -> list[str]:
    budget = "" if r.budget is None else f" --budget {r.budget}"
    most = {a.name: max((len(d.scores[a.name]) for d in r.days), default=1) for a in r.arms}
    counts = set(most.values())
    if len(counts) > 1:  # 'experiment run --runs' takes a count per arm of a portfolio
        runs = " --runs " + ",".join(f"{name}={n}" for name, n in most.items())
    else:
        runs = "" if counts == {1} else f" --runs {counts.pop()}"
    arms = f" --arms {r.arms_file}" if r.arms_file else ""
    keys = [d.day.key for d in r.days]
    name = corpus_of(keys)
    days = f"--corpus {name}" if name else f"--instances {','.join(keys)}"
    return [
        "## Reproduce",
        "",
        "```",
        f"hyperdvrp experiment run{arms} {days}{budget}{runs} --store STORE",
        f"hyperdvrp experiment import {r.out}/{RUNS} --store STORE  # or instead: this page's runs",
        f"hyperdvrp experiment portfolio{arms}{budget} --store STORE --out {r.out}",
        f"hyperdvrp hh loo{arms}{budget or ' --budget 1000000'} --store STORE",
        f"hyperdvrp hh solve DAY{arms}{budget or ' --budget 1000000'} --store STORE",
        "```",
        "",
        f"`{RUNS}` beside this page holds the runs it is made from, every value but their routes "
        "(`experiment export`): imported, they make the same page without a run, and 'experiment run' adds "
        "only the runs they lack. Without --budget the PSOs run at the paper's 10^6 evaluations. An arms file "
        "names one table per arm: "
        '`[arms.NAME]` with `algorithm = "..."`, any simulation setting (budget, slices, cutoff, advance, '
        "dispatch) and any parameter of the algorithm (`hyperdvrp algorithms`); on the command line "
        "`--arm NAME=ALGORITHM:KEY=VALUE,...`. A corpus day is stored under a key it is rebuilt from: a "
        "benchmark's name, `day:variant:BENCHMARK:seed=K:cutoff=X:capacity=S` (the benchmark's locations, "
        "availability times drawn anew with seed K, cut-off X, capacity times S) or "
        "`day:gen:LAYOUT:n=N:seed=K:dynamism=D:capacity=C`, with `:depot=DEPOT:demands=DEMANDS` where they are "
        "not the defaults (`hyperdvrp.core.generate_day`).",
        "",
    ]


_KINDS = {"sum": "the sum of scores", "mean": "the mean over days of the score over the day's best"}


def goal_met(r: PortfolioReport, kind: str) -> list[str]:
    """The selectors 1% or more below the single best arm that capture at least half of the oracle's gain."""
    return [
        name
        for name in r.choices
        if r.vs_single_best(r.choices[name], kind) <= -1.0 and (r.captured(name, kind) or 0.0) >= 0.5
    ]


def _verdict(r: PortfolioReport, room: dict[str, float]) -> list[str]:
    out = []
    for kind, what in _KINDS.items():
        met = goal_met(r, kind)
        out.append(
            f"- By {what}: the oracle is {room[kind]:.2f}% below the single best arm ({r.single_best(kind)})"
            + ("" if room[kind] >= 1.0 else ", less than 1%: almost no room for a choice")
            + "; the goal (1% or more below the single best, capturing at least half of the oracle's gain) is "
            + (f"met by {', '.join(met)}." if met else "met by no selector.")
        )
    return out


def _closing(r: PortfolioReport, room: dict[str, float]) -> list[str]:
    out = ["## What it means", ""]
    if max(room.values()) < 1.0:
        out.append(
            f"The oracle is within 1% of always running {r.single_best()}. Room would come from arms "
            "that win on different days by more than their noise: arms at a budget where their search, not its "
            "length, decides (10^6 rather than this run's budget), and days where the constraints differ more "
            "(tight day lengths, where early dispatch pays, against loose ones)."
        )
    else:
        by_source: dict[str, list[float]] = {}
        for d in r.days:
            by_source.setdefault(d.day.source, []).append(d.mean(r.reference))
        scale = {src: statistics.fmean(v) for src, v in by_source.items()}
        heavy, light = max(scale, key=scale.__getitem__), min(scale, key=scale.__getitem__)
        out.append(
            "The arms are complementary on this corpus: the day's best arm is better than the single best "
            "arm by the margins above. What a selector captures of it is in the table. A sum of scores is "
            f"decided by the days with long routes (a day of {heavy} scores {scale[heavy] / scale[light]:.0f} "
            f"times one of {light} on average), a mean over days weighs every day alike: the ratio models fit "
            "the second, the forest weighted by score the first. An accuracy close to the share of days the "
            "single best wins means the morning's features barely tell the arms apart."
        )
    selectors = [n for n in r.choices if n != HELD_OUT_SINGLE_BEST]
    if len(selectors) > 1:
        out += [
            "",
            f"The {len(selectors)} selectors are compared on the same folds, so the best of them, picked after "
            "seeing this table, is an optimistic estimate of a selector chosen beforehand.",
        ]
    noise = _noise(r)
    if noise is not None:
        spread, n = noise
        out += [
            "",
            f"Part of the oracle's margin is run-to-run noise, which no choice can capture: on the {n} days with "
            f"two runs of {r.reference}, its first two runs differ by {spread:.1f}% (median of |a - b| / mean); a "
            "day's best arm on the runs made is partly the luckiest one.",
        ]
        held = _oracle_noise(r)
        if held is not None:
            n, multi, single, same, cross, k, most = held
            runs = "one run" if k == 1 else f"the mean of {k} runs"
            more = most > 2 * k
            out += [
                "",
                f"How much, on the {n} days with {2 * k} runs{' or more' if more else ''} of each of "
                f"{', '.join(multi)}: against the single best of them on these days ({single}), the oracle that "
                f"picks and scores each day's arm by the mean of its {'first ' if more else ''}{2 * k} runs is "
                f"{_below(same)}; picking by {runs} and scoring on the other "
                f"{'one' if k == 1 else k} (both ways, averaged) is {_below(cross)}. The difference, "
                f"{same - cross:.2f} points, is noise even a perfect choice from {runs} cannot capture; the room a "
                "selector has (each day's best arm in expectation) lies between the two figures.",
                *_room_lines(r),
            ]
    else:
        out += [
            "",
            "Each day's best arm is taken from one run per arm, so part of the oracle's margin is run-to-run "
            "noise that no choice can capture; runs of a second seed would measure it.",
        ]
    return out + [""]


def _below(pct: float) -> str:
    """A gain in percent as the page says it: below the baseline, or above it when it is a loss."""
    return f"{pct:.2f}% below" if pct >= 0 else f"{-pct:.2f}% above"


class OracleNoise(NamedTuple):
    """What :func:`_oracle_noise` measures."""

    days: int
    arms: list[str]
    single: str  # the single best of ``arms`` on these days
    same: float  # the oracle's gain [%], each day's arm picked and scored on the mean of its first 2k runs
    cross: float  # picked on the mean of one half of them, scored on the other (both ways, averaged)
    k: int
    most: int  # the most runs an arm has on one of these days (more than 2k: the rest are left out)


def _oracle_noise(r: PortfolioReport) -> OracleNoise | None:
    """The oracle's gain over the single best arm, picked on the runs it is scored on, and picked on other runs.

    Over the arms with two runs on some day (an arm run once everywhere is left out) and the days on which
    each of them has at least ``2k`` runs, ``k`` as large as every such day allows; ``None`` without such days.
    """
    arms = [a for a in r.names if any(len(d.scores[a]) >= 2 for d in r.days)]
    days = [d for d in r.days if all(len(d.scores[a]) >= 2 for a in arms)]
    if len(arms) < 2 or not days:
        return None
    k = min(len(d.scores[a]) for d in days for a in arms) // 2

    def mean(d: DayScores, a: str, half: int | None = None) -> float:
        runs = d.scores[a][: 2 * k] if half is None else d.scores[a][half * k : (half + 1) * k]
        return statistics.fmean(runs)

    def best(d: DayScores, half: int) -> str:
        return min(arms, key=lambda a: mean(d, a, half))

    single = min(arms, key=lambda a: math.fsum(mean(d, a) for d in days))
    base = math.fsum(mean(d, single) for d in days)
    same = math.fsum(min(mean(d, a) for a in arms) for d in days)
    crossed = []
    for half in (0, 1):
        picks = [best(d, half) for d in days]
        crossed.append(math.fsum(mean(d, a, 1 - half) for d, a in zip(days, picks, strict=True)))
    cross = statistics.fmean(crossed)
    most = max(len(d.scores[a]) for d in days for a in arms)
    return OracleNoise(len(days), arms, single, 100.0 * (base - same) / base, 100.0 * (base - cross) / base, k, most)


class RoomByRuns(NamedTuple):
    """What :func:`_room_by_runs` measures: the oracle's gain [%] by the number of runs it picks on."""

    days: int
    arms: list[str]
    single: str  # the single best of ``arms`` on these days, by the mean of their first ``runs`` runs
    runs: int
    same: list[float]  # j = 1..runs: each day's arm picked and scored on the mean of j of the runs
    cross: list[float]  # j = 1..runs-1: picked on the mean of j runs, scored on the mean of the others


def _room_by_runs(r: PortfolioReport, least: int = 3) -> RoomByRuns | None:
    """How the oracle's gain over the single best arm moves with the runs it knows, from both sides.

    Picked and scored on the same ``j`` runs, the gain overstates the room a choice has (each day's
    best arm in expectation): it is partly the luckiest arm.  Picked on ``j`` runs and scored on the
    others, it understates it: the pick is partly wrong.  Both are averaged over every ``j`` of the
    ``runs`` runs, on the days where each arm run more than once has at least ``least`` runs, ``runs``
    as many as every such day has; ``None`` without such days.
    """
    arms = [a for a in r.names if any(len(d.scores[a]) >= 2 for d in r.days)]
    days = [d for d in r.days if all(len(d.scores[a]) >= least for a in arms)]
    if len(arms) < 2 or not days:
        return None
    runs = min(len(d.scores[a]) for d in days for a in arms)
    mean = {(id(d), a): statistics.fmean(d.scores[a][:runs]) for d in days for a in arms}
    single = min(arms, key=lambda a: math.fsum(mean[id(d), a] for d in days))
    base = math.fsum(mean[id(d), single] for d in days)
    same, cross = [], []
    for j in range(1, runs + 1):
        subsets = list(itertools.combinations(range(runs), j))
        picked, scored = [], []
        for subset in subsets:
            rest = [i for i in range(runs) if i not in subset]
            on, off = 0.0, 0.0
            for d in days:
                by = {a: statistics.fmean(d.scores[a][i] for i in subset) for a in arms}
                pick = min(arms, key=by.__getitem__)
                on += by[pick]
                off += statistics.fmean(d.scores[pick][i] for i in rest) if rest else 0.0
            picked.append(on)
            scored.append(off)
        same.append(100.0 * (base - statistics.fmean(picked)) / base)
        if j < runs:
            cross.append(100.0 * (base - statistics.fmean(scored)) / base)
    return RoomByRuns(len(days), arms, single, runs, same, cross)


def _room_lines(r: PortfolioReport) -> list[str]:
    """The table of :func:`_room_by_runs`, and what the best selector captures of the room it brackets."""
    room = _room_by_runs(r)
    if room is None:
        return []
    rows = [
        f"| {j} | {room.same[j - 1]:.2f} | " + (f"{room.cross[j - 1]:.2f} |" if j < room.runs else "- |")
        for j in range(1, room.runs + 1)
    ]
    low, high = room.cross[-1], room.same[-1]
    out = [
        "",
        f"How the oracle's margin moves with the runs it knows, on the {room.days} days with {room.runs} runs "
        f"of each of {', '.join(room.arms)}: each day's arm picked on the mean of j of the {room.runs} runs "
        f"(every such j runs, averaged), against the single best of them on these days ({room.single}, by "
        f"the mean of its {room.runs} runs) [% below]:",
        "",
        "| runs picked on (j) | scored on the same runs | scored on the other runs |",
        "|---:|---:|---:|",
        *rows,
        "",
        "The first column overstates the room (the luckiest arm of a day is partly taken for its best), "
        "the second understates it (a pick from j runs is partly wrong). Each day's best arm in expectation "
        f"lies between the last figures, {low:.2f}% and {high:.2f}%.",
    ]
    expected = None
    if room.runs >= 3:
        over = _in_inverse_runs(room.runs - 1, room.same[-2], room.runs, room.same[-1])
        under = _in_inverse_runs(room.runs - 2, room.cross[-2], room.runs - 1, room.cross[-1])
        expected = (over + under) / 2
        out[-1] += (
            f" Extrapolated to infinitely many runs as G + c / j (a mean of j runs has 1/j of a run's variance) "
            f"from each column's last two figures, the first points to {over:.2f}%, the second to {under:.2f}%."
        )
    selectors = [n for n in r.choices if n != HELD_OUT_SINGLE_BEST]
    if selectors and high > 0 and room.days == len(r.days) and len(room.arms) == len(r.names):
        best = min(selectors, key=lambda n: r.vs_single_best(r.choices[n], "sum"))
        gain = -r.vs_single_best(r.choices[best], "sum")

        def share(x: float) -> str:
            return f"{x / high:.0%}" + (f" to {x / low:.0%}" if low > 0 else " or more")

        said = f" of that room; the goal's 1% is {share(1.0)} of it"
        if expected is not None and expected > 0:
            said = (
                f" of that room, {gain / expected:.0%} of the extrapolated {expected:.2f}%; the goal's 1% is "
                f"{share(1.0)} of it, {1.0 / expected:.0%} of the extrapolated"
            )
        out[-1] += (
            f" The best selector by the sum ({best}, {gain:.2f}% below the single best) captures {share(gain)}{said}."
        )
    return out


def _in_inverse_runs(j1: int, v1: float, j2: int, v2: float) -> float:
    """``G`` of ``v = G + c / j`` through ``(j1, v1)`` and ``(j2, v2)``: where the figures head as ``j`` grows."""
    return (j2 * v2 - j1 * v1) / (j2 - j1)


def _noise(r: PortfolioReport) -> tuple[float, int] | None:
    """The median relative difference between two runs of the reference arm, and on how many days."""
    pairs = [d.scores[r.reference][:2] for d in r.days if len(d.scores[r.reference]) >= 2]
    if not pairs:
        return None
    return statistics.median(200.0 * abs(a - b) / (a + b) for a, b in pairs), len(pairs)


def write(
    r: PortfolioReport,
    out: str | Path,
    extra: Sequence[str] = (),
    extra_figures: Mapping[str, Callable[[Path], None]] | None = None,
) -> list[Path]:
    """Write ``portfolio.md`` and its figures (one per grouping) into ``out``; the paths written.

    ``extra`` goes into the text (:func:`render`); ``extra_figures`` are
    ``{file name: draw(path)}`` of the figures it shows.
    """
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        written = []
        for by, name in FIGURES.items():
            plot_wins(r.wins(by), r.names, by, out / name)
            written.append(out / name)
        for name, draw in (extra_figures or {}).items():
            draw(out / name)
            written.append(out / name)
        (out / "portfolio.md").write_text(render(r, list(FIGURES.values()), extra), encoding="utf-8")
    except OSError as exc:
        raise HyperdvrpError(f"cannot write into {out}: {exc.strerror or exc}") from None
    export_runs(r.store, out / RUNS, portfolio_cells([d.day for d in r.days], r.arms, r.budget))
    return [*written, out / "portfolio.md", out / RUNS]
