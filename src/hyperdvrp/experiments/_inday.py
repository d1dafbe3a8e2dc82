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

import math
import statistics
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..algorithms._registry import make_algorithm
from ..algorithms._switching import Switching
from ..core._simulation import SimulationConfig, simulate
from ..core._validate import check_schedule
from ..selection._choice import ForestSelector, grouped_choices
from ..selection._inday import SliceChoice
from ._arms import Arm
from ._corpus import CorpusDay, load_day
from ._portfolio import DayScores, _penalty
from ._portfolio_report import ARMS_FILE, CANDIDATES, PortfolioReport, Training, training
from ._report import Column, render_table
from ._runner import ExperimentError, _now, run_record
from ._store import ResultsStore, RunRecord, config_hash

__all__ = [
    "ALGORITHM",
    "InDay",
    "InDayComparison",
    "compare_in_day",
    "figure_values",
    "held_out_days",
    "in_day_scores",
    "run_in_day",
    "section",
]

#: the algorithm name of an in-day run in the store
ALGORITHM = "switch"
#: the name of the decision-point model (a weighted forest on the branching labels of ._branching)
LATER_NAME = "random forest on branching labels"
#: its variables: the morning's of the rest of the day, the time left and the committed share
LATER_CANDIDATES: tuple[str, ...] = (*CANDIDATES, "time_left", "committed")


@dataclass(frozen=True)
class InDay:
    """What defines the in-day choice: the members (arms of the portfolio), the decision interval, the budget."""

    members: tuple[Arm, ...]
    every: int = 10
    budget: int | None = None
    n_refs: int = 50
    later: bool = False  # decisions after slice 0 by a forest trained on branching labels (._branching)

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
        later = {"later": LATER_NAME} if self.later else {}
        return {
            "selector": ForestSelector(weighted=True).name,
            "arms": self.names,
            "every": self.every,
            "n_refs": self.n_refs,
            **later,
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


def stored_runs(store: str | Path, seed: int) -> set[tuple[str, str]]:
    """``(day key, configuration hash)`` of the switching runs of ``seed`` the store holds."""
    with ResultsStore(store, create=False) as db:
        return {(k.instance, k.config_hash) for k in db.keys() if k.algorithm == ALGORITHM and k.seed == seed}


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
    stored = stored_runs(store, seed)
    done = skipped = 0
    fitted: dict[str, ForestSelector] = {}
    later: dict[str, ForestSelector | None] = {}
    rows: list = []
    if inday.later:
        from ._branching import branch_rows

        rows = branch_rows(store, days, inday)
        if len({r.source for r in rows}) < 2:
            raise ExperimentError(f"{store}: branching labels of fewer than two sources; run 'experiment branch' first")
    for day in days:
        if (day.key, inday.digest(day)) in stored:
            skipped += 1
            continue
        if day.source not in fitted:
            fitted[day.source] = _fit(t, inday.names, day.source)
            later[day.source] = _fit_later(rows, inday.names, day.source) if inday.later else None
        record = _run(day, inday, fitted[day.source], seed, later[day.source])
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


def _fit_later(rows: Sequence, names: list[str], source: str) -> ForestSelector:
    """The decision-point forest on the branching labels of every source but ``source``."""
    train = [r for r in rows if r.source != source]
    X = np.array([[r.features[c] for c in LATER_CANDIDATES] for r in train], dtype=float)
    Y = np.array([[r.ratios[a] for a in names] for r in train], dtype=float)
    w = np.array([r.weight for r in train], dtype=float)
    return ForestSelector(weighted=True, name=LATER_NAME).fit(X, Y, names, list(LATER_CANDIDATES), weights=w)


def _run(
    day: CorpusDay, inday: InDay, selector: ForestSelector, seed: int, later: ForestSelector | None = None
) -> RunRecord:
    inst = load_day(day.key)
    members = {a.name: make_algorithm(a.algorithm, **dict(a.params)) for a in inday.members}
    policy = SliceChoice(
        selector,
        inday.names,
        CANDIDATES,
        every=inday.every,
        n_refs=inday.n_refs,
        info={"held_out": day.source},
        later=later,
        later_candidates=LATER_CANDIDATES if later is not None else (),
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
    return run_record(day.key, ALGORITHM, digest, seed, result, {**params, "slice_arms": list(algo.choices)}, started)


@dataclass(frozen=True)
class InDayScore:
    """A stored in-day run: its score (as :mod:`._portfolio` scores), wall time and the member of every slice."""

    score: float
    wall_time: float
    slice_arms: tuple[str, ...]


def in_day_scores(store: str | Path, days: Sequence[CorpusDay], inday: InDay, seed: int = 1) -> dict[str, InDayScore]:
    """The stored in-day runs of ``inday`` on ``days``, by day key."""
    with ResultsStore(store, create=False) as db:
        records = [r for r in db.runs(rejections=True) if r.algorithm == ALGORITHM and r.seed == seed]
    by_key = {(r.instance, r.config_hash): r for r in records}
    out = {}
    for day in days:
        rec = by_key.get((day.key, inday.digest(day)))
        if rec is not None:
            arms = tuple(str(a) for a in rec.params.get("slice_arms", ()))
            out[day.key] = InDayScore(rec.total_distance + _penalty(day, rec.rejected), rec.wall_time_s, arms)
    return out


# --------------------------------------------------------------------------- the report's section

FIGURE = "portfolio_in_day.png"
PER_DAY = "random forest, days weighted by score"

IN_DAY_COLUMNS = (
    Column("choice", "choice"),
    Column("among", "among"),
    Column("resource", "resources"),
    Column("sum", "sum of scores", ",.1f", "r"),
    Column("vs", "sum vs single best [%]", "+.2f", "r"),
    Column("captured", "oracle's gain captured"),
    Column("wall", "mean wall time per day [s]", ".2f", "r"),
)


@dataclass(frozen=True)
class InDayComparison:
    """The in-day choice beside the per-day choices on the same held-out days; every figure from the store."""

    inday: InDay
    days: list[DayScores]  # the held-out days with an in-day run
    runs: dict[str, InDayScore]
    per_day: dict[str, str]  # the per-day forest among every arm
    per_day_members: dict[str, str]  # the per-day forest among the members only
    arms: tuple[Arm, ...]
    others: dict[str, dict[str, InDayScore]]  # other in-day variants (a label: runs by day), on the same days
    all_days: tuple[str, ...] = ()  # the keys of every day of the report
    arms_file: str | None = ARMS_FILE  # as the Reproduce lines name it
    out: str = "docs"

    def total(self, pick: str | dict[str, str]) -> float:
        """Sum over the days of the score of an arm (``str``), a choice (``{day: arm}``) or ``"(oracle)"``."""
        names = [a.name for a in self.arms]
        return math.fsum(
            min(d.mean(a) for a in names)
            if pick == "(oracle)"
            else d.mean(pick if isinstance(pick, str) else pick[d.day.key])
            for d in self.days
        )

    def oracle_members(self) -> float:
        return math.fsum(min(d.mean(a) for a in self.inday.names) for d in self.days)

    def in_day(self, label: str | None = None) -> float:
        runs = self.runs if label is None else self.others[label]
        return math.fsum(runs[d.day.key].score for d in self.days)

    def single_best(self) -> str:
        return min((a.name for a in self.arms), key=self.total)


def variant_label(inday: InDay, slices: int) -> str:
    """How a variant of the in-day choice reads in the table."""
    if inday.later:
        return f"in-day: later decisions (every {inday.every} slices) by the forest on branching labels"
    if inday.every >= slices:
        return "per day at the shared settings (the in-day policy deciding once, at slice 0)"
    return f"in-day: the forest on the rest of the day every {inday.every} slices"


def compare_in_day(
    report: PortfolioReport, store: str | Path, inday: InDay, others: Sequence[InDay] = (), seed: int = 1
) -> InDayComparison | None:
    """The in-day runs of ``inday`` (and of ``others``) in ``store`` beside ``report``'s per-day choices.

    Only days with runs of every variant count; ``None`` without any.
    """
    days = [d.day for d in report.days]
    runs = in_day_scores(store, days, inday, seed)
    slices = inday.members[0].config(budget=inday.budget).slices
    other = {variant_label(o, slices): in_day_scores(store, days, o, seed) for o in others}
    keep = [d for d in report.days if d.day.key in runs and all(d.day.key in o for o in other.values())]
    if not keep:
        return None
    names = inday.names
    means = {d.day.key: {a: d.mean(a) for a in names} for d in report.days}
    groups = {d.day.key: d.day.source for d in report.days}
    members = grouped_choices(
        report.features, means, groups, names, names[0], report.candidates, [ForestSelector(weighted=True)]
    )[PER_DAY]
    every_day = tuple(d.day.key for d in report.days)
    return InDayComparison(
        inday, keep, runs, report.choices[PER_DAY], members, report.arms, other, every_day, report.arms_file, report.out
    )


def _rows(c: InDayComparison) -> list[dict]:
    sbs_name = c.single_best()
    sbs, oracle = c.total(sbs_name), c.total("(oracle)")
    members = ", ".join(c.inday.names)
    everyone = ", ".join(a.name for a in c.arms)

    def wall(values: Sequence[float]) -> float:
        return statistics.fmean(values)

    def row(label: str, among: str, resource: str, total: float, walls: Sequence[float]) -> dict:
        return {
            "choice": label,
            "among": among,
            "resource": resource,
            "sum": total,
            "vs": 100.0 * (total - sbs) / sbs,
            "captured": f"{100 * (sbs - total) / (sbs - oracle):.0f}%" if sbs > oracle else "n/a",
            "wall": wall(walls),
        }

    own = "each arm at its own settings (the arms table)"
    shared = f"one simulation: {c.inday.settings()}; each member its parameters and the slice's budget"
    rows = [
        row(f"single best arm in hindsight ({sbs_name})", everyone, own, sbs, [d.wall_time[sbs_name] for d in c.days]),
        row(
            "per day: random forest, days weighted",
            everyone,
            own,
            c.total(c.per_day),
            [d.wall_time[c.per_day[d.day.key]] for d in c.days],
        ),
        row(
            "per day: random forest, days weighted",
            members,
            own,
            c.total(c.per_day_members),
            [d.wall_time[c.per_day_members[d.day.key]] for d in c.days],
        ),
    ]
    slices = c.inday.members[0].config(budget=c.inday.budget).slices
    for label, runs in c.others.items():
        rows.append(row(label, members, shared, c.in_day(label), [runs[d.day.key].wall_time for d in c.days]))
    rows += [
        row(
            variant_label(c.inday, slices),
            members,
            shared,
            c.in_day(),
            [c.runs[d.day.key].wall_time for d in c.days],
        ),
        row("oracle (every day's best arm)", members, own, c.oracle_members(), [0.0]),
        row("oracle (every day's best arm)", everyone, own, c.total("(oracle)"), [0.0]),
    ]
    rows[-1]["wall"] = rows[-2]["wall"] = None  # no run of its own
    return rows


def section(c: InDayComparison, figure: bool = True) -> list[str]:
    """The report's lines on the choice during the day."""
    runs = [c.runs[d.day.key] for d in c.days]
    slices = Counter(a for r in runs for a in r.slice_arms)
    total = sum(slices.values())
    rows = _rows(c)
    per_day = {d.day.key: d.mean(c.per_day_members[d.day.key]) for d in c.days}
    better = sum(c.runs[k].score < v for k, v in per_day.items())
    lines = [
        "## The choice during the day",
        "",
        f"On the {len(c.days)} held-out days with an in-day run (`experiment inday --step K` runs every K-th "
        "stored day in key order), on the same folds: every day of the held-out day's source left out of "
        "training. The in-day policy is the per-day random forest (days weighted by score, fitted on the "
        f"training sources' per-day labels among the members {', '.join(c.inday.names)}) applied every "
        f"{c.inday.every} slices to the features of the rest of the day: Table 2 and size over the pending "
        "requests, the cut-off and day tightness over the time left (`hyperdvrp.selection.rest_of_day`); at "
        "slice 0 they are the morning's, so its first choice is the per-day choice. The members share one "
        f"simulation ({c.inday.settings()}, the first member's); a member that did not plan the previous slice "
        "starts from the plan the simulator executes from. Resources: the PSOs' budget per day split over the "
        "shared slices; an hgs member its iterations per slice on the shared slices (with more slices than its "
        "own 25 it gets more iterations per day than the hgs arm).",
        "",
        render_table(rows, IN_DAY_COLUMNS, "md"),
        "",
        f"- The in-day choice changed arm during the day on {sum(len(set(r.slice_arms)) > 1 for r in runs)} of "
        f"{len(runs)} days; slices planned by each member: "
        + ", ".join(f"{a} {100 * slices[a] / total:.0f}%" for a in c.inday.names)
        + f". It beat the per-day choice among the members on {better} of {len(c.days)} days.",
        *(
            f"- Against {label}: the in-day choice is lower on "
            f"{sum(c.runs[d.day.key].score < runs[d.day.key].score for d in c.days)} of {len(c.days)} days, its sum "
            f"{100 * (c.in_day() - c.in_day(label)) / c.in_day(label):+.2f}% from that one's."
            for label, runs in c.others.items()
        ),
        *(
            f"- The shared settings alone move the per-day choice among the members from {own:+.2f}% to "
            f"{at_shared:+.2f}% against the single best: that part is the settings and the members' resources "
            "under them (an hgs member on 40 slices runs more iterations per day than the hgs arm on 25), not the "
            "switching; what switching adds is the in-day row against this one."
            for own, at_shared in _settings_effect(c)
        ),
        "- Captured share: of the gap between the single best arm and the oracle over every arm, on these days. "
        "Wall times are loaded (a shared machine).",
        "",
    ]
    if any(o.startswith("in-day: later") for o in c.others) or c.inday.later:
        lines += [
            "- Branching labels (`experiment branch`): on the same days, the first member plans the slices before "
            "10, 20 or 30 and each other member the rest; the day's scores over the first member's own run label "
            "the decision, the rest of the day's features at that slice (with the time left and the committed "
            "share) its row. The later model is a random forest (rows weighted by the first member's score) on "
            "the rows of the other sources; it takes every decision after slice 0.",
            "",
        ]
    if figure:
        lines += [f"![in-day choice against the per-day choices, single best and oracle]({FIGURE})", ""]
    budget = "" if c.inday.budget is None else f" --budget {c.inday.budget}"
    arms = f"--arms {c.arms_file} " if c.arms_file else ""
    common = f"{arms}--members {','.join(c.inday.names)}{budget} --store STORE"
    n_slices = c.inday.members[0].config(budget=c.inday.budget).slices
    everies = sorted({c.inday.every, *(n_slices for o in c.others if o.startswith("per day"))})
    lines += ["Reproduce:", "", "```"]
    step = _step(c)
    common += f" --step {step}" if step else " --step K"
    lines += [f"hyperdvrp experiment inday {common} --every {k}" for k in everies]
    later = any(o.startswith("in-day: later") for o in c.others)
    if later:
        lines += [f"hyperdvrp experiment branch {common}", f"hyperdvrp experiment inday {common} --later"]
    controls = [k for k in everies if k != c.inday.every]
    lines += [
        f"hyperdvrp experiment portfolio {arms}--members {','.join(c.inday.names)}"
        f"{budget} --store STORE --out {c.out} --every {c.inday.every}"
        + (f" --controls {','.join(map(str, controls))}" if controls else "")
        + (" --later" if later else ""),
        "```",
        "",
    ]
    return lines


def _settings_effect(c: InDayComparison) -> list[tuple[float, float]]:
    """``(per day among the members at their own settings, deciding once at the shared settings)`` vs single best."""
    label = next((o for o in c.others if o.startswith("per day at the shared")), None)
    if label is None:
        return []
    sbs = c.total(c.single_best())
    return [(100 * (c.total(c.per_day_members) - sbs) / sbs, 100 * (c.in_day(label) - sbs) / sbs)]


def _step(c: InDayComparison) -> int | None:
    """The K of ``--step K`` the compared days are (every K-th of the report's days in key order), if they are."""
    keys = sorted(c.all_days)
    idx = [keys.index(d.day.key) for d in sorted(c.days, key=lambda d: d.day.key)]
    if len(idx) < 2 or idx[0] != 0:
        return None
    k = idx[1] - idx[0]
    return k if idx == list(range(0, len(keys), k))[: len(idx)] and len(idx) == len(range(0, len(keys), k)) else None


def figure_values(c: InDayComparison) -> list[tuple[str, float]]:
    """``(label, sum vs single best [%])`` of every row of the section, for the figure."""
    return [(f"{r['choice']}\namong {r['among']}", r["vs"]) for r in _rows(c)]
