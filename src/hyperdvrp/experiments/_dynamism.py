"""The degree-of-dynamism experiment: the same days with later and later cut-offs.

The cut-off ``T_co`` decides which requests arrive during the day: with 0.5
(the benchmarks' convention) half the day is open to new requests, with 0.9
nine tenths, so more requests are revealed late, fewer are known in the
morning, and some arrive too late for any vehicle (they are rejected).  This
module tabulates a results store holding one grid per cut-off (``experiment
run --cutoff C`` for each C), per algorithm: mean distance of the served
requests, mean number of rejected requests, for every instance and cut-off.
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ._report import Column, render_table
from ._store import ResultsStore

__all__ = ["CUTOFFS", "DynamismCell", "dynamism_cells", "dynamism_table", "write_dynamism"]

#: the cut-offs of the experiment: from the benchmarks' 0.5 to nine tenths of the day open
CUTOFFS: tuple[float, ...] = (0.5, 0.6, 0.7, 0.8, 0.9)


@dataclass(frozen=True)
class DynamismCell:
    """The runs of one (instance, algorithm, cut-off)."""

    instance: str
    algorithm: str
    cutoff: float
    distances: tuple[float, ...]
    rejected: tuple[int, ...]

    @property
    def mean(self) -> float:
        return statistics.fmean(self.distances)

    @property
    def mean_rejected(self) -> float:
        return statistics.fmean(self.rejected)


def dynamism_cells(store: str | Path, budget: int | None = None) -> list[DynamismCell]:
    """Every (instance, algorithm, cut-off) cell of ``store``, in store order."""
    groups: dict[tuple[str, str, float], list[tuple[float, int]]] = defaultdict(list)
    with ResultsStore(store, create=False) as db:
        for run in db.runs(budget=budget, rejections=True):
            key = (run.instance, run.algorithm, float(run.simulation["cutoff"]))
            groups[key].append((run.total_distance, len(run.rejected or ())))
    return [
        DynamismCell(i, a, c, tuple(d for d, _ in runs), tuple(r for _, r in runs))
        for (i, a, c), runs in sorted(groups.items())
    ]


def dynamism_table(cells: Iterable[DynamismCell], fmt: str = "md") -> str:
    """Rows (instance, algorithm), one column per cut-off: ``mean distance (mean rejected)``."""
    cells = list(cells)
    cutoffs = sorted({c.cutoff for c in cells})
    rows: dict[tuple[str, str], dict] = {}
    for c in cells:
        row = rows.setdefault((c.instance, c.algorithm), {"instance": c.instance, "algorithm": c.algorithm})
        row[f"c{c.cutoff:g}"] = f"{c.mean:.2f} ({c.mean_rejected:.1f})"
        row["runs"] = max(row.get("runs", 0), len(c.distances))
    columns = [Column("instance", "instance"), Column("algorithm", "algorithm"), Column("runs", "runs", "d", "r")]
    columns += [Column(f"c{c:g}", f"cut-off {c:g}", "", "r") for c in cutoffs]
    return render_table(list(rows.values()), columns, fmt)


def _sums(cells: Sequence[DynamismCell]) -> dict[str, dict[float, float]]:
    """Per algorithm and cut-off, the sum of the mean distances over the instances every cell has."""
    instances = {c.instance for c in cells}
    complete = [
        i
        for i in instances
        if all(
            any(c.instance == i and c.algorithm == a and c.cutoff == k for c in cells)
            for a in {c.algorithm for c in cells}
            for k in {c.cutoff for c in cells}
        )
    ]
    out: dict[str, dict[float, float]] = defaultdict(dict)
    for c in cells:
        if c.instance in complete:
            out[c.algorithm][c.cutoff] = out[c.algorithm].get(c.cutoff, 0.0) + c.mean
    return out


def write_dynamism(cells: Sequence[DynamismCell], out: str | Path) -> list[Path]:
    """Write ``dynamism.md`` (the table and the sums) and ``dynamism.png`` (distance against cut-off)."""
    from ..plotting._dynamism import plot_dynamism

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    sums = _sums(cells)
    rejected = _sums(
        [DynamismCell(c.instance, c.algorithm, c.cutoff, tuple(map(float, c.rejected)), c.rejected) for c in cells]
    )
    cutoffs = sorted({c.cutoff for c in cells})
    sum_rows = [{"algorithm": a, **{f"c{k:g}": v.get(k) for k in cutoffs}} for a, v in sorted(sums.items())]
    rej_rows = [{"algorithm": a, **{f"c{k:g}": v.get(k) for k in cutoffs}} for a, v in sorted(rejected.items())]
    sum_cols = [Column("algorithm", "algorithm")] + [Column(f"c{k:g}", f"cut-off {k:g}", ".2f", "r") for k in cutoffs]
    instances = sorted({c.instance for c in cells})
    text = "\n".join(
        [
            "# Degree of dynamism: distance against the cut-off",
            "",
            "Written by `python benchmarks/dynamism.py` from its results store. The same days with the "
            "cut-off ratio moved from 0.5 (the benchmarks' convention) to 0.9: requests with "
            "`a_i > cut-off · T` are known in the morning, the others arrive during the day. Each algorithm "
            "at its published settings otherwise, 10^6 evaluations, seeds 1-10 "
            f"(instances: {', '.join(instances)}; the whole grid of 21 would take about 5 hours on 2 cores).",
            "",
            "A cell is the mean distance of the served requests over the runs and, in brackets, the mean "
            "number of rejected requests: those that arrive too late for any vehicle to serve and be back by "
            "the end of the day. How many are rejected depends a little on the plan (a request may fit only "
            "after the committed stops of a vehicle already on the road), so distances compare between "
            "algorithms at one cut-off together with their rejections, and along a row only with them.",
            "",
            "## Sum of the mean distances over the instances",
            "",
            render_table(sum_rows, sum_cols, "md"),
            "",
            "## Sum of the mean numbers of rejected requests",
            "",
            render_table(rej_rows, sum_cols, "md"),
            "",
            "## Per instance",
            "",
            dynamism_table(cells),
            "",
            "![distance against cut-off](dynamism.png)",
            "",
        ]
    )
    md, png = out / "dynamism.md", out / "dynamism.png"
    md.write_text(text, encoding="utf-8")
    plot_dynamism(cells).savefig(png, dpi=130, bbox_inches="tight")
    return [md, png]
