"""Which arm's improvement would move a portfolio's selectors, before anyone pays for it?

    python benchmarks/portfolio_whatif.py --arms benchmarks/portfolio_city.toml --store STORE --budget 1000000 \
        --better 1 --below 500

Each row takes the stored runs, makes one arm ``--better`` percent better on the days it is applied
to (its every run's score times ``1 - better / 100``, on the days of fewer than ``--below``
requests if given), and then scores every selector as the report does (``hyperdvrp experiment
portfolio``): fitted on the other sources' days with the changed scores, choosing each held-out
day once, scored on the changed mean of the day's runs against the changed single best and
oracle.  The first row changes nothing.

So a row says what a real arm that much better on those days would be worth to the choice: the
selectors learn that the arm wins more often and where, and the goal's figures (the sum against
the single best, the share of the oracle's gain) move by what that learning captures, not by the
arm's own gain.  Comparing the rows tells which arm to improve; the candidate arm itself must
then be run (``hyperdvrp experiment run --instances DAYS --arm ...``).  Each row is drawn
``--repeats`` times, draw ``k`` with the forests' ``random_state=k``.  With ``--doc FILE`` the
table goes into the section ``whatif BETTER below N`` of that page.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from _docs import markdown_table, replace_section
from portfolio_learning_curve import _figures, _positive, _spread, portfolio_parser, stored_report
from portfolio_limits import held_out

from hyperdvrp.experiments._corpus import days_below
from hyperdvrp.experiments._portfolio import DayScores
from hyperdvrp.experiments._portfolio_report import ORACLE, PortfolioReport, Training
from hyperdvrp.selection._choice import SELECTORS


def improved(t: Training, arm: str, factor: float, days: set[str]) -> Training:
    """``t`` with every run of ``arm`` on ``days`` scored ``factor`` times its score; the rest as stored."""

    def day(d: DayScores) -> DayScores:
        if d.day.key not in days:
            return d
        scores = {**d.scores, arm: tuple(factor * s for s in d.scores[arm])}
        return dataclasses.replace(d, scores=scores)

    scores = [day(d) for d in t.scores]
    means = {d.day.key: {a: d.mean(a) for a in d.scores} for d in scores}
    return Training(scores, t.features, means, t.groups)


def row(report: PortfolioReport, t: Training, selectors: list[str], repeats: int) -> list[str]:
    """Each selector's sum against the single best [%] and share of the oracle's gain [%], over the draws."""
    report = dataclasses.replace(report, days=t.scores, choices={})
    out = [f"{report.single_best()}, oracle {report.vs_single_best(ORACLE):+.2f}"]
    for selector in selectors:
        draws = [_figures(report, held_out(t, report.names, selector, t.means, t.groups, k)) for k in range(repeats)]
        pct, share, _ = (list(col) for col in zip(*draws))
        out += [_spread(pct, "+.2f"), _spread(share, ".0f")]
        print(selector, out[-2:], flush=True)
    return out


def main() -> None:
    ap = portfolio_parser(__doc__.splitlines()[0])
    ap.add_argument("--better", type=float, default=1.0, help="percent by which an arm is made better; default: 1")
    ap.add_argument("--below", type=_positive, metavar="N", help="make it better on the days of fewer than N requests")
    ap.add_argument("--only", metavar="ARM,...", help="the arms to make better, one row each; default: every arm")
    ap.add_argument("--repeats", type=_positive, default=3, help="draws per row; default: %(default)s")
    ap.add_argument("--doc", type=Path, help="write the table into section 'whatif BETTER[ below N]' of this page")
    args = ap.parse_args()
    if not 0.0 < args.better < 100.0:
        ap.error(f"--better must be a percentage between 0 and 100, got {args.better}")

    below, args.below = args.below, None  # every stored day is chosen; only the change is restricted
    t, report = stored_report(args)
    names = report.names
    arms = names if args.only is None else args.only.split(",")
    unknown = sorted(set(arms) - set(names))
    if unknown:
        ap.error(f"--only names {', '.join(unknown)}, which the arms file does not have ({', '.join(names)})")
    selectors = args.selectors.split(",")
    days = {d.key for d in days_below([d.day for d in t.scores], below)}
    where = f"the {len(days)} days under {below} requests" if below is not None else f"all {len(days)} days"
    print(f"{len(t.scores)} days of {len(set(t.groups.values()))} sources; an arm {args.better:g}% better on {where}")

    header = ["arm made better", "single best; oracle vs it [%]"]
    for selector in selectors:
        name = SELECTORS[selector]().name
        header += [f"{name}: sum vs single best [%]", f"{name}: oracle's gain captured [%]"]
    rows = [["none (as stored)", *row(report, t, selectors, args.repeats)]]
    for arm in arms:
        print(arm, flush=True)
        rows.append([arm, *row(report, improved(t, arm, 1.0 - args.better / 100.0, days), selectors, args.repeats)])
    head = (
        f"{len(t.scores)} days of {len(set(t.groups.values()))} sources; each row makes one arm "
        f"{args.better:g}% better on {where}; the mean over {args.repeats} draws of the forests, "
        "the lowest and highest in brackets"
    )
    table = markdown_table(header, rows)
    print(table)
    if args.doc:
        name = f"whatif {args.better:g}" + (f" below {below}" if below is not None else "")
        replace_section(args.doc, name, f"{head}.\n\n{table}")
        print(f"wrote {args.doc}")


if __name__ == "__main__":
    main()
