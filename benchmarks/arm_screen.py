"""Candidate arms against a portfolio's arm, run for run: is one worth a portfolio's full runs?

    hyperdvrp experiment import docs/portfolio_city/runs.jsonl.gz --store STORE
    hyperdvrp experiment run --arms benchmarks/screen_city_memso.toml --corpus city --below 500 --store STORE
    python benchmarks/arm_screen.py --arms benchmarks/portfolio_city.toml --store STORE --budget 1000000 \
        --against memso --candidates benchmarks/screen_city_memso.toml --below 500

A full portfolio page costs every arm three runs on every day. A screen runs a candidate once on
the days where it has to win, and compares each of its runs with the run of the same seed of the
arm it would replace or join (``--against``), on the days both have: the change of the sum of
scores, the mean of the per-day ratios with its standard error, and on how many days the
candidate is lower (``--runs N`` compares the first N seeds of each, day by day as their means;
a candidate with fewer runs is left out).  Not their wall times: runs made at different times
saw different loads, and ``benchmarks/hgs_wall_time.py`` times two arms one after the other on
each day.  A score is the report's: the total distance plus twice the depot distance of every
rejected request.  ``benchmarks/portfolio_whatif.py`` says how much better an arm must be to
move the selectors; with one seed the standard error says whether a screen can see that much.
With ``--doc FILE`` the table goes into section ``screen AGAINST`` of that page (``screen
AGAINST below N`` with ``--below N``, ``... runs N`` with ``--runs N``).
"""

from __future__ import annotations

import argparse
import math
import statistics
from pathlib import Path

from _docs import markdown_table, replace_section
from portfolio_learning_curve import _positive

from hyperdvrp.core._errors import HyperdvrpError
from hyperdvrp.experiments._arms import arms_from
from hyperdvrp.experiments._corpus import days_below
from hyperdvrp.experiments._portfolio import portfolio_scores
from hyperdvrp.experiments._portfolio_report import store_days

HEADER = (
    "candidate",
    "days",
    "sum vs the arm [%]",
    "mean per-day ratio [%] (SE)",
    "days lower",
)


def screen(store: str, days: list, against, candidate, budget: int | None, runs: int) -> list[str] | None:
    """The candidate's row against ``against`` on the days both have ``runs`` runs of; ``None`` if none."""
    scored = [
        d
        for d in portfolio_scores(store, days, [against, candidate], runs=runs, budget=budget)
        if min(len(s) for s in d.scores.values()) == runs
    ]
    if not scored:
        return None
    a = [d.mean(against.name) for d in scored]
    c = [d.mean(candidate.name) for d in scored]
    ratios = [100.0 * (y / x - 1.0) for x, y in zip(a, c, strict=True)]
    se = statistics.stdev(ratios) / math.sqrt(len(ratios)) if len(ratios) > 1 else math.nan
    return [
        f"{candidate.name}: {candidate.describe()}",
        str(len(scored)),
        f"{100.0 * (math.fsum(c) / math.fsum(a) - 1.0):+.2f}",
        f"{statistics.fmean(ratios):+.2f} ({se:.2f})",
        f"{sum(y < x for x, y in zip(a, c, strict=True))} of {len(scored)}",
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arms", required=True, metavar="FILE.toml", help="the portfolio's arms file")
    ap.add_argument("--store", required=True, metavar="PATH", help="a results store with both arms' runs")
    ap.add_argument("--budget", type=int, help="the budget the runs were made with, for arms that set none")
    ap.add_argument("--against", required=True, metavar="ARM", help="the portfolio's arm to compare with")
    ap.add_argument("--candidates", metavar="FILE.toml", help="an arms file of the candidates, one row each")
    ap.add_argument(
        "--candidate",
        action="append",
        default=[],
        metavar="NAME=ALGORITHM[:KEY=VALUE,...]",
        help="a candidate arm, as 'experiment run --arm' takes it (repeatable; after those of --candidates)",
    )
    ap.add_argument("--below", type=_positive, metavar="N", help="only the stored days of fewer than N requests")
    ap.add_argument("--runs", type=_positive, default=1, help="compare the first N seeds of each; default: 1")
    ap.add_argument(
        "--doc", type=Path, metavar="FILE", help="write the table into section 'screen AGAINST[ below N][ runs N]'"
    )
    args = ap.parse_args()

    try:
        arms = {a.name: a for a in arms_from(args.arms, [])}
        candidates = list(arms_from(args.candidates, args.candidate)) if args.candidates or args.candidate else []
    except HyperdvrpError as exc:
        ap.error(str(exc))
    if not candidates:
        ap.error("no candidate: give --candidates FILE.toml or --candidate NAME=ALGORITHM[:KEY=VALUE,...]")
    if args.against not in arms:
        ap.error(f"--against {args.against!r} is not an arm of {args.arms} ({', '.join(arms)})")
    days = days_below(store_days(args.store), args.below)
    rows, lacking = [], []
    for candidate in candidates:
        found = screen(args.store, days, arms[args.against], candidate, args.budget, args.runs)
        if found is None:
            lacking.append(candidate.name)
            continue
        rows.append(found)
        print(found, flush=True)
    if not rows:
        ap.error(f"{args.store} has no day with {args.runs} runs of {args.against} and of any candidate")
    where = f"the stored days under {args.below} requests" if args.below is not None else "every stored day"
    seeds = "seed 1" if args.runs == 1 else f"the mean of seeds 1-{args.runs}"
    head = f"Against {args.against}, {arms[args.against].describe()}: {seeds} of each, on {where} with both" + (
        f"; {', '.join(lacking)}: no day with {args.runs} runs" if lacking else ""
    )
    table = markdown_table(HEADER, rows)
    print(table)
    if args.doc:
        name = f"screen {args.against}" + (f" below {args.below}" if args.below is not None else "")
        name += f" runs {args.runs}" if args.runs > 1 else ""
        replace_section(args.doc, name, f"{head}.\n\n{table}")
        print(f"wrote {args.doc}")


if __name__ == "__main__":
    main()
