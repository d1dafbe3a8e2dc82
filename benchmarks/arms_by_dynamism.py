"""Each arm's sum of mean scores against a reference arm's, by the days' degree of dynamism and size.

    python benchmarks/arms_by_dynamism.py --arms benchmarks/portfolio_large_days.toml --store STORE \\
        --reference 2mpso-city --doc docs/algorithms/twompso.md

The days are the store's days with runs of every arm (as on the portfolio page); a day's score under
an arm is the mean over its runs (the page's score: distance plus the rejected requests' penalty).
Each cell is ``100 (sum of the arm / sum of the reference - 1)`` over the days of its column, and the
days on which the arm's mean is below the reference's.  The degree of dynamism is hindsight (the
share of requests revealed during the day): the report's grouping, never a selector's input.  With
``--doc FILE`` the table goes into the section ``arms-by-dynamism`` of that page.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from _docs import markdown_table, replace_section

from hyperdvrp.experiments._arms import arms_from
from hyperdvrp.experiments._corpus import load_day
from hyperdvrp.experiments._portfolio import DayScores, portfolio_scores
from hyperdvrp.experiments._portfolio_report import _GROUPS, _group, store_days


def columns(scores: list[DayScores]) -> dict[str, list[DayScores]]:
    """The days by degree of dynamism, then by size, then all of them."""
    out: dict[str, list[DayScores]] = {}
    for d in sorted(scores, key=lambda d: _GROUPS["dynamism"].index(_group(d.day, "dynamism"))):
        out.setdefault(f"dynamism {_group(d.day, 'dynamism')}", []).append(d)
    for d in sorted(scores, key=lambda d: load_day(d.day.key).n_requests):
        out.setdefault(f"{load_day(d.day.key).n_requests} requests", []).append(d)
    out["all"] = scores
    return out


def cell(days: list[DayScores], arm: str, reference: str) -> str:
    ours, theirs = sum(d.mean(arm) for d in days), sum(d.mean(reference) for d in days)
    below = sum(d.mean(arm) < d.mean(reference) for d in days)
    return f"{100 * (ours / theirs - 1):+.2f} ({below} of {len(days)})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arms", required=True, metavar="FILE.toml", help="the portfolio's arms file")
    ap.add_argument("--store", required=True, metavar="PATH", help="the results store of the portfolio's runs")
    ap.add_argument("--reference", metavar="ARM", help="the arm the others are set against; default: the first")
    ap.add_argument("--budget", type=int, help="the budget the runs were made with, for arms that set none")
    ap.add_argument("--doc", type=Path, help="write the table into section 'arms-by-dynamism' of this page")
    args = ap.parse_args()

    arms = arms_from(args.arms, [])
    names = [a.name for a in arms]
    reference = args.reference or names[0]
    if reference not in names:
        raise SystemExit(f"--reference {reference!r} is no arm of {args.arms}; the arms are {', '.join(names)}")
    scores = portfolio_scores(args.store, store_days(args.store), arms, budget=args.budget)
    if not scores:
        raise SystemExit(f"{args.store}: no day has runs of every arm of {args.arms}")
    cols = columns(scores)
    runs = sorted({len(s) for d in scores for s in d.scores.values()})
    rows = [[a, *(cell(days, a, reference) for days in cols.values())] for a in names if a != reference]
    body = (
        f"Sum of mean scores against `{reference}` [%] (days below it), {len(scores)} days, "
        f"{'-'.join(map(str, dict.fromkeys([runs[0], runs[-1]])))} runs per day and arm "
        f"(`benchmarks/arms_by_dynamism.py`):\n\n" + markdown_table(["arm", *cols], rows)
    )
    print(body)
    if args.doc:
        replace_section(args.doc, "arms-by-dynamism", body)


if __name__ == "__main__":
    main()
