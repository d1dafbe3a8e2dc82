"""Tables 2 and 3 and the hyper-heuristic's summary as Markdown and LaTeX, with their figures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..core._errors import HyperdvrpError
from ..core._reference import paper_table2, paper_table3
from ..plotting._gains import plot_gains
from ..plotting._predictions import plot_predictions
from ..selection import (
    PAPER_LISTING1_EXCLUDED,
    PAPER_MODEL_FEATURES,
    fit_model,
    leave_one_out,
    paper_features,
    paper_results,
)
from ._report import Column, render_table
from ._table3 import MEASURES, PAPER_ACCURACY, PAPER_CONCLUSIONS, Table3, improvements

__all__ = ["FILES", "TABLE2_COLUMNS", "TABLE3_COLUMNS", "write"]

#: what :func:`write` writes into its directory (the figures only with leave-one-out)
FILES: tuple[str, ...] = (
    "table2.md",
    "table2.tex",
    "table3.md",
    "table3.tex",
    "hyperheuristic.md",
    "hyperheuristic.tex",
    "hh_predicted_vs_actual.png",
    "hh_gain.png",
)


def _tf(flag: bool | None) -> str | None:
    return None if flag is None else ("T" if flag else "F")


def _yes(flag: bool | None) -> str | None:
    return None if flag is None else ("yes" if flag else "no")


def _table2_rows(t3: Table3) -> list[dict[str, Any]]:
    paper = paper_table2()
    out = []
    for key, row in t3.features.items():
        r: dict[str, Any] = {"instance": key, "m_v": row["m_v"], "k_gap": row["k_gap"]}
        for f in PAPER_MODEL_FEATURES:
            r[f] = row[f]
            r[f"paper_{f}"] = paper.get(key, {}).get(f)
        out.append(r)
    return out


TABLE2_COLUMNS: tuple[Column, ...] = (
    Column("instance", "instance"),
    *(c for f in PAPER_MODEL_FEATURES for c in (Column(f, f, ".2f", "r"), Column(f"paper_{f}", "paper", ".2f", "r"))),
    Column("m_v", "m_v", "d", "r"),
    Column("k_gap", "k_gap", "d", "r"),
)

TABLE3_COLUMNS: tuple[Column, ...] = (
    Column("instance", "instance"),
    Column("runs", "runs 2MPSO/MEMSO", "", "r"),
    Column("twompso_min", "2MPSO min", ".2f", "r"),
    Column("paper_twompso_min", "paper", ".2f", "r"),
    Column("twompso_avg", "2MPSO avg", ".2f", "r"),
    Column("paper_twompso_avg", "paper", ".2f", "r"),
    Column("memso_min", "MEMSO min", ".2f", "r"),
    Column("paper_memso_min", "paper", ".2f", "r"),
    Column("memso_avg", "MEMSO avg", ".2f", "r"),
    Column("paper_memso_avg", "paper", ".2f", "r"),
    Column("p_value", "Welch p", ".3g", "r"),
    Column("significant_s", "significant"),
    Column("paper_significant_s", "paper"),
    Column("ratio", "ratio", ".4f", "r"),
    Column("prediction", "predicted", ".4f", "r"),
    Column("chosen", "chosen"),
    Column("paper_chosen", "paper"),
    Column("correct_s", "T/F"),
    Column("paper_correct_s", "paper"),
    Column("gain", "gain [%]", ".2f", "r"),
    Column("paper_gain", "paper", ".2f", "r"),
)


def _table3_display(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The rows with their flags as the paper prints them (T/F, yes/no)."""
    return [
        {
            **r,
            "significant_s": _yes(r["significant"]),
            "paper_significant_s": _yes(r["paper_significant"]),
            "correct_s": _tf(r.get("correct")),
            "paper_correct_s": _tf(r["paper_correct"]),
        }
        for r in rows
    ]


def _percent(k: int, n: int) -> str:
    return f"{k / n:.0%} ({k} of {n})"


#: the accuracy table of the summary, keys of :func:`_accuracy_rows`
ACCURACY_COLUMNS: tuple[Column, ...] = (
    Column("measure", "measure"),
    Column("ours", "ours", "", "r"),
    Column("paper", "paper", "", "r"),
)

#: the Conclusions' improvements, keys of :func:`_improvement_rows`
IMPROVEMENT_COLUMNS: tuple[Column, ...] = (
    Column("measure", "measure"),
    Column("ours", "ours [%]", ".2f", "r"),
    Column("table", "paper's Table 3, same formula [%]", ".3f", "r"),
    Column("text", "paper's text [%]", ".1f", "r"),
)


def _accuracy_rows(t3: Table3) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = [
        {"measure": "accuracy", "paper": _percent(*PAPER_ACCURACY["overall"])},
        {"measure": "accuracy on significant cases", "paper": _percent(*PAPER_ACCURACY["significant"])},
    ]
    if t3.loo:
        sig = [r for r in t3.loo.rows if r.significant]
        rows[0]["ours"] = _percent(sum(r.correct for r in t3.loo.rows), len(t3.loo.rows))
        rows[1]["ours"] = _percent(sum(r.correct for r in sig), len(sig)) if sig else None
    return rows


def _improvement_rows(t3: Table3) -> list[dict[str, Any]]:
    recomputed = improvements(paper_table3().values()).as_dict()
    ours = t3.improvements.as_dict() if t3.improvements else {}
    return [
        {"measure": what, "ours": ours.get(key), "table": recomputed[key], "text": PAPER_CONCLUSIONS[key]}
        for key, what, _ in MEASURES
    ]


def _summary_tex(t3: Table3) -> str:
    """The accuracy and the improvements as two LaTeX tabulars, for a paper's appendix."""
    return "\n".join(
        [
            "% The hyper-heuristic's accuracy and the Conclusions' improvements, "
            "written by hyperdvrp experiment table3",
            render_table(_accuracy_rows(t3), ACCURACY_COLUMNS, "latex", missing="n/a"),
            render_table(_improvement_rows(t3), IMPROVEMENT_COLUMNS, "latex", missing="n/a"),
        ]
    )


def _summary(t3: Table3, figures: list[str]) -> str:
    tr = t3.training
    lines = [
        "# The hyper-heuristic: leave-one-out accuracy and the Conclusions' improvements",
        "",
        "Written by `hyperdvrp experiment table3` from the results store, next to the paper's values.",
        "",
        f"- Source: {tr.source}; budget {tr.budget} evaluations per run.",
        "- Configurations: " + "; ".join(str(c) if c else f"{a}: none" for a, c in tr.configs.items()) + ".",
        f"- Instances: {len(t3.rows)} (runs per instance 2MPSO/MEMSO: "
        + ", ".join(sorted({r["runs"] for r in t3.rows}))
        + f"); features computed here (gap statistic seed {t3.random_state}); "
        f"significance: Welch's t-test, p < {t3.alpha:g}.",
        "",
        "## Accuracy",
        "",
    ]
    lines += [
        render_table(_accuracy_rows(t3), ACCURACY_COLUMNS, "md", missing="n/a"),
        "## Improvements (the Conclusions)",
        "",
    ]
    lines += [
        "Improvement over algorithm A = 100 · mean over instances of (A_i − HH_i) / HH_i, where HH_i is the "
        "value of the algorithm the leave-one-out model chose (its average; its minimum for bests), and "
        "HH_i = min(MEMSO avg, 2MPSO avg) for 'every choice right'. This is the paper's convention: its "
        "'2MPSO outperforms MEMSO by 2.22% on average' is mean((MEMSO − 2MPSO) / 2MPSO) over Table 3. "
        "The paper's text truncates the first three to one decimal; no formula tried reproduces its two "
        "figures on bests exactly (see `hyperdvrp.experiments._table3`).",
        "",
    ]
    lines += [render_table(_improvement_rows(t3), IMPROVEMENT_COLUMNS, "md", missing="n/a")]
    if t3.conventions:
        lines += _convention_section(t3)
    if t3.model is not None:
        lines += _model_section(t3)
    if t3.notes:
        lines += ["## Notes", "", *(f"- {n}" for n in t3.notes), ""]
    lines += [
        "## Files",
        "",
        "- Table 2: `table2.md`, `table2.tex`",
        "- Table 3: `table3.md`, `table3.tex`",
        "- Accuracy and improvements: `hyperheuristic.tex`",
    ]
    lines += [f"- Figure: `{f}`" for f in figures]
    return "\n".join(lines) + "\n"


CONVENTION_COLUMNS = (
    Column("convention", "features"),
    Column("accuracy", "accuracy", "", "r"),
    Column("significant", "accuracy on significant cases", "", "r"),
    Column("vs_twompso_avg", "gain vs 2MPSO (averages) [%]", ".2f", "r"),
    Column("vs_memso_avg", "gain vs MEMSO (averages) [%]", ".2f", "r"),
)

_CONVENTION_TEXT = {
    "paper": "paper: min-max over all of the day's locations (reproduces Table 2; reads the future)",
    "morning": "morning: min-max over the depot and the requests known at t = 0 (what a dispatcher knows)",
}


def _convention_section(t3: Table3) -> list[str]:
    """Leave-one-out accuracy and gains with the features of each convention."""
    rows = []
    for c, (loo, imp) in t3.conventions.items():
        sig = [r for r in loo.rows if r.significant]
        rows.append(
            {
                "convention": _CONVENTION_TEXT[c],
                "accuracy": _percent(sum(r.correct for r in loo.rows), len(loo.rows)),
                "significant": _percent(sum(r.correct for r in sig), len(sig)) if sig else None,
                "vs_twompso_avg": imp.vs_twompso_avg,
                "vs_memso_avg": imp.vs_memso_avg,
            }
        )
    return [
        "",
        "## Features from the morning, or from the whole day",
        "",
        "The tables above scale the coordinates as the paper does, over every location of the day, "
        "which reproduces its Table 2 but uses requests not known in the morning. `hh solve` and the "
        "dispatch service choose with the morning convention, which scales over the depot and the "
        "requests known at t = 0 only (or a declared service area). The same leave-one-out in both:",
        "",
        render_table(rows, CONVENTION_COLUMNS, "md", missing="n/a"),
    ]


def _model_section(t3: Table3) -> list[str]:
    """Our model next to Listing 1, and how often each variable survives selection in a fold."""
    model = t3.model
    assert model is not None  # the section is written only with a model
    paper_f, paper_r = paper_features(), paper_results()
    listing = fit_model(paper_f, paper_r, instances=[n for n in paper_r if n != PAPER_LISTING1_EXCLUDED])
    paper_loo = leave_one_out(paper_f, paper_r)
    lines = [
        "## The model (the paper's Listing 1)",
        "",
        f"Selected by backward step-AIC and fitted on all {len(model.instances)} instances of ours:",
        "",
        "```",
        model.summary().strip(),
        "```",
        "",
        f"The paper's Listing 1 (refitted here on its Tables 2 and 3, all benchmarks but "
        f"{PAPER_LISTING1_EXCLUDED}) selects {', '.join(listing.selected)}. "
        "How often each candidate variable is selected in the leave-one-out folds:",
        "",
    ]
    folds = t3.loo.rows if t3.loo else []
    rows = [
        {
            "variable": name,
            "ours": f"{sum(name in r.selected for r in folds)} of {len(folds)}" if folds else None,
            "ours_all": "yes" if name in model.selected else "no",
            "paper": f"{sum(name in r.selected for r in paper_loo.rows)} of {len(paper_loo.rows)}",
            "listing": "yes" if name in listing.selected else "no",
        }
        for name in PAPER_MODEL_FEATURES
    ]
    cols = (
        Column("variable", "variable"),
        Column("ours", "folds selecting it (ours)", "", "r"),
        Column("ours_all", "in our full model"),
        Column("paper", "folds selecting it (paper's tables)", "", "r"),
        Column("listing", "in Listing 1"),
    )
    return [*lines, render_table(rows, cols, "md", missing="n/a")]


def write(t3: Table3, out: str | Path) -> list[Path]:
    """Write the tables (Markdown and LaTeX), the summary and, with leave-one-out, the figures.

    Returns the paths written.  ``out`` is created if missing.
    """
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise HyperdvrpError(f"cannot create {out}: {exc.strerror or exc}") from None
    written: list[Path] = []
    figures: list[str] = []
    t2_rows = _table2_rows(t3)
    t3_rows = _table3_display(t3.rows)
    files: dict[str, str] = {
        "table2.md": "# Table 2: features of the requests known at t = 0 (ours, then the paper's)\n\n"
        + render_table(t2_rows, TABLE2_COLUMNS, "md"),
        "table2.tex": "% Table 2, written by hyperdvrp experiment table3\n"
        + render_table(t2_rows, TABLE2_COLUMNS, "latex"),
        "table3.md": "# Table 3: MEMSO and 2MPSO, and the leave-one-out hyper-heuristic (ours, then the paper's)\n\n"
        + render_table(t3_rows, TABLE3_COLUMNS, "md"),
        "table3.tex": "% Table 3, written by hyperdvrp experiment table3\n"
        + render_table(t3_rows, TABLE3_COLUMNS, "latex"),
    }
    try:
        if t3.loo:
            for name, plot in (("hh_predicted_vs_actual.png", plot_predictions), ("hh_gain.png", plot_gains)):
                plot(t3.rows, out / name)
                written.append(out / name)
                figures.append(name)
        files["hyperheuristic.md"] = _summary(t3, figures)
        files["hyperheuristic.tex"] = _summary_tex(t3)
        for name, text in files.items():
            (out / name).write_text(text, encoding="utf-8")
            written.append(out / name)
    except OSError as exc:
        raise HyperdvrpError(f"cannot write into {out}: {exc.strerror or exc}") from None
    return written
