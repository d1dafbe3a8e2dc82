"""``hyperdvrp experiment``: run a grid of runs into a results store, and summarize it.

``experiment run`` with no options is the paper's grid: the 21 benchmarks,
20 runs of 2MPSO and 30 of MEMSO, each at the algorithm's published settings
(10^6 evaluations).  Every name and setting is checked, and the scheduler
reached, before the store is opened, so a mistake leaves no file behind.
``experiment table3`` runs what that grid lacks and writes the paper's
Tables 2 and 3, the hyper-heuristic's accuracy and improvements, and two
figures (:mod:`hyperdvrp.experiments._table3`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..algorithms._parameters import ParameterError, parse_params, split_assignment
from ..core._errors import HyperdvrpError, printable
from ..core._instance import BENCHMARKS, UnknownInstanceError, instance_key
from ..core._limits import MAX_SLICES
from ..experiments._corpus import CORPORA
from ..experiments._hyperheuristic import MIN_LOO, PAPER_BUDGET
from ..experiments._store import DEFAULT_STORE, ResultsStore, StoreError, check_store
from .common import Outputs, budget_arg, positive_int_arg, seed_arg, slices_arg, timeout_arg

if TYPE_CHECKING:
    from ..experiments._runner import ExperimentReport

__all__ = [
    "register",
    "run",
    "summary",
    "table3",
    "portfolio",
    "inday",
    "branch",
    "export",
    "import_archive",
    "parse_runs",
    "grid_params",
]


def parse_runs(text: str) -> int | dict[str, int]:
    """``"30"`` -> 30; ``"memso=30,2mpso=20"`` -> ``{"memso": 30, "2mpso": 20}``."""
    try:
        if "=" not in text:
            return int(text)
        out = {}
        for item in text.split(","):
            name, _, count = item.partition("=")
            out[name.strip().lower()] = int(count)
        return out
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected N or ALGORITHM=N,... (like memso=30,2mpso=20), got {text!r}"
        ) from None


def _names(text: str) -> list[str]:
    return [name.strip() for name in text.split(",") if name.strip()]


def grid_params(items: list[str], algorithms: list[str]) -> dict[str, dict]:
    """``["2mpso.particles=40"]`` -> ``{"2mpso": {"particles": 40}}``, typed and checked.

    The ``ALGORITHM.`` prefix may be left out when the grid has one algorithm.
    """
    by_algorithm: dict[str, list[str]] = {}
    for item in items:
        key, value = split_assignment(item)
        algorithm, dot, _ = key.rpartition(".")
        if not dot:
            if len(algorithms) != 1:
                raise ParameterError(
                    f"--param {item}: name the algorithm, like "
                    f"{algorithms[0] if algorithms else '2mpso'}.{key}={value.strip()}, "
                    "when the grid has several"
                )
            algorithm = algorithms[0]
        if algorithm not in algorithms:
            raise ParameterError(f"--param {item}: {algorithm} is not in the grid ({', '.join(algorithms)})")
        by_algorithm.setdefault(algorithm, []).append(item)  # parse_params reads the prefix, errors quote the item
    return {alg: parse_params(alg, given) for alg, given in by_algorithm.items()}


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "experiment",
        help="run a grid of runs in parallel into a results store; summarize the store",
        description="Run a grid of runs in parallel into a results store; summarize the store.",
    )
    parser.set_defaults(func=lambda args: parser.print_help() or 0)
    sub = parser.add_subparsers(dest="experiment_command", metavar="ACTION")
    _register_run(sub)
    _register_summary(sub)
    _register_table3(sub)
    _register_portfolio(sub)
    _register_inday(sub)
    _register_archive(sub)


def _register_archive(sub: argparse._SubParsersAction) -> None:
    """experiment export and import: a store's runs as a small file to keep, and back."""
    e = sub.add_parser(
        "export",
        help="write the store's runs, without their routes, to an archive to keep",
        description=(
            "Write every run of the store to FILE, one JSON line a run, sorted by key: its key, settings, "
            "total distance, rejected requests, resources, version, host and times, not its routes (most of a "
            "store's bytes). Gzipped when FILE ends in .gz, without a time stamp, so the same runs give the same "
            "bytes. 'experiment import' puts them into a store, where they count as done for 'experiment run' "
            "and are read by every report."
        ),
    )
    e.add_argument("--store", default=DEFAULT_STORE, metavar="PATH", help=f"results store (default: {DEFAULT_STORE})")
    e.add_argument("--out", required=True, metavar="FILE", help="the archive to write (FILE.jsonl or FILE.jsonl.gz)")
    e.set_defaults(func=export)
    i = sub.add_parser(
        "import",
        help="add the runs of an archive ('experiment export') to a store",
        description=(
            "Add the runs of an archive written by 'experiment export' (gzipped or not) to the store, created if "
            "missing; runs it holds already are left as they are. The whole file is checked first (every field, "
            "and each run's configuration hash against its settings) and stored in one transaction, so a bad "
            "line, named with its number, leaves the store as it was. The imported runs have no routes: "
            "'experiment run' skips them and the reports read them."
        ),
    )
    i.add_argument("archive", metavar="FILE", help="an archive of runs (FILE.jsonl or FILE.jsonl.gz)")
    i.add_argument(
        "--store", default=DEFAULT_STORE, metavar="PATH", help=f"results store to add to (default: {DEFAULT_STORE})"
    )
    i.set_defaults(func=import_archive)


def export(args: argparse.Namespace) -> int:
    """Write the store's runs to the archive and say how many."""
    from ..experiments._archive import export_runs

    if not check_store(args.store):
        raise StoreError(f"{printable(args.store)}: no such results store")
    runs, bad = export_runs(args.store, args.out)
    skipped = f"; {bad} unreadable rows left out" if bad else ""
    print(f"wrote {runs} runs of {printable(args.store)} to {printable(args.out)} (without routes{skipped})")
    return 0


def import_archive(args: argparse.Namespace) -> int:
    """Add an archive's runs to the store and say how many were new."""
    from ..experiments._archive import import_runs

    stored, present = import_runs(args.archive, args.store)
    print(f"imported {stored} runs into {printable(args.store)}; {present} were there already")
    return 0


def _add_where_options(p: argparse.ArgumentParser) -> None:
    """Where the runs run: local workers or a Dask scheduler, and how long to wait for it."""
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=positive_int_arg, metavar="N", help="local worker processes (default: one per core)"
    )
    where.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="run on the Dask cluster of this scheduler instead of locally"
    )
    p.add_argument(
        "--connect-timeout",
        type=timeout_arg,
        default=10.0,
        metavar="S",
        help="seconds to wait for the scheduler; whatever answers (or not) at the address is "
        "reported within them (default: 10)",
    )


def _register_run(sub: argparse._SubParsersAction) -> None:
    """experiment run: the grid, where it runs, the store."""
    p = sub.add_parser(
        "run",
        help="run the runs of a grid that the store does not hold yet",
        description=(
            "Run every (instance, algorithm, seed) of the grid that the store does not hold yet, "
            "on local worker processes or on a Dask cluster. Each finished run is committed at "
            "once: an interrupted experiment loses no finished run, and running the same command "
            "again resumes it. Run k of a cell has seed SEED_START + k."
        ),
    )
    p.add_argument(
        "--instances",
        default="all",
        metavar="all|NAME|FILE,...",
        help="shipped benchmarks or instance files to run (default: all 21 benchmarks); a "
        "file's runs are stored under its absolute path",
    )
    p.add_argument(
        "--algorithms", default="2mpso,memso", metavar="NAME,...", help="algorithms to run (default: 2mpso,memso)"
    )
    p.add_argument(
        "--runs",
        type=parse_runs,
        default=None,
        metavar="N|ALG=N,...",
        help="runs per instance, for all algorithms or each (default: the paper's, "
        "2mpso=20 and memso=30; 30 for other algorithms)",
    )
    p.add_argument(
        "--param",
        "-p",
        action="append",
        default=[],
        metavar="[ALGORITHM.]NAME=VALUE",
        help="set a parameter of one algorithm of the grid, e.g. --param 2mpso.particles=40 "
        "(repeatable; the algorithm may be left out when the grid has one; 'hyperdvrp "
        "algorithms' lists the parameters). Runs with other parameters are another "
        "configuration in the store, summarized apart",
    )
    p.add_argument(
        "--seed-start", type=seed_arg, default=1, metavar="N", help="seed of run 0, a non-negative integer (default: 1)"
    )
    p.add_argument(
        "--budget",
        type=budget_arg,
        metavar="N",
        help="fitness evaluations per run; 1e6 is 1000000 (default: the algorithm's)",
    )
    p.add_argument(
        "--slices",
        type=slices_arg,
        metavar="N",
        help=f"number of time slices, at most {MAX_SLICES} (default: the algorithm's)",
    )
    p.add_argument("--cutoff", type=float, metavar="X", help="cut-off ratio (default: the algorithm's)")
    p.add_argument("--advance", type=float, metavar="X", help="advance-commitment ratio (default: the algorithm's)")
    p.add_argument("--dispatch", choices=("early", "late"), help="dispatch policy (default: the algorithm's)")
    p.add_argument(
        "--arms",
        metavar="FILE.toml",
        help="run a portfolio: the arms of a TOML file ([arms.NAME] tables with algorithm = ... and "
        "settings or parameters; docs/portfolio.md) instead of --algorithms; each arm keeps its own "
        "settings, --budget applies to arms that set none",
    )
    p.add_argument(
        "--arm",
        action="append",
        default=[],
        metavar="NAME=ALGORITHM[:KEY=VALUE,...]",
        help="an arm on the command line, e.g. 2mpso-early=2mpso:dispatch=early (repeatable; added to --arms)",
    )
    p.add_argument(
        "--corpus",
        choices=tuple(CORPORA),
        help="run on a corpus of days instead of --instances, one run per day and arm unless --runs says "
        "otherwise: 'default' is the 21 benchmarks, 12 variants of each (resampled availability times, "
        "cut-offs 0.5-0.9, capacities scaled) and 42 generated days of 100-1,000 requests, 315 days; 'city' "
        "is those and 30 more generated days of 500 and 1,000 requests, 345 days; 'wide' is those and 6 "
        "generated days of 100-200 requests of each of 33 more sources (every layout, depot and demand "
        "distribution of 'instances generate' but the defaults), 543 days of 57 sources",
    )
    p.add_argument(
        "--below",
        type=positive_int_arg,
        metavar="N",
        help="run a portfolio only on its days of fewer than N requests (those of --corpus or --instances), "
        "e.g. to screen a candidate arm where the choice has room (benchmarks/arm_screen.py)",
    )
    _add_where_options(p)
    p.add_argument(
        "--store",
        default=DEFAULT_STORE,
        metavar="PATH",
        help=f"results store, created if missing in an existing folder (default: {DEFAULT_STORE}); "
        "runs it cannot take are kept in PATH.unsaved.jsonl, imported by the next run",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _register_summary(sub: argparse._SubParsersAction) -> None:
    """experiment summary: which runs, in which format, the gap plot."""
    s = sub.add_parser(
        "summary",
        help="statistics of the stored runs next to the paper's values",
        description=(
            "Per instance, algorithm and configuration: runs, min, mean, standard deviation, median "
            "and mean wall time of the total distance, the paper's min/avg (2MPSO, MEMSO), the static "
            "best-known value and the gap of the mean to it."
        ),
    )
    s.add_argument("--store", default=DEFAULT_STORE, metavar="PATH", help=f"results store (default: {DEFAULT_STORE})")
    s.add_argument(
        "--instances",
        default="all",
        metavar="all|NAME|FILE,...",
        help="only these instances (default: every stored one)",
    )
    s.add_argument(
        "--algorithms", default="all", metavar="all|NAME,...", help="only these algorithms (default: every stored one)"
    )
    s.add_argument(
        "--budget", type=budget_arg, metavar="N", help="only the runs of this budget (default: every budget)"
    )
    s.add_argument("--format", choices=("md", "csv", "latex"), default="md", help="table format (default: md)")
    s.add_argument(
        "--plot",
        metavar="FILE.png",
        help="also draw the gaps to the static best-known value, per instance and algorithm",
    )
    s.set_defaults(func=summary)


def _register_table3(sub: argparse._SubParsersAction) -> None:
    """experiment table3: the paper's grid, the store, where the tables go."""
    t = sub.add_parser(
        "table3",
        help="the paper's whole experiment: run what is missing, write Tables 2 and 3, accuracy, figures",
        description=(
            "Run the runs of the paper's grid the store lacks (MEMSO and 2MPSO at their published "
            "settings), then write into --out, from the store: Table 2 (computed features next to "
            "the paper's), Table 3 (min and average of both, Welch t-test significance, the "
            "leave-one-out choice, whether right, the gain, next to the paper's), as Markdown and "
            "LaTeX; hyperheuristic.md (accuracy, the Conclusions' improvements, ours and the "
            "paper's, and the fitted model next to Listing 1) with its tables in hyperheuristic.tex; "
            "and two figures (predicted vs observed ratio, gain per instance). "
            f"Leave-one-out needs {MIN_LOO} instances with runs of both algorithms; with fewer, the "
            "tables are written without the hyper-heuristic's columns."
        ),
    )
    t.add_argument(
        "--store",
        default=DEFAULT_STORE,
        metavar="PATH",
        help=f"results store, created if missing unless --no-run (default: {DEFAULT_STORE})",
    )
    t.add_argument(
        "--instances",
        default="all",
        metavar="all|NAME,...",
        help="benchmarks of the grid and the tables (default: all 21)",
    )
    t.add_argument(
        "--runs",
        type=parse_runs,
        default=None,
        metavar="N|ALG=N,...",
        help="runs per instance (default: the paper's, memso=30,2mpso=20)",
    )
    t.add_argument(
        "--budget",
        type=budget_arg,
        default=PAPER_BUDGET,
        metavar="N",
        help=f"fitness evaluations per run; the tables use the runs of this budget (default: {PAPER_BUDGET})",
    )
    _add_where_options(t)
    t.add_argument("--out", default="docs", metavar="DIR", help="where to write the files (default: docs)")
    t.add_argument("--no-run", action="store_true", help="run nothing: write from what is stored")
    t.add_argument(
        "--seed", type=seed_arg, default=0, metavar="N", help="seed of the gap statistic for the features (default: 0)"
    )
    t.add_argument("--no-progress", action="store_true", help="no progress bar")
    t.set_defaults(func=table3)


def _register_portfolio(sub: argparse._SubParsersAction) -> None:
    """experiment portfolio: the arms, the store, where the report goes."""
    t = sub.add_parser(
        "portfolio",
        help="the portfolio's report: every arm, the single best, the oracle, the selectors on held-out days",
        description=(
            "From the runs of a portfolio in the store ('experiment run --arms FILE --corpus default', '--corpus "
            "city' or '--corpus wide'), write portfolio.md into --out: every arm's sum of scores with its "
            "resources, the single best arm, the oracle, the step-AIC OLS selector (per arm, its ratio to the "
            "reference arm), random forests and pairwise forests, all on the same folds holding out every day of "
            "one source at a time, their captured share of the oracle's gain (overall and by size) and accuracy, "
            "and where each arm wins by size, dynamism and layout (one figure each), and runs.jsonl.gz beside it:"
            " the runs it is made from, without their routes ('experiment import' puts them into a store). "
            "Nothing is run."
        ),
    )
    _add_portfolio_source(t)
    t.add_argument(
        "--budget",
        type=budget_arg,
        metavar="N",
        help="the budget the runs were made with, for arms that set none (default: the algorithm's, 10^6)",
    )
    t.add_argument("--reference", metavar="ARM", help="the arm every ratio is taken to (default: the first arm)")
    t.add_argument("--out", default="docs", metavar="DIR", help="where to write the files (default: docs)")
    _add_inday_options(t)
    t.add_argument(
        "--controls",
        type=_intervals,
        default=[],
        metavar="K,...",
        help="decision intervals of in-day runs to show beside --every (40 with 40 slices: the policy decides "
        "once, at slice 0, i.e. the per-day choice at the members' shared settings); default: none",
    )
    t.add_argument(
        "--later",
        action="store_true",
        help="show too the in-day runs whose decisions after slice 0 use the forest on branching labels "
        "('experiment inday --later')",
    )
    t.set_defaults(func=portfolio)


def _add_portfolio_source(p: argparse.ArgumentParser) -> None:
    """--store, --arms and --arm: the store of a portfolio's runs and its arms."""
    p.add_argument("--store", default=DEFAULT_STORE, metavar="PATH", help=f"results store (default: {DEFAULT_STORE})")
    p.add_argument(
        "--arms",
        metavar="FILE.toml",
        help="the portfolio's arms (default: the paper's pair, 2mpso and memso at published settings)",
    )
    p.add_argument("--arm", action="append", default=[], metavar="NAME=ALGORITHM[:KEY=VALUE,...]", help="an arm more")


def _add_inday_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--members",
        default="",
        metavar="ARM,...",
        help="the arms the choice during the day switches among (at least two, of --arms; they share the first "
        "member's simulation settings); for 'experiment portfolio' the in-day section is left out without it",
    )
    p.add_argument(
        "--every",
        type=positive_int_arg,
        default=10,
        metavar="K",
        help="the in-day policy decides at every K-th slice and keeps its arm in between (default: 10)",
    )


def _intervals(text: str) -> list[int]:
    """``"40,20"`` -> ``[40, 20]``: decision intervals of in-day runs."""
    return [positive_int_arg(k) for k in _names(text)]


def _members(args: argparse.Namespace, arms: tuple) -> tuple:
    from ..experiments._arms import ArmsError

    by_name = {a.name: a for a in arms}
    names = _names(args.members.lower())
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise ArmsError(f"--members: {unknown[0]!r} is not an arm of the portfolio ({', '.join(by_name)})")
    if len(set(names)) < 2:
        raise ArmsError(f"--members: the choice during the day needs at least two different arms, got {args.members!r}")
    return tuple(by_name[n] for n in dict.fromkeys(names))


def _register_inday(sub: argparse._SubParsersAction) -> None:
    """experiment inday: the choice during the day on held-out days."""
    t = sub.add_parser(
        "inday",
        help="run the choice during the day (one arm per time slice) on held-out days into the store",
        description=(
            "For every --step-th stored day with runs of every member (key order), fit the per-day random forest "
            "(days weighted by score) on the days of the other sources, and play the day with the members, the "
            "arm of every --every-th slice chosen from the rest of the day's features; the members hand over "
            "through the plan. Runs are stored under the algorithm 'switch' and resumed like any grid; one "
            "process (the runs are sequential). 'experiment portfolio --members' reports them."
        ),
    )
    _add_portfolio_source(t)
    t.add_argument(
        "--budget",
        type=budget_arg,
        metavar="N",
        help="the budget of the members' runs in the store and of the in-day runs (default: 10^6)",
    )
    _add_inday_options(t)
    t.add_argument(
        "--step", type=positive_int_arg, default=3, metavar="K", help="run every K-th stored day (default: 3)"
    )
    t.add_argument("--seed", type=seed_arg, default=1, metavar="N", help="the seed of every in-day run (default: 1)")
    t.add_argument(
        "--later",
        action="store_true",
        help="decide after slice 0 by a random forest on the branching labels of the other sources' days "
        "('experiment branch' first) instead of the per-day forest",
    )
    t.set_defaults(func=inday)
    b = sub.add_parser(
        "branch",
        help="label decisions during the day by branching: play to slice s with the first member, finish with each",
        description=(
            "For every --step-th stored day (the days 'experiment inday' runs on) and the decision points "
            "10, 20 and 30: the first member plans the slices before the point and each other member the rest; "
            "the day's scores are the labels of 'experiment inday --later'. Runs are stored under the algorithm "
            "'switch' and resumed; the first member's own run is read from the store."
        ),
    )
    _add_portfolio_source(b)
    b.add_argument("--budget", type=budget_arg, metavar="N", help="the budget of the runs (default: 10^6)")
    b.add_argument(
        "--members",
        default="",
        metavar="ARM,...",
        help="the arms of the choice during the day, the first the one that plans before the decision point "
        "(default: every arm)",
    )
    b.add_argument(
        "--step", type=positive_int_arg, default=3, metavar="K", help="label every K-th stored day (default: 3)"
    )
    b.add_argument("--seed", type=seed_arg, default=1, metavar="N", help="the seed of every branch (default: 1)")
    b.set_defaults(func=branch)


def inday(args: argparse.Namespace) -> int:
    """Run the in-day choice on the held-out days the store lacks."""
    from ..experiments._arms import arms_from
    from ..experiments._inday import InDay, run_in_day

    arms = arms_from(args.arms, args.arm)
    members = _members(args, arms) if args.members else arms
    if not check_store(args.store):
        raise StoreError(f"{printable(args.store)}: no such results store")
    spec = InDay(members, args.every, args.budget, later=args.later)
    done, skipped = run_in_day(args.store, spec, step=args.step, seed=args.seed, progress=print)
    print(f"{done} in-day runs stored, {skipped} already there ({printable(args.store)})")
    return 0


def branch(args: argparse.Namespace) -> int:
    """Run the branches the store lacks."""
    from ..experiments._arms import arms_from
    from ..experiments._branching import run_branches
    from ..experiments._inday import InDay

    arms = arms_from(args.arms, args.arm)
    members = _members(args, arms) if args.members else arms
    if not check_store(args.store):
        raise StoreError(f"{printable(args.store)}: no such results store")
    spec = InDay(members, budget=args.budget)
    done, skipped = run_branches(args.store, spec, step=args.step, seed=args.seed, progress=print)
    print(f"{done} branches stored, {skipped} already there ({printable(args.store)})")
    return 0


def portfolio(args: argparse.Namespace) -> int:
    """Build the report from the store and write it."""
    from ..experiments._arms import arms_from
    from ..experiments._portfolio_report import build, write

    arms = arms_from(args.arms, args.arm)
    if not check_store(args.store):
        raise StoreError(f"{printable(args.store)}: no such results store")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise HyperdvrpError(f"--out {out}: exists and is not a directory")
    report = build(
        args.store,
        arms,
        budget=args.budget,
        reference=args.reference,
        arms_file=args.arms,
        out=args.out,
    )
    extra: list[str] = []
    figures: dict = {}
    if args.members:
        from ..experiments._inday import FIGURE, InDay, compare_in_day, figure_values, section
        from ..plotting._choices import plot_choices

        members = _members(args, arms)
        others = [InDay(members, k, args.budget) for k in args.controls]
        if args.later:
            others.append(InDay(members, args.every, args.budget, later=True))
        comparison = compare_in_day(report, args.store, InDay(members, args.every, args.budget), others)
        if comparison is None:
            raise HyperdvrpError(
                f"{printable(args.store)}: no in-day runs of {args.members} every {args.every} slices at this "
                "budget on the report's days; run 'experiment inday' first"
            )
        extra = section(comparison)
        figures = {FIGURE: lambda path: plot_choices(figure_values(comparison), path)}
    for path in write(report, out, extra, figures):
        print(f"wrote {path}")
    sums = report.sums()
    sbs = sums[report.single_best()]
    print(
        f"{len(report.days)} days; single best {report.single_best()} {sbs:,.1f}; oracle {report.oracle():,.1f} "
        f"({100 * (report.oracle() - sbs) / sbs:+.2f}%)"
    )
    for name in report.choices:
        print(f"{name}: {report.chosen_sum(name):,.1f} ({100 * (report.chosen_sum(name) - sbs) / sbs:+.2f}%)")
    return 0


def _interrupted(done: ExperimentReport, store: str) -> int:
    """Say on Ctrl-C how many runs are stored (and kept aside) and how to resume; exit status 130."""
    print(
        f"hyperdvrp: interrupted: {done.stored} runs stored by this command, "
        f"{done.stored + done.skipped + done.duplicates} of {done.planned} planned now in "
        f"{printable(store)}"
        + (f" ({done.unsaved} kept in {printable(done.side_file)})" if done.unsaved else "")
        + "; run the same command again to resume",
        file=sys.stderr,
    )
    return 130


def run(args: argparse.Namespace) -> int:
    """Plan the grid (checking every name), then run what the store lacks."""
    from ..experiments._runner import ExperimentInterrupted, run_experiment

    if args.scheduler is not None:
        check_scheduler_address(args.scheduler)
    specs = _portfolio_specs(args) if args.arms or args.arm or args.corpus else _grid_specs(args)
    try:
        report = run_experiment(
            specs,
            args.store,
            workers=args.workers,
            scheduler=args.scheduler,
            connect_timeout=args.connect_timeout,
            progress=not args.no_progress,
        )
    except ExperimentInterrupted as stop:
        return _interrupted(stop.report, args.store)
    print(printable(report.summary(args.store)))
    if report.unsaved:
        print(
            f"hyperdvrp: note: {report.unsaved} finished runs could not be written to {printable(args.store)}; "
            f"they are kept in {printable(report.side_file)}, which the next 'experiment run' on this store "
            "imports",
            file=sys.stderr,
        )
    if report.failures and args.no_progress:
        for spec, why in report.failures:
            print(f"failed: {printable(spec)}: {printable(why)}", file=sys.stderr)
    return 1 if report.failures or report.unsaved else 0


def _grid_specs(args: argparse.Namespace) -> list:
    """The runs of the grid of --instances x --algorithms."""
    from ..experiments._runner import plan_grid

    if args.below is not None:
        raise HyperdvrpError("--below chooses a portfolio's days: give it with --corpus, --arms or --arm")
    instances = BENCHMARKS if args.instances.strip().lower() == "all" else _names(args.instances)
    algorithms = [name.lower() for name in _names(args.algorithms)]
    return plan_grid(
        instances,
        algorithms,
        args.runs,
        seed_start=args.seed_start,
        params=grid_params(args.param, algorithms),
        budget=args.budget,
        slices=args.slices,
        cutoff=args.cutoff,
        advance=args.advance,
        dispatch=args.dispatch,
    )


def _portfolio_specs(args: argparse.Namespace) -> list:
    """The runs of a portfolio of arms on the corpus (or on --instances: benchmarks or day keys)."""
    from ..experiments._arms import ArmsError, arms_from
    from ..experiments._corpus import corpus, days_below, parse_day
    from ..experiments._portfolio import plan_portfolio

    stray = [f"--{k}" for k in ("slices", "cutoff", "advance", "dispatch", "param") if getattr(args, k)]
    if stray:
        raise ArmsError(f"{', '.join(stray)} cannot be given with a portfolio: set them per arm (--arms, --arm)")
    arms = arms_from(args.arms, args.arm)
    if args.corpus:
        days = corpus(args.corpus)
    else:
        names = BENCHMARKS if args.instances.strip().lower() == "all" else _names(args.instances)
        days = [parse_day(name) for name in names]
    days = days_below(days, args.below)
    if args.below is not None and not days:
        raise ArmsError(f"--below {args.below}: no day to run has fewer than {args.below} requests")
    runs = args.runs if args.runs is not None else (1 if args.corpus else None)
    return plan_portfolio(days, arms, runs, seed_start=args.seed_start, budget=args.budget)


def _only(runs: list, field: str, text: str, store: str) -> list:
    """The runs whose ``field`` (instance or algorithm) is one named in ``text`` ("all": every run).

    Instance files are named as the store keys them, by absolute path; a name
    the store has no run of is an error that lists what it has.
    """
    if text.strip().lower() == "all":
        return runs
    names = _names(text)
    if field == "algorithm":
        wanted = [n.lower() for n in names]
    else:
        wanted = [_stored_name(n) for n in names]
    stored = list(dict.fromkeys(getattr(r, field) for r in runs))
    absent = [n for n in wanted if n not in stored]
    if absent:
        raise StoreError(
            f"--{field}s: the store {store} holds no runs of {', '.join(absent)}; it holds {', '.join(stored)}"
        )
    return [r for r in runs if getattr(r, field) in wanted]


def check_scheduler_address(address: str) -> None:
    """Refuse, before any work, an address the command line can never reach (only tcp:// can)."""
    from ..experiments._runner import _check_address

    if _check_address(address, inproc=True) is None:
        raise HyperdvrpError(
            f"--scheduler {printable(address)}: an inproc:// address names a scheduler inside "
            "another Python process; use the scheduler's tcp://HOST:PORT"
        )


def _stored_name(name: str) -> str:
    """The key a run of ``name`` is stored under; a file that is gone is named by its absolute path."""
    try:
        return instance_key(name)
    except UnknownInstanceError:
        return str(Path(name).absolute()) if "/" in name else name


def summary(args: argparse.Namespace) -> int:
    """Print the summary table; with ``--plot``, draw the figure too."""
    from ..experiments._report import SUMMARY_COLUMNS, gap_series, render_table, summary_rows
    from ..plotting import plot_gaps

    plot = Outputs([args.store]).figure("--plot", args.plot)
    with ResultsStore(args.store, create=False) as store:
        runs = store.runs(budget=args.budget)
        bad = store.bad_rows
    if bad:
        shown = ", ".join(f"{run_id} ({why})" for run_id, why in bad[:10]) + (" ..." if len(bad) > 10 else "")
        print(
            f"hyperdvrp: note: {len(bad)} damaged rows of {printable(args.store)} are left out of the summary; "
            f"run ids: {shown}",
            file=sys.stderr,
        )
    if not runs:
        raise StoreError(
            f"the store {args.store} holds no runs yet"
            + (f" at budget {args.budget}" if args.budget is not None else "")
        )
    runs = _only(runs, "instance", args.instances, args.store)
    runs = _only(runs, "algorithm", args.algorithms, args.store)
    table = render_table(summary_rows(runs), SUMMARY_COLUMNS, args.format)
    sys.stdout.write("\n".join(printable(line) for line in table.split("\n")))  # file names may hold escapes
    if plot:
        try:
            plot_gaps(*gap_series(runs), plot.path)
        except OSError as exc:
            raise HyperdvrpError(f"cannot write {plot}: {exc.strerror or exc}") from None
        note = " (replaced the previous one)" if plot.replaces else ""
        print(f"wrote {plot}{note}", file=sys.stderr)
    return 0


def table3(args: argparse.Namespace) -> int:
    """Run the missing runs (unless ``--no-run``), then write the tables, the summary and the figures."""
    from ..experiments import _table3 as t3
    from ..experiments._table3_render import write

    if args.scheduler is not None:
        check_scheduler_address(args.scheduler)
    instances = list(BENCHMARKS) if args.instances.strip().lower() == "all" else _names(args.instances)
    unknown = [n for n in instances if n not in BENCHMARKS]
    if unknown:
        raise UnknownInstanceError(f"unknown instance {unknown[0]!r}; choose from {', '.join(BENCHMARKS)} (or 'all')")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise HyperdvrpError(f"--out {out}: exists and is not a directory")
    failures = 0
    if args.no_run:
        check_store(args.store)  # a foreign file is refused by name, a missing one below
    else:
        from ..experiments._runner import ExperimentInterrupted

        try:
            report = t3.run_missing(
                args.store,
                instances,
                args.runs,
                args.budget,
                workers=args.workers,
                scheduler=args.scheduler,
                connect_timeout=args.connect_timeout,
                progress=not args.no_progress,
            )
        except ExperimentInterrupted as stop:
            return _interrupted(stop.report, args.store)
        failures = len(report.failures) + report.unsaved
        print(printable(report.summary(args.store)))
        if report.failures and args.no_progress:
            for spec, why in report.failures:
                print(f"failed: {spec}: {why}", file=sys.stderr)
    result = t3.build(args.store, instances, args.budget, random_state=args.seed)
    for text in result.notes:
        print(f"hyperdvrp: note: {text}", file=sys.stderr)
    for path in write(result, out):
        print(f"wrote {path}")
    loo = result.loo
    if loo is not None:
        right = sum(r.correct for r in loo.rows)
        line = f"leave-one-out accuracy {loo.accuracy:.0%} ({right} of {len(loo.rows)})"
        if loo.accuracy_significant is not None:
            right_sig = sum(r.correct for r in loo.rows if r.significant)
            line += f", {loo.accuracy_significant:.0%} on significant cases ({right_sig} of {loo.n_significant})"
        (k, n), (k_sig, n_sig) = t3.PAPER_ACCURACY["overall"], t3.PAPER_ACCURACY["significant"]
        print(f"{line} (the paper: {k / n:.0%} ({k} of {n}), {k_sig / n_sig:.0%} ({k_sig} of {n_sig}))")
    return 1 if failures else 0
