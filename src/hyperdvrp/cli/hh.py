"""``hyperdvrp hh``: the hyper-heuristic's choice model (the paper's Listing 1 and Table 3), and using it.

``hh model`` fits the step-AIC OLS model of ``avg(MEMSO)/avg(2MPSO)`` and
prints it like R's ``summary(lm)``; ``hh loo`` runs the leave-one-out
experiment.  Both read a *features* table and a *results* table; each comes
from a source named by the option.  Results: ``store`` (default: the runs
of a results store, one configuration per algorithm at ``--budget``),
``paper`` (the paper's Table 3) or a CSV file.  Features: ``computed``
(default: this package's features of the instances), ``paper`` (Table 2) or
a CSV file.  ``--results paper --features paper`` reproduces the paper.

``hh solve`` is the hyper-heuristic at work (:class:`hyperdvrp.experiments._hyperheuristic.HyperHeuristic`):
choose from the morning requests, run the chosen algorithm, and with
``--train`` run the other one too and store both.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..algorithms._solve import default_config
from ..core._errors import HyperdvrpError, path_is_dir, printable
from ..core._instance import resolve_instance
from ..core._simulation import Result
from ..core._validate import InfeasibleScheduleError
from ..experiments._hyperheuristic import (
    LABELS,
    MIN_FIT,
    MIN_LOO,
    PAPER_BUDGET,
    Choice,
    HyperHeuristic,
    NotEnoughInstancesError,
    computed_features,
    training_data,
)
from ..experiments._store import DEFAULT_STORE, ResultsStore, StoreNotFoundError, check_store
from ..selection import (
    PAPER_MODEL_FEATURES,
    SELECTORS,
    TableFormatError,
    check_same_instances,
    fit_model,
    leave_one_out,
    paper_features,
    paper_results,
    read_features_csv,
    read_results_csv,
    results_from_mapping,
)
from ..selection._features import CONVENTIONS
from .common import Output, Outputs, budget_arg, save_figure, seed_arg, write_json

_RESULTS_HELP = (
    "where the MEMSO and 2MPSO results come from: 'store' (default: the runs in --store at "
    "--budget, one configuration per algorithm, the published one if stored; per-run totals, so "
    "significance is Welch's t-test; only instances with runs of both algorithms), 'paper' (the "
    "paper's Table 3, with the paper's significance flags) or a CSV FILE with at least the "
    "columns instance,memso_avg,twompso_avg (other columns are ignored)"
)
_FEATURES_HELP = (
    "where the features come from: 'computed' (default: computed here from the instances' "
    "requests known at t = 0, see 'hyperdvrp features'; uses --seed), 'paper' (the paper's "
    "Table 2, two decimals), or a CSV FILE with the column instance and the model's candidate columns "
    + ",".join(PAPER_MODEL_FEATURES)
    + " (such as 'hyperdvrp features --format csv' writes). With a paper/computed source the "
    "other table's instances are used; with two files both must list the same instances"
)


@dataclass
class Table:
    """A features or results table and where it came from (for messages).

    ``skipped`` (computed features only) names the instances whose features
    could not be computed, with the reason: they are left out of the fit.
    """

    rows: dict
    source: str
    lines: dict
    is_file: bool
    skipped: dict = field(default_factory=dict)


def note(text: str) -> None:
    """A line for the user on stderr, so that stdout stays the result (``--json``)."""
    print(f"hyperdvrp: note: {text}", file=sys.stderr)


def _not_enough(text: str) -> NotEnoughInstancesError:
    return NotEnoughInstancesError(
        f"{text}; add runs with 'hyperdvrp experiment run' (or 'experiment table3'), or use --results paper"
    )


def load_results(args: argparse.Namespace, needed: int, purpose: str) -> Table:
    """Results from ``store``, ``paper`` or a CSV file; a store must hold ``needed`` instances."""
    spec = args.results
    if spec == "paper":
        return Table(results_from_mapping(paper_results(), "the paper's Table 3"), "the paper's Table 3", {}, False)
    if spec == "store":
        try:
            with ResultsStore(args.store, create=False) as store:
                data = training_data(store, args.budget)
        except StoreNotFoundError:
            raise StoreNotFoundError(
                f"no results store at {args.store}: fill one with 'hyperdvrp experiment run', "
                "point --store at yours, or use --results paper"
            ) from None
        why = data.shortfall(needed, purpose)
        if why:
            raise _not_enough(why)
        note(data.describe())
        return Table(results_from_mapping(data.results, data.source), data.source, {}, False)
    rows, lines = read_results_csv(spec)
    return Table(rows, spec, lines, True)


def load_features(spec: str, instances: list[str], seed: int, convention: str = "morning") -> Table:
    """Features from ``paper``, ``computed`` (for ``instances``: names or file paths) or a CSV file."""
    if spec == "paper":
        return Table(paper_features(), "the paper's Table 2", {}, False)
    if spec == "computed":
        rows, skipped = computed_features(instances, random_state=seed, convention=convention)
        return Table(rows, f"the computed features ({convention} convention)", {}, False, skipped)
    rows, lines = read_features_csv(spec)
    return Table(rows, spec, lines, True)


def load_tables(args: argparse.Namespace, needed: int, purpose: str) -> tuple[dict, dict]:
    """The features and results of the same instances, or a one-line error saying which differ."""
    results = load_results(args, needed, purpose)
    features = load_features(args.features, list(results.rows), args.seed, args.convention)
    if features.skipped and results.is_file:
        key, why = next(iter(features.skipped.items()))
        raise TableFormatError(
            results.source,
            results.lines.get(key),
            "cannot compute the features of the instance on this line: its name is not a shipped benchmark, "
            "or its file cannot be read or has fewer than two requests known in the morning",
        )
    for key, why in features.skipped.items():  # stale rows of a store (a file since moved)
        note(f"left out {key}: {why}")
    if features.skipped:
        results.rows = {k: v for k, v in results.rows.items() if k not in features.skipped}
        if len(results.rows) < needed:
            raise _not_enough(
                f"{len(results.rows)} instances have computed features; {purpose} needs at least {needed}"
            )
    if features.is_file and results.is_file:
        check_same_instances(
            features.rows,
            results.rows,
            features.source,
            results.source,
            features.lines,
            results.lines,
        )
    elif results.is_file or not features.is_file:
        # results decide the instances; each needs features
        check_same_instances(
            {k: v for k, v in features.rows.items() if k in results.rows},
            results.rows,
            features.source,
            results.source,
            features.lines,
            results.lines,
        )
    else:
        # a features file with paper results: the file decides the instances
        check_same_instances(
            features.rows,
            {k: v for k, v in results.rows.items() if k in features.rows},
            features.source,
            results.source,
            features.lines,
            results.lines,
        )
    names = [n for n in results.rows if n in features.rows]
    feats = {n: features.rows[n] for n in names}
    if args.round_features is not None:
        feats = {n: {k: round(v, args.round_features) for k, v in row.items()} for n, row in feats.items()}
    return feats, {n: results.rows[n] for n in names}


def parse_area(text: str) -> tuple[float, float, float, float]:
    """``XMIN,YMIN,XMAX,YMAX`` as four finite numbers with XMIN < XMAX and YMIN < YMAX."""
    parts = text.split(",")
    try:
        values = tuple(float(v) for v in parts)
    except ValueError:
        values = ()
    if (
        len(values) != 4
        or not all(math.isfinite(v) for v in values)
        or values[2] <= values[0]
        or values[3] <= values[1]
    ):
        raise argparse.ArgumentTypeError(f"expected XMIN,YMIN,XMAX,YMAX with XMIN < XMAX and YMIN < YMAX, got {text!r}")
    return values


def _store_options(p: argparse.ArgumentParser, store_help: str, budget_help: str) -> None:
    p.add_argument("--store", default=DEFAULT_STORE, metavar="PATH", help=store_help)
    p.add_argument("--budget", type=budget_arg, default=PAPER_BUDGET, metavar="N", help=budget_help)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--results", default="store", metavar="store|paper|FILE", help=_RESULTS_HELP)
    p.add_argument("--features", default="computed", metavar="computed|paper|FILE", help=_FEATURES_HELP)
    _store_options(
        p,
        f"results store for --results store (default: {DEFAULT_STORE})",
        f"with --results store, use the runs of this budget (default: {PAPER_BUDGET}, the paper's)",
    )
    p.add_argument(
        "--direction",
        choices=("backward", "both"),
        default="backward",
        help="step-AIC search: 'backward' (default; R's step() on an lm when neither scope nor "
        "direction is given) or 'both' (step(direction='both'): dropped terms may come back)",
    )
    p.add_argument(
        "--seed",
        type=seed_arg,
        default=0,
        metavar="N",
        help="seed of the gap statistic for --features computed (default 0)",
    )
    p.add_argument(
        "--convention",
        choices=CONVENTIONS,
        default="morning",
        help="how --features computed scales the coordinates: 'morning' (default; the bounding box of "
        "the depot and the requests known at t = 0, so nothing later enters) or 'paper' (the bounding "
        "box of all the day's locations, which reproduces the paper's Table 2 but reads the future)",
    )
    p.add_argument(
        "--round-features",
        type=int,
        default=None,
        metavar="D",
        help="round every feature to D decimals before fitting (default: no rounding). The "
        "paper fitted its model on Table 2's two-decimal values (Listing 1 is reproduced only "
        "from those), so use 2 to do the same with computed or file features",
    )


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "hh",
        help="the hyper-heuristic's choice model: fit it, or run the leave-one-out experiment",
        description=(
            "The Okulewicz & Mandziuk choice model: an OLS regression of avg(MEMSO)/avg(2MPSO) on "
            "the features of the initially known requests, variables selected by step-AIC like "
            "R's step(); MEMSO is chosen when the prediction is below 1."
        ),
    )
    hsub = p.add_subparsers(dest="hh_command", metavar="{model,loo,solve}", required=True)
    _register_model(hsub)
    _register_loo(hsub)
    _register_solve(hsub)


def _register_model(hsub: argparse._SubParsersAction) -> None:
    """hh model: the tables it is fitted on and what it prints."""
    m = hsub.add_parser(
        "model",
        help="fit on all instances and print the model like R's summary(lm)",
        description=(
            "Select the variables by step-AIC from the ten candidates "
            + ",".join(PAPER_MODEL_FEATURES)
            + ", fit OLS on every instance of the tables and print it like R's summary(lm). "
            "The paper's Listing 1 is the fit without tai150d: "
            "'hyperdvrp hh model --results paper --features paper --exclude tai150d'."
        ),
    )
    _common(m)
    m.add_argument(
        "--exclude",
        default="",
        metavar="NAME[,NAME...]",
        help="leave these instances out of the fit (comma-separated)",
    )
    m.set_defaults(func=run_model)


def _register_loo(hsub: argparse._SubParsersAction) -> None:
    """hh loo: the leave-one-out experiment on a pair of tables."""
    lo = hsub.add_parser(
        "loo",
        help="leave-one-out experiment (the paper's Table 3)",
        description=(
            "For each instance: select and fit the model on all the others, predict the left-out "
            "ratio, choose MEMSO if it is below 1 else 2MPSO. Prints per instance the prediction, "
            "the choice, whether it is correct (the chosen algorithm has the lower average), "
            "whether the difference is significant (Welch t-test on per-run values when known; "
            "for --results paper the paper's own flags) and the gain in percent "
            "(100*(other-chosen)/max(other,chosen)), then the accuracy overall and on the "
            "significant cases."
        ),
    )
    _common(lo)
    lo.add_argument(
        "--json",
        action="store_true",
        help='print {"rows": [{"instance", "prediction", "chosen", "correct", "significant", '
        '"gain"}, ...], "accuracy", "accuracy_significant"} instead of a table',
    )
    _arms_options(lo)
    lo.add_argument(
        "--candidates",
        choices=("portfolio", "table2"),
        default="portfolio",
        help="with --arms: the selectors' candidate variables: 'portfolio' (default; Table 2's moments and nc, "
        "the known requests, the cut-off, capacity and day-length tightness) or 'table2' (the paper's ten)",
    )
    lo.set_defaults(func=run_loo)


def _register_solve(hsub: argparse._SubParsersAction) -> None:
    """hh solve: the instance, the model's source, training, the outputs."""
    so = hsub.add_parser(
        "solve",
        help="choose MEMSO or 2MPSO for an instance, run it; with --train run both and store them",
        description=(
            "The hyper-heuristic at work: compute the features of INSTANCE's requests known at t = 0, "
            "predict avg(MEMSO)/avg(2MPSO) with the model fitted on the store (on the paper's Tables "
            "2 and 3 when the store holds fewer than "
            f"{MIN_FIT} instances with runs of both algorithms at --budget; said on stderr), run the "
            "chosen algorithm at its published settings, and print the choice and the plan. With "
            "--train the other algorithm runs too and both runs are stored, as 'experiment run' "
            "stores runs, so that the next fit learns from this instance."
        ),
    )
    so.add_argument("instance", help="a shipped benchmark name (c50, tai75a, ...) or a Kilby-format file")
    _store_options(
        so,
        f"results store to fit the model on and, with --train, to store the runs in (default: {DEFAULT_STORE})",
        f"fitness evaluations per run; the model is fitted on the stored runs of this budget (default: {PAPER_BUDGET})",
    )
    so.add_argument("--seed", type=seed_arg, default=1, metavar="N", help="seed of the run(s) (default 1)")
    so.add_argument(
        "--area",
        type=parse_area,
        metavar="XMIN,YMIN,XMAX,YMAX",
        help="the day's service area: the morning features scale the coordinates to it instead of to "
        "the bounding box of the depot and the requests known at t = 0",
    )
    so.add_argument(
        "--convention",
        choices=CONVENTIONS,
        default="morning",
        help="features of the model and of the day: 'morning' (default; only what is known at t = 0) or "
        "'paper' (the whole day's locations, as the paper's Table 2: for reproducing the paper only, "
        "since it reads requests the morning does not know)",
    )
    so.add_argument("--train", action="store_true", help="also run the other algorithm and store both runs in --store")
    so.add_argument(
        "--output",
        "-o",
        metavar="FILE.json",
        help="write the result as 'hyperdvrp solve --output' does, plus \"hyper_heuristic\": "
        "{chosen, prediction, model_source, selected, features}",
    )
    so.add_argument("--plot", metavar="FILE.png", help="draw the routes of the plan")
    so.add_argument(
        "--json",
        action="store_true",
        help="print that JSON on standard output instead of the summary (notes stay on stderr)",
    )
    _arms_options(so)
    so.add_argument(
        "--selector",
        choices=tuple(SELECTORS),
        help="with --arms: the model that chooses the arm, fitted on every stored day: 'forest' (default; "
        "scikit-learn's random forest of every arm's ratio, the best on held-out days in docs/portfolio.md), "
        "'ols' (per arm, step-AIC OLS: the paper's model) or 'pairwise' (SATzilla 2012's cost-sensitive random "
        "forest classifier per pair of arms; the arm with the most votes)",
    )
    so.set_defaults(func=run_solve)


def _arms_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--arms",
        metavar="FILE.toml",
        help="choose among the arms of this portfolio file ([arms.NAME] tables; docs/portfolio.md) instead of "
        "MEMSO/2MPSO, from the store's days that have runs of every arm at --budget: every arm's score over "
        "the reference arm's is predicted and the smallest prediction wins (or, with the pairwise selector, "
        "each pair's better arm and the most votes). 'hh solve' fits the model of --selector on every such "
        "day; 'hh loo' holds out every day of one source (a benchmark and its variants) at a time and compares "
        "step-AIC OLS per arm, random forests and pairwise forests",
    )
    p.add_argument("--reference", metavar="ARM", help="with --arms: the arm ratios are taken to (default: the first)")


def run_model(args: argparse.Namespace) -> int:
    features, results = load_tables(args, MIN_FIT, "'hh model'")
    exclude = [s.strip() for s in args.exclude.split(",") if s.strip()]
    unknown = [s for s in exclude if s not in results]
    if unknown:
        raise HyperdvrpError(f"--exclude: no such instance in the tables: {', '.join(unknown)}")
    train = [n for n in results if n not in exclude]
    model = fit_model(features, results, direction=args.direction, instances=train)
    print(model.summary())
    return 0


def run_loo(args: argparse.Namespace) -> int:
    if args.arms:
        return _portfolio_loo(args)
    features, results = load_tables(args, MIN_LOO, "'hh loo' (leave-one-out)")
    res = leave_one_out(features, results, direction=args.direction)
    if args.json:
        print(json.dumps(res.to_dict(), indent=2))
    else:
        print(res.table())
    return 0


def run_solve(args: argparse.Namespace) -> int:
    """Fit (saying on stderr where the model comes from), choose, run, print; 3 for an infeasible plan."""
    if args.arms:
        return _portfolio_solve(args)
    if args.selector is not None:
        raise HyperdvrpError("--selector chooses among the arms of --arms; without it the paper's model chooses")
    _, source = resolve_instance(args.instance)  # bad input fails here, before the fit's notes
    outputs = Outputs([source, args.store])
    output = outputs.result("--output", args.output)
    plot = outputs.figure("--plot", args.plot)
    if args.train and not check_store(args.store):  # where the runs will go: refused before they run
        parent = Path(args.store).parent
        if not path_is_dir(parent if str(parent) else Path(".")):
            raise HyperdvrpError(f"--store {printable(args.store)}: directory {printable(parent)} does not exist")
    for algorithm in LABELS:
        default_config(algorithm, budget=args.budget)
    if args.area is not None and args.convention != "morning":
        raise HyperdvrpError("--area applies to the morning convention only")
    hh = HyperHeuristic(args.store, budget=args.budget, convention=args.convention).fit()
    if hh.training_ is not None and hh.model_source_ == "store":
        note(hh.training_.describe())
    for text in hh.notes_:
        note(text)
    try:
        with _working(hh, args):
            solution = hh.solve(args.instance, args.seed, train=args.train, area=args.area)
    except InfeasibleScheduleError as exc:
        print(
            f"hyperdvrp: the chosen algorithm produced an infeasible schedule for {printable(args.instance)}:",
            file=sys.stderr,
        )
        for v in exc.violations:
            print(f"  - {printable(v)}", file=sys.stderr)
        return 3
    choice, result = solution.choice, solution.result
    data = {**result.to_dict(), "hyper_heuristic": choice.to_dict()}
    if output:
        write_json(output, data)
    if plot:
        _plot(args.instance, result, plot, choice)
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    cfg = result.config
    print(f"instance        {printable(choice.instance)}")
    print(f"model           {_model_line(hh)}")
    print(f"prediction      {choice.prediction:.4f} (avg MEMSO / avg 2MPSO; MEMSO below 1)")
    print(f"chosen          {choice.algorithm} (seed {result.seed})")
    print(
        f"config          slices={cfg.slices} cutoff={cfg.cutoff} advance={cfg.advance} "
        f"budget={cfg.budget} dispatch={cfg.dispatch}"
    )
    print(f"total distance  {result.total_distance:.2f}")
    print(f"vehicles        {result.vehicles}")
    print(f"evaluations     {result.evaluations}")
    print(f"wall time       {result.wall_time_s:.2f} s")
    print("schedule        valid (checked by the independent validator)")
    if args.train:
        other = solution.other
        assert other is not None  # --train ran it
        print(
            f"trained         {other.algorithm} too: {other.total_distance:.2f}; "
            f"{len(solution.stored)} new run(s) stored in {printable(args.store)}"
        )
    for out, what in ((output, "result"), (plot, "routes")):
        if out:
            print(out.line(what))
    return 0


@contextmanager
def _working(hh: HyperHeuristic, args: argparse.Namespace) -> Iterator[None]:
    """Say what runs before the runs start, with a spinner on a terminal: a --train solve is two runs."""
    choice = hh.choose(args.instance, args.area)
    other = choice.other
    what = f"running {choice.algorithm} (the choice, predicted ratio {choice.prediction:.3f}) at budget {args.budget}"
    if args.train:
        what += f", then {other} (--train); both runs are stored"
    if args.json or not sys.stderr.isatty():
        note(what)
        yield
        return
    from rich.console import Console

    with Console(stderr=True).status(what):
        yield


def _model_line(hh: HyperHeuristic) -> str:
    """Where the model comes from and its formula, for the summary."""
    model = hh.model_
    assert model is not None  # the summary follows a fit
    formula = "ratio ~ " + (" + ".join(model.selected) or "1")
    if hh.model_source_ == "store":
        return (
            f"fitted on the store ({len(model.instances)} instances, budget {hh.budget}, "
            f"{model.convention} features): {formula}"
        )
    if model.convention == "paper":
        return f"the paper's (fitted on Tables 2 and 3): {formula}"
    return f"fitted on the paper's Table 3 and the benchmarks' morning features: {formula}"


def _plot(instance: str, result: Result, path: Output, choice: Choice) -> None:
    """Draw the plan's routes, titled with the choice."""
    import matplotlib

    matplotlib.use("Agg")
    from ..core._instance import load_instance
    from ..plotting import plot_routes

    ax = plot_routes(
        load_instance(instance),
        result.schedule,
        result.config,
        title=f"{choice.instance} · hyper-heuristic chose {choice.algorithm} "
        f"(predicted ratio {choice.prediction:.3f}) · seed {result.seed}: "
        f"{result.total_distance:.2f}, {result.vehicles} vehicles",
    )
    save_figure(ax.figure, path, dpi=130, bbox_inches="tight")


def _portfolio_loo(args: argparse.Namespace) -> int:
    """Every stored day chosen with its source held out, by each selector; the sums against the single best."""
    from ..experiments._arms import read_arms
    from ..experiments._portfolio_report import CANDIDATES, ORACLE, build

    if not check_store(args.store):
        raise HyperdvrpError(f"--store {printable(args.store)}: no such results store")
    arms = read_arms(args.arms)
    candidates = CANDIDATES if args.candidates == "portfolio" else PAPER_MODEL_FEATURES
    report = build(args.store, arms, budget=args.budget, reference=args.reference, candidates=candidates)
    names = list(report.choices)
    rows = [
        {
            "day": d.day.key,
            "source": d.day.source,
            "best": report.best(d),
            **{n: report.choices[n][d.day.key] for n in names},
        }
        for d in report.days
    ]
    summary = {
        "sums": report.sums(),
        "single_best": report.single_best(),
        "single_best_mean": report.single_best("mean"),
        "oracle": report.oracle(),
        "selectors": {
            n: {
                "sum": report.chosen_sum(n),
                "captured": report.captured(n),
                "mean_vs_single_best": report.vs_single_best(report.choices[n], "mean"),
                "captured_mean": report.captured(n, "mean"),
                "accuracy": report.accuracy(n)[0] / len(report.days),
            }
            for n in names
        },
    }
    if args.json:
        print(json.dumps({"rows": rows, **summary}, indent=2))
        return 0
    width = max(len(r["day"]) for r in rows)
    print(f"{'day':<{width}}  {'best':>12}  " + "  ".join(f"{n:>20}" for n in names))
    for r in rows:
        print(f"{r['day']:<{width}}  {r['best']:>12}  " + "  ".join(f"{r[n]:>20}" for n in names))
    print()
    print(f"single best: {report.single_best()} by the sum, {report.single_best('mean')} by the mean over days")
    picks: list[tuple[str, str | dict[str, str]]] = [(a, a) for a in report.names]
    picks += [("oracle", ORACLE), *((n, report.choices[n]) for n in names)]
    for label, pick in picks:
        line = (
            f"{label:<38} sum {report.measure(pick):>14,.1f} ({report.vs_single_best(pick):+.2f}%), "
            f"mean {report.vs_single_best(pick, 'mean'):+.2f}%"
        )
        if isinstance(pick, dict):
            right, of = report.accuracy(label)
            caps = [report.captured(label, kind) for kind in ("sum", "mean")]
            line += f", accuracy {right / of:.0%} ({right} of {of}), captured " + " / ".join(
                "n/a" if c is None else f"{c:.0%}" for c in caps
            )
        print(line)
    return 0


def _portfolio_solve(args: argparse.Namespace) -> int:
    """Choose the arm for INSTANCE from its morning features, run it, print the choice and the plan."""
    from ..algorithms._solve import solve
    from ..core._instance import load_instance
    from ..experiments._arms import read_arms
    from ..experiments._portfolio_report import CANDIDATES, fit_choice
    from ..selection._choice import PairwiseSelector, RatioSelector
    from ..selection._morning import morning_features

    if args.train or args.area is not None or args.convention != "morning":
        raise HyperdvrpError(
            "--arms chooses from the morning features alone: --train, --area and --convention do not apply"
        )
    if not check_store(args.store):
        raise HyperdvrpError(f"--store {printable(args.store)}: no such results store")
    arms = read_arms(args.arms)
    _, source = resolve_instance(args.instance)
    output = Outputs([source, args.store]).result("--output", args.output)
    instance = load_instance(args.instance)
    selector, training = fit_choice(
        args.store, arms, budget=args.budget, reference=args.reference, selector=args.selector or "forest"
    )
    cutoff = arms[0].config(budget=args.budget).cutoff
    feats = morning_features(instance, cutoff)
    x = np.array([[float(feats[c]) for c in CANDIDATES]])
    arm = arms[int(selector.predict(x)[0])]
    if isinstance(selector, PairwiseSelector):
        what, predicted, fmt = "votes", selector.wins(x)[0][0].tolist(), "d"
    else:
        what, predicted, fmt = "ratios", selector.ratios(x)[0].tolist(), ".3f"
    values = dict(zip([a.name for a in arms], predicted, strict=True))
    shown = ", ".join(f"{a} {v:{fmt}}" for a, v in values.items())
    note(f"{selector.name} fitted on {len(training.scores)} stored days; predicted {what}: {shown}")
    result = solve(instance, arm.algorithm, args.seed, config=arm.config(budget=args.budget), params=dict(arm.params))
    choice = {
        "arm": arm.name,
        what: values,
        "selector": selector.name,
        "selected": selector.selected_ if isinstance(selector, RatioSelector) else {},
    }
    data = {**result.to_dict(), "portfolio": choice}
    if output:
        write_json(output, data)
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    print(f"instance        {printable(instance.name)}")
    print(f"chosen          {arm.name}: {arm.describe()} (seed {result.seed})")
    print(f"total distance  {result.total_distance:.2f}")
    print(f"vehicles        {result.vehicles}")
    print(f"wall time       {result.wall_time_s:.2f} s")
    print("schedule        valid (checked by the independent validator)")
    return 0
