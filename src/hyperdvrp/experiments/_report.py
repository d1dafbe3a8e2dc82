"""Tables and figures of stored results: the experiment summary, and the helpers behind it.

:func:`render_table` turns rows (mappings) and :class:`Column` specs into
Markdown, CSV or LaTeX; it knows nothing about DVRP, so every table of the
project (the summary here, the hyper-heuristic's Tables 2 and 3) is written
the same way.  Markdown and LaTeX are for reading and show each column's
``fmt``; CSV is for programs and keeps full precision, with column keys as
the header.
"""

from __future__ import annotations

import csv
import io
import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

from ..algorithms._registry import ALGORITHMS, UnknownAlgorithmError, column, make_algorithm
from ..algorithms._solve import default_config
from ..core._instance import BENCHMARKS
from ..core._reference import paper_table3, static_bks
from ._store import RunRecord

__all__ = [
    "FORMATS",
    "Column",
    "render_table",
    "latex_escape",
    "SUMMARY_COLUMNS",
    "summary_rows",
    "changed_settings",
    "gap_percent",
    "gap_series",
]

#: table formats :func:`render_table` writes
FORMATS = ("md", "csv", "latex")

_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
}


@dataclass(frozen=True)
class Column:
    """How one column of a table is shown.

    Parameters
    ----------
    key
        The rows' key holding the value; also the CSV header.
    header
        The header in Markdown and LaTeX.
    fmt
        A format spec (``".2f"``, ``"d"``) for Markdown and LaTeX; empty: ``str``.
    align
        ``"l"`` or ``"r"``; numbers read best right-aligned.
    """

    key: str
    header: str
    fmt: str = ""
    align: Literal["l", "r"] = "l"

    def show(self, value: Any, missing: str) -> str:
        if value is None:
            return missing
        return format(value, self.fmt) if self.fmt else str(value)


def latex_escape(text: str) -> str:
    """``text`` with LaTeX's special characters escaped, so names like ``tai75a_x`` print."""
    return "".join(_LATEX_SPECIAL.get(ch, ch) for ch in text)


def render_table(
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[Column],
    fmt: str = "md",
    *,
    missing: str = "-",
) -> str:
    """Render ``rows`` as a Markdown, CSV or LaTeX table, one column per spec.

    Parameters
    ----------
    rows
        One mapping per row; keys not in ``columns`` are ignored, a key that
        is absent or ``None`` shows as ``missing`` (CSV: an empty field).
    columns
        The columns, in order.
    fmt
        ``"md"`` (a pipe table), ``"csv"`` or ``"latex"`` (a ``tabular``
        with ``booktabs`` rules).
    missing
        What Markdown and LaTeX show for a missing value.

    Returns
    -------
    str
        The table, ending with a newline.
    """
    if fmt == "csv":
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow([c.key for c in columns])
        for row in rows:
            writer.writerow(["" if row.get(c.key) is None else row[c.key] for c in columns])
        return buf.getvalue()
    cells = [[c.show(row.get(c.key), missing) for c in columns] for row in rows]
    headers = [c.header for c in columns]
    if fmt == "md":
        rule = "|" + "|".join("---:" if c.align == "r" else "---" for c in columns) + "|"
        lines = [_md_line(headers), rule, *map(_md_line, cells)]
    elif fmt == "latex":
        lines = [
            r"\begin{tabular}{" + "".join(c.align for c in columns) + "}",
            r"\toprule",
            _latex_line(headers),
            r"\midrule",
            *map(_latex_line, cells),
            r"\bottomrule",
            r"\end{tabular}",
        ]
    else:
        raise ValueError(f"unknown table format {fmt!r}; choose from {', '.join(FORMATS)}")
    return "\n".join(lines) + "\n"


def _md_line(items: Iterable[str]) -> str:
    return "| " + " | ".join(s.replace("|", r"\|") for s in items) + " |"


def _latex_line(items: Iterable[str]) -> str:
    return " & ".join(latex_escape(s) for s in items) + r" \\"


#: the columns of ``experiment summary``, keys of :func:`summary_rows`
SUMMARY_COLUMNS: tuple[Column, ...] = (
    Column("instance", "instance"),
    Column("algorithm", "algorithm"),
    Column("config_hash", "config"),
    Column("settings", "settings"),
    Column("budget", "budget", "d", "r"),
    Column("runs", "runs", "d", "r"),
    Column("min", "min", ".2f", "r"),
    Column("mean", "mean", ".2f", "r"),
    Column("std", "std", ".2f", "r"),
    Column("median", "median", ".2f", "r"),
    Column("wall_time_s", "time [s]", ".2f", "r"),
    Column("paper_min", "paper min", ".2f", "r"),
    Column("paper_avg", "paper avg", ".2f", "r"),
    Column("static_bks", "static BKS", ".2f", "r"),
    Column("gap_mean_percent", "gap mean [%]", ".2f", "r"),
)


def _order(name: str, known: Sequence[str]) -> tuple[int, str]:
    return (known.index(name) if name in known else len(known), name)


def _cells(runs: Iterable[RunRecord]) -> dict[tuple[str, str, str], list[RunRecord]]:
    """Runs grouped by ``(instance, algorithm, config_hash)``, in table order."""
    cells: dict[tuple[str, str, str], list[RunRecord]] = {}
    for run in runs:
        cells.setdefault((run.instance, run.algorithm, run.config_hash), []).append(run)
    algorithms = list(ALGORITHMS)
    return dict(
        sorted(
            cells.items(),
            key=lambda kv: (
                _order(kv[0][0], BENCHMARKS),
                _order(kv[0][1], algorithms),
                kv[1][0].budget,
                kv[0][2],
            ),
        )
    )


def changed_settings(run: RunRecord) -> str:
    """The simulation settings (but the budget) and parameters of ``run`` that differ from its
    algorithm's defaults, as ``name=value`` words; ``"defaults"`` when none does.

    Tells the rows of a sweep apart where the configuration hash cannot.
    """
    try:
        simulation = default_config(run.algorithm).to_dict()
        params = make_algorithm(run.algorithm).params()
    except UnknownAlgorithmError:  # a store written by a version with other algorithms
        return "?"
    changed = [f"{k}={v}" for k, v in run.simulation.items() if k != "budget" and simulation.get(k) != v]
    changed += [f"{k}={v}" for k, v in run.params.items() if params.get(k) != v]
    return " ".join(changed) or "defaults"


def _series_label(run: RunRecord, digest: str) -> str:
    """What sets a configuration apart, or its hash when only the budget does."""
    settings = changed_settings(run)
    return digest[:8] if settings in ("defaults", "?") else settings


def gap_percent(total: float, bound: float) -> float:
    """How far ``total`` is above ``bound``, in percent of ``bound``."""
    return 100.0 * (total - bound) / bound


def summary_rows(runs: Iterable[RunRecord]) -> list[dict[str, Any]]:
    """Statistics of each ``(instance, algorithm, configuration)`` next to the paper's values.

    One row per cell, because runs of different budgets or settings are not
    samples of one distribution; ``config_hash`` and ``budget`` tell them apart.

    Returns
    -------
    list of dict
        Keys: ``instance, algorithm, config_hash, settings`` (see
        :func:`changed_settings`), ``budget, runs, min, mean,
        std`` (sample standard deviation, ``None`` for a single run),
        ``median, wall_time_s`` (mean per run), ``paper_min, paper_avg``
        (the paper's Table 3 for 2MPSO and MEMSO, else ``None``),
        ``static_bks`` and ``gap_mean_percent`` (of ``mean`` over it).
    """
    paper, bks = paper_table3(), static_bks()
    rows = []
    for (instance, algorithm, digest), cell in _cells(runs).items():
        totals = [r.total_distance for r in cell]
        mean = statistics.fmean(totals)
        prefix = column(algorithm) if algorithm in ALGORITHMS else None  # the paper's columns, if any
        published = paper.get(instance, {}) if prefix else {}
        bound = bks.get(instance)
        rows.append(
            {
                "instance": instance,
                "algorithm": algorithm,
                "config_hash": digest,
                "settings": changed_settings(cell[0]),
                "budget": cell[0].budget,
                "runs": len(totals),
                "min": min(totals),
                "mean": mean,
                "std": statistics.stdev(totals) if len(totals) > 1 else None,
                "median": statistics.median(totals),
                "wall_time_s": statistics.fmean(r.wall_time_s for r in cell),
                "paper_min": published.get(f"{prefix}_min"),
                "paper_avg": published.get(f"{prefix}_avg"),
                "static_bks": bound,
                "gap_mean_percent": gap_percent(mean, bound) if bound else None,
            }
        )
    return rows


def gap_series(runs: Iterable[RunRecord]) -> tuple[list[str], dict[str, dict[str, list[float]]]]:
    """The gaps to the static best-known value, per series and instance, for :func:`~hyperdvrp.plotting.plot_gaps`.

    Returns the instances in table order and ``{series label: {instance:
    gaps in percent}}``.  A series is an ``(algorithm, configuration)``; it
    is labelled by its algorithm, plus the settings that set it apart
    (:func:`changed_settings`, or the configuration hash) when the algorithm
    appears with several.  Instances without a static bound are left out.
    """
    bks = static_bks()
    cells = {k: v for k, v in _cells(runs).items() if k[0] in bks}
    if not cells:
        raise ValueError("no runs of an instance with a static best-known value to plot")
    instances = list(dict.fromkeys(k[0] for k in cells))
    series = list(dict.fromkeys((k[1], k[2]) for k in cells))
    configs_of: dict[str, int] = {}
    for alg, _ in series:
        configs_of[alg] = configs_of.get(alg, 0) + 1
    first = {(k[1], k[2]): v[0] for k, v in cells.items()}
    gaps: dict[str, dict[str, list[float]]] = {}
    for alg, digest in series:
        name = alg if configs_of[alg] == 1 else f"{alg} [{_series_label(first[alg, digest], digest)}]"
        gaps[name] = {
            inst: [gap_percent(r.total_distance, bks[inst]) for r in cells[inst, alg, digest]]
            for inst in instances
            if cells.get((inst, alg, digest))
        }
    return instances, gaps
