"""Figure of the leave-one-out: the gain of each choice over the other algorithm, per instance."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ._predictions import _significance_colour

__all__ = ["plot_gains"]


def plot_gains(rows: Sequence[Mapping[str, Any]], path: str | Path) -> None:
    """The leave-one-out gain per instance (bars coloured by significance), the paper's as markers."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    bars = [r for r in rows if r.get("gain") is not None]
    if not bars:
        raise ValueError("no leave-one-out gains to plot")
    fig = Figure(figsize=(max(6.0, 0.4 * len(bars) + 2.0), 4.5), layout="constrained")
    ax = fig.add_subplot()
    pos = range(len(bars))
    ax.bar(
        pos,
        [r["gain"] for r in bars],
        color=[_significance_colour(r["significant"]) for r in bars],
        edgecolor="black",
        linewidth=0.5,
    )
    paper = [(i, r["paper_gain"]) for i, r in enumerate(bars) if r.get("paper_gain") is not None]
    if paper:
        ax.scatter([i for i, _ in paper], [g for _, g in paper], marker="x", color="black", zorder=3)
    ax.axhline(0.0, color="black", linewidth=0.8)
    ax.set_xticks(list(pos), [r["instance"] for r in bars], rotation=45, ha="right")
    ax.set_ylabel("gain of the choice [%]")
    ax.legend(
        handles=[
            Patch(facecolor=_significance_colour(True), edgecolor="black", label="significant difference"),
            Patch(facecolor=_significance_colour(False), edgecolor="black", label="not significant"),
            Line2D([], [], marker="x", linestyle="", color="black", label="paper's gain"),
        ],
        fontsize=8,
    )
    fig.savefig(path, dpi=150)
