"""Learning curves of a portfolio's selectors: would more training days per source, or more sources, pay?

    python benchmarks/portfolio_learning_curve.py --arms benchmarks/portfolio_city.toml --store STORE --below 500

The folds are the report's (``hyperdvrp experiment portfolio``): every day of one
source held out at a time, every held-out day chosen and scored.  Only the
training side of each fold shrinks, in one of two ways:

- ``days``: a random ``fraction`` of the days of every training source (at least one),
  so there are fewer days per source and as many sources;
- ``sources``: a random ``fraction`` of the training sources, with all their days.

Each fraction is drawn ``--repeats`` times, draw ``k`` fitting forests with
``random_state=k`` (so at fraction 1 the spread is the forests' own); the script prints per selector
and fraction the mean and spread of the sum of mean scores against the single best
arm in hindsight, the share of the oracle's gain captured and the accuracy, as the
report computes them.  A curve still falling at fraction 1 says that more data of
that kind would move the selector; a flat one says it would not.  With
``--doc FILE`` each selector's table goes into the section ``learning-curve SELECTOR`` of that
page.
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import numpy as np
from _docs import markdown_table, replace_section

from hyperdvrp.experiments._arms import arms_from
from hyperdvrp.experiments._corpus import days_below
from hyperdvrp.experiments._portfolio_report import (
    CANDIDATES,
    ORACLE,
    PortfolioReport,
    Training,
    store_days,
    training,
)
from hyperdvrp.selection._choice import SELECTORS, ratio_arrays


def _training_rows(groups: np.ndarray, held_out: str, fraction: float, by: str, rng: np.random.Generator) -> np.ndarray:
    """The rows a fold trains on: the other sources' days, shrunk to ``fraction`` ``by`` days or sources."""
    others = sorted(set(groups) - {held_out})
    if by == "sources":
        keep = rng.choice(others, size=max(1, round(fraction * len(others))), replace=False)
        return np.flatnonzero(np.isin(groups, keep))
    rows: list[np.intp] = []
    for source in others:
        idx = np.flatnonzero(groups == source)
        rows.extend(rng.choice(idx, size=max(1, round(fraction * len(idx))), replace=False))
    return np.sort(np.array(rows))


def fold_choice(
    selector: str,
    draw: int,
    X: np.ndarray,
    Y: np.ndarray,
    w: np.ndarray,
    train: np.ndarray,
    test: np.ndarray,
    names: list[str],
) -> np.ndarray:
    """The arms ``selector`` chooses for the rows ``test``, fitted on the rows ``train``; forests seeded ``draw``."""
    model = SELECTORS[selector]()
    if hasattr(model, "random_state"):
        model.random_state = draw
    return model.fit(X[train], Y[train], names, CANDIDATES, weights=w[train]).predict(X[test])


def choices(
    t: Training, names: list[str], selector: str, fraction: float, by: str, rng: np.random.Generator, draw: int
) -> tuple[dict[str, str], float]:
    """Held-out choices of ``selector`` trained on shrunk folds, and the mean number of training days per fold.

    A forest's ``random_state`` is the ``draw``, so that at fraction 1 the draws show the forests' own spread.
    """
    days, X, Y, g, w = ratio_arrays(t.features, t.means, t.groups, names, names[0], CANDIDATES)
    out, sizes = {}, []
    for source in sorted(set(g)):
        test = np.flatnonzero(g == source)
        train = _training_rows(g, source, fraction, by, rng)
        sizes.append(len(train))
        chosen = fold_choice(selector, draw, X, Y, w, train, test, names)
        out.update({days[i]: names[int(j)] for i, j in zip(test, chosen, strict=True)})
    return out, statistics.fmean(sizes)


def _spread(values: list[float], fmt: str) -> str:
    if len(values) == 1:
        return format(values[0], fmt)
    return f"{format(statistics.fmean(values), fmt)} ({format(min(values), fmt)} to {format(max(values), fmt)})"


def _figures(report: PortfolioReport, pick: dict[str, str]) -> tuple[float, float, float]:
    """A choice's sum against the single best [%], its share of the oracle's gain [%] and its accuracy [%]."""
    report.choices["draw"] = pick
    right, of = report.accuracy("draw")
    return report.vs_single_best(pick), 100 * (report.captured("draw") or 0.0), 100 * right / of


HEADER = (
    "training shrunk by",
    "fraction",
    "training days per fold",
    "sum vs single best [%]",
    "oracle's gain captured [%]",
    "accuracy [%]",
)


def curve(
    report: PortfolioReport, t: Training, selector: str, fractions: list[float], by: list[str], repeats: int, seed: int
) -> list[list[str]]:
    """The rows of one selector's table: all training days, then each way of shrinking them at each fraction."""
    names = report.names
    rows = []
    for how, fraction in [("all", 1.0)] + [(how, f) for how in by for f in fractions]:
        rng = np.random.default_rng([seed, round(1000 * fraction), how == "sources"])
        draws, sizes = [], []
        for draw in range(repeats):
            pick, size = choices(t, names, selector, fraction, "sources" if how == "sources" else "days", rng, draw)
            draws.append(_figures(report, pick))
            sizes.append(size)
        pct, share, acc = (list(col) for col in zip(*draws))
        rows.append([how, f"{fraction:g}", f"{statistics.fmean(sizes):.0f}", _spread(pct, "+.2f"),
                     _spread(share, ".0f"), _spread(acc, ".0f")])  # fmt: skip
        print(selector, rows[-1], flush=True)
    return rows


def _positive(text: str) -> int:
    """A positive integer option, or argparse's one-line error."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def portfolio_parser(description: str) -> argparse.ArgumentParser:
    """The options every script on a portfolio's selectors has: the arms, the store, the runs, the selectors."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--arms", required=True, metavar="FILE.toml", help="the portfolio's arms file")
    ap.add_argument("--store", required=True, metavar="PATH", help="the results store of the portfolio's runs")
    ap.add_argument("--budget", type=int, help="the budget the runs were made with, for arms that set none")
    ap.add_argument("--selectors", default="forest,pairwise", help=f"of {', '.join(SELECTORS)}; default: %(default)s")
    ap.add_argument(
        "--runs", type=_positive, metavar="N", help="only the first N runs of each day and arm; default: all"
    )
    return ap


def stored_report(args: argparse.Namespace) -> tuple[Training, PortfolioReport]:
    """The training days of ``args.store`` (fewer than ``args.below`` requests if given) and a report on them."""
    arms = arms_from(args.arms, [])
    days = days_below(store_days(args.store), args.below)
    t = training(args.store, arms, budget=args.budget, days=days, runs=args.runs)
    return t, PortfolioReport(tuple(arms), arms[0].name, t.scores, t.features, {}, args.budget, args.store)


def main() -> None:
    ap = portfolio_parser(__doc__.splitlines()[0])
    ap.add_argument("--fractions", default="0.25,0.5,0.75", help="training fractions below 1; default: %(default)s")
    ap.add_argument("--by", default="days,sources", help="how the training side shrinks: days, sources or both")
    ap.add_argument("--repeats", type=_positive, default=3, help="draws per fraction; default: %(default)s")
    ap.add_argument("--seed", type=int, default=0, help="seed of the draws; default: %(default)s")
    ap.add_argument("--below", type=_positive, metavar="N", help="only the stored days of fewer than N requests")
    ap.add_argument("--doc", type=Path, help="write each table into section 'learning-curve SELECTOR' of this page")
    args = ap.parse_args()

    t, report = stored_report(args)
    runs = sorted({len(s) for d in t.scores for s in d.scores.values()})
    head = (
        f"{len(t.scores)} days of {len(set(t.groups.values()))} sources, runs per day and arm: "
        f"{', '.join(map(str, runs))}; single best by the sum: {report.single_best()}; "
        f"oracle {report.vs_single_best(ORACLE):+.2f}%"
    )
    print(head, flush=True)
    fractions = [float(f) for f in args.fractions.split(",")]
    for selector in args.selectors.split(","):
        rows = curve(report, t, selector, fractions, args.by.split(","), args.repeats, args.seed)
        if args.doc:
            table = markdown_table(HEADER, rows)
            replace_section(args.doc, f"learning-curve {selector}", f"{SELECTORS[selector]().name}; {head}.\n\n{table}")
            print(f"wrote {args.doc}")


if __name__ == "__main__":
    main()
