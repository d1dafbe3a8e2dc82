"""Figure of a portfolio: on how many days each arm is the best, per group of days (size, dynamism or layout)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

__all__ = ["plot_wins"]


def plot_wins(wins: Mapping[str, Mapping[str, int]], arms: Sequence[str], by: str, path: str | Path) -> None:
    """Stacked bars: for every group (``{group: {arm: days it wins}}``, in order), the share of days each arm wins."""
    from matplotlib.figure import Figure

    groups = [g for g in wins if sum(wins[g].values())]
    if not groups:
        raise ValueError("no days to plot")
    fig = Figure(figsize=(max(5.0, 0.9 * len(groups) + 2.5), 4.0), layout="constrained")
    ax = fig.add_subplot()
    bottom = [0.0] * len(groups)
    colours = [f"C{i}" for i in range(len(arms))]
    for arm, colour in zip(arms, colours, strict=True):
        share = [wins[g].get(arm, 0) / sum(wins[g].values()) for g in groups]
        ax.bar(range(len(groups)), share, bottom=bottom, color=colour, edgecolor="black", linewidth=0.5, label=arm)
        bottom = [b + s for b, s in zip(bottom, share, strict=True)]
    labels = [f"{g}\n({sum(wins[g].values())} days)" for g in groups]
    ax.set_xticks(range(len(groups)), labels, fontsize=8)
    ax.set_ylim(0, 1)
    ax.set_ylabel("share of days the arm is best")
    ax.set_xlabel(by)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.savefig(path, dpi=150)
