"""What more sources are worth to a portfolio's selectors, on the days they already chose.

    python benchmarks/portfolio_more_sources.py --arms benchmarks/portfolio_city.toml --store STORE \\
        --base city --more wide --runs 1

The folds are the report's (``hyperdvrp experiment portfolio``): every day of one source held out
at a time.  Each fold is fitted twice: on the other sources of the ``--base`` corpus only, and on
the other sources of the ``--more`` corpus, which has the base's and more.  The base corpus's days
are scored either way, so the difference is what the added sources teach about days the selector
already had to choose; the ``--more`` corpus's days, chosen by the second fit, are its report's
figures.  Each fit is drawn ``--repeats`` times, draw ``k`` with the forests' ``random_state=k``, so
the spread is the forests' own.  With ``--doc FILE`` each selector's table goes into the section
``more-sources SELECTOR`` of that page.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from _docs import markdown_table, replace_section
from portfolio_learning_curve import _figures, _positive, _spread, fold_choice, portfolio_parser

from hyperdvrp.experiments._arms import arms_from
from hyperdvrp.experiments._corpus import corpus
from hyperdvrp.experiments._portfolio_report import CANDIDATES, ORACLE, PortfolioReport, Training, training
from hyperdvrp.selection._choice import SELECTORS, ratio_arrays

HEADER = (
    "selector",
    "trained on the other sources' days of",
    "scored on the days of",
    "days",
    "sum vs single best [%]",
    "oracle's gain captured [%]",
    "accuracy [%]",
)


def held_out(t: Training, names: list[str], selector: str, train_keys: set[str], draw: int) -> dict[str, str]:
    """Every day's choice by ``selector`` fitted on the other sources' days among ``train_keys``."""
    days, X, Y, g, w = ratio_arrays(t.features, t.means, t.groups, names, names[0], CANDIDATES)
    allowed = np.array([d in train_keys for d in days])
    out = {}
    for source in sorted(set(g)):
        test = np.flatnonzero(g == source)
        train = np.flatnonzero((g != source) & allowed)
        chosen = fold_choice(selector, draw, X, Y, w, train, test, names)
        out.update({days[i]: names[int(j)] for i, j in zip(test, chosen, strict=True)})
    return out


def _report(t: Training, arms: tuple, keys: set[str], budget: int | None, store: str) -> PortfolioReport:
    scores = [d for d in t.scores if d.day.key in keys]
    return PortfolioReport(arms, arms[0].name, scores, t.features, {}, budget, store)


def rows(t: Training, arms: tuple, base: set[str], selector: str, repeats: int, budget: int | None, store: str,
         names_of: tuple[str, str]):  # fmt: skip
    """The table's rows for one selector: base days by either training, then every day by the wider one.

    ``names_of`` are the two corpora's names, base first, as the table says them.
    """
    names = [a.name for a in arms]
    every = set(t.means)
    b, m = (f"{n} corpus" for n in names_of)
    on_base, on_every = _report(t, arms, base, budget, store), _report(t, arms, every, budget, store)
    picks = {trained: [held_out(t, names, selector, keys, k) for k in range(repeats)]
             for trained, keys in ((b, base), (m, every))}  # fmt: skip
    out = []
    for trained, report, scored in (
        (b, on_base, b),
        (m, on_base, b),
        (m, on_every, m),
    ):
        pct, share, acc = (list(col) for col in zip(*(_figures(report, pick) for pick in picks[trained])))
        out.append([SELECTORS[selector]().name, trained, scored, str(len(report.days)), _spread(pct, "+.2f"),
                    _spread(share, ".0f"), _spread(acc, ".0f")])  # fmt: skip
        print(out[-1], flush=True)
    return out


def main() -> None:
    ap = portfolio_parser(__doc__.splitlines()[0])
    ap.add_argument("--base", default="city", help="the corpus whose days are scored; default: %(default)s")
    ap.add_argument("--more", default="wide", help="the corpus with the base's sources and more; default: %(default)s")
    ap.add_argument("--repeats", type=_positive, default=3, help="draws of each fit; default: %(default)s")
    ap.add_argument("--doc", type=Path, help="write each table into section 'more-sources SELECTOR' of this page")
    args = ap.parse_args()

    arms = tuple(arms_from(args.arms, []))
    base = {d.key for d in corpus(args.base)}
    t = training(args.store, arms, budget=args.budget, days=corpus(args.more), runs=args.runs)
    base &= set(t.means)
    head = (
        f"{len(t.scores)} days of {len(set(t.groups.values()))} sources with runs of every arm, {len(base)} of them "
        f"the {args.base} corpus's ({len({t.groups[k] for k in base})} sources); runs per day and arm: "
        f"{', '.join(map(str, sorted({len(s) for d in t.scores for s in d.scores.values()})))}; oracle on the base "
        f"days {_report(t, arms, base, args.budget, args.store).vs_single_best(ORACLE):+.2f}%, on all "
        f"{_report(t, arms, set(t.means), args.budget, args.store).vs_single_best(ORACLE):+.2f}%"
    )
    print(head, flush=True)
    for selector in args.selectors.split(","):
        table = rows(t, arms, base, selector, args.repeats, args.budget, args.store, (args.base, args.more))
        if args.doc:
            body = f"{head}; {args.repeats} draws.\n\n{markdown_table(HEADER, table, 'lllrrrr')}"
            replace_section(args.doc, f"more-sources {selector}", body)
            print(f"wrote {args.doc}")


if __name__ == "__main__":
    main()
