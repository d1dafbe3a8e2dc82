"""What limits a portfolio's selectors: the noise of the labels they learn from, or the sources held out?

    python benchmarks/portfolio_limits.py --arms benchmarks/portfolio_city.toml --store STORE --below 500

Every row chooses every day once, held out, and scores the choice as the report does
(``hyperdvrp experiment portfolio``): on the mean of all the day's stored runs.  The rows differ
in what the selector learns from:

- ``labels``: each training day's scores are the mean of its first ``j`` runs only, on the
  report's folds (every day of one source held out at a time).  If fewer runs hardly move the
  choice, more runs per day and arm would not move it either.  Where the figures head with more
  runs is extrapolated as ``G + c / j`` (a mean of ``j`` runs has ``1 / j`` of a run's variance)
  through the two largest ``j``.
- ``folds of days``: the days are dealt at random into as many folds as there are sources, so a
  held-out day's source (its benchmark's other variants, its layout's other days) is trained on.
  How much more this captures than the report's folds bounds what more days of the same
  sources could teach; what it still misses, the morning's features do not tell the arms apart.

Each row is drawn ``--repeats`` times, draw ``k`` with the forests' ``random_state=k`` (and, for
the folds of days, the ``k``-th deal), so the spread is the forests' own.  With ``--doc FILE``
each selector's table goes into the section ``limits SELECTOR`` of that page (``limits SELECTOR
below N`` with ``--below N``).
"""

from __future__ import annotations

import statistics
from pathlib import Path

import numpy as np
from _docs import markdown_table, replace_section
from portfolio_learning_curve import _figures, _positive, _spread, fold_choice, portfolio_parser, stored_report

from hyperdvrp.experiments._portfolio_report import (
    CANDIDATES,
    ORACLE,
    PortfolioReport,
    Training,
    _in_inverse_runs,
)
from hyperdvrp.selection._choice import SELECTORS, ratio_arrays

HEADER = (
    "selector learns from",
    "folds",
    "sum vs single best [%]",
    "oracle's gain captured [%]",
    "accuracy [%]",
)


def labels(t: Training, runs: int) -> dict[str, dict[str, float]]:
    """Every day's score under every arm, the mean of its first ``runs`` runs only."""
    return {d.day.key: {a: statistics.fmean(s[:runs]) for a, s in d.scores.items()} for d in t.scores}


def day_folds(t: Training, draw: int) -> dict[str, str]:
    """The days dealt at random into as many folds as ``t`` has sources, the ``draw``-th deal."""
    keys = sorted(t.groups)
    k = len(set(t.groups.values()))
    order = np.random.default_rng(draw).permutation(len(keys))
    return {keys[i]: f"fold {n % k}" for n, i in enumerate(order)}


def held_out(
    t: Training,
    names: list[str],
    selector: str,
    means: dict[str, dict[str, float]],
    folds: dict[str, str],
    draw: int,
) -> dict[str, str]:
    """Every day's choice by ``selector`` fitted on the other folds' days, with their scores ``means``."""
    days, X, Y, g, w = ratio_arrays(t.features, means, folds, names, names[0], CANDIDATES)
    out = {}
    for fold in sorted(set(g)):
        test, train = np.flatnonzero(g == fold), np.flatnonzero(g != fold)
        chosen = fold_choice(selector, draw, X, Y, w, train, test, names)
        out.update({days[i]: names[int(j)] for i, j in zip(test, chosen, strict=True)})
    return out


def rows(report: PortfolioReport, t: Training, selector: str, repeats: int) -> list[list[str]]:
    """One selector's table: labels from all runs, from fewer runs, and folds that keep the sources."""
    names = report.names
    most = min(len(s) for d in t.scores for s in d.scores.values())
    settings = [(f"mean of {j} run{'s' * (j > 1)}", j, False) for j in range(most, 0, -1)]
    settings.append((f"mean of {most} run{'s' * (most > 1)}", most, True))
    out, means = [], {}
    for label, j, by_days in settings:
        draws, means_j = [], labels(t, j)
        for draw in range(repeats):
            folds = day_folds(t, draw) if by_days else t.groups
            draws.append(_figures(report, held_out(t, names, selector, means_j, folds, draw)))
        pct, share, acc = (list(col) for col in zip(*draws))
        where = "of days (a day's source is trained on)" if by_days else "of sources (the report's)"
        out.append([label, where, _spread(pct, "+.2f"), _spread(share, ".0f"), _spread(acc, ".0f")])
        means[j, by_days] = (statistics.fmean(pct), statistics.fmean(share))
        print(selector, out[-1], flush=True)
    if most > 1:
        pct_, share_ = (
            _in_inverse_runs(most - 1, means[most - 1, False][i], most, means[most, False][i]) for i in (0, 1)
        )
        label = f"infinitely many runs (G + c / j through j = {most - 1}, {most})"
        out.insert(0, [label, "of sources (the report's)", f"{pct_:+.2f}", f"{share_:.0f}", "-"])
    return out


def main() -> None:
    ap = portfolio_parser(__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=_positive, default=3, help="draws per row; default: %(default)s")
    ap.add_argument("--below", type=_positive, metavar="N", help="only the stored days of fewer than N requests")
    ap.add_argument("--doc", type=Path, help="write each table into section 'limits SELECTOR[ below N]' of this page")
    args = ap.parse_args()

    t, report = stored_report(args)
    head = (
        f"{len(t.scores)} days of {len(set(t.groups.values()))} sources, scored on the mean of their runs; "
        f"single best by the sum: {report.single_best()}; oracle {report.vs_single_best(ORACLE):+.2f}%"
    )
    print(head, flush=True)
    for selector in args.selectors.split(","):
        table = markdown_table(HEADER, rows(report, t, selector, args.repeats))
        if args.doc:
            name = f"limits {selector}" + (f" below {args.below}" if args.below is not None else "")
            replace_section(args.doc, name, f"{SELECTORS[selector]().name}; {head}.\n\n{table}")
            print(f"wrote {args.doc}")


if __name__ == "__main__":
    main()
