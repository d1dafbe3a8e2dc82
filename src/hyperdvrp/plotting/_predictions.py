"""Figure of the leave-one-out: the predicted ratio against the observed one, per instance."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["plot_predictions"]


def _significance_colour(flag: bool | None) -> str:
    return "tab:blue" if flag else "silver"


def plot_predictions(rows: Sequence[Mapping[str, Any]], path: str | Path) -> None:
    """Leave-one-out prediction against the observed ``avg(MEMSO)/avg(2MPSO)``, one point per instance.

    The diagonal is a perfect prediction; the lines at 1 split the plane
    into the four outcomes: a point is a right choice when it lies in the
    lower-left (MEMSO predicted and better) or upper-right quadrant.
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    pts = [r for r in rows if r.get("prediction") is not None]
    if not pts:
        raise ValueError("no leave-one-out predictions to plot")
    x = [r["ratio"] for r in pts]
    y = [r["prediction"] for r in pts]
    fig = Figure(figsize=(6.5, 6.0), layout="constrained")
    ax = fig.add_subplot()
    ax.scatter(
        x, y, c=[_significance_colour(r["significant"]) for r in pts], edgecolors="black", linewidths=0.5, zorder=3
    )
    for r, xi, yi in zip(pts, x, y):
        ax.annotate(r["instance"], (xi, yi), xytext=(3, 3), textcoords="offset points", fontsize=7)
    lo, hi = min(x + y + [1.0]), max(x + y + [1.0])
    pad = 0.05 * (hi - lo or 1.0)
    lo, hi = lo - pad, hi + pad
    ax.plot([lo, hi], [lo, hi], "--", color="grey", linewidth=0.8, label="prediction = observed")
    ax.axvline(1.0, color="black", linewidth=0.8, linestyle=":")
    ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("observed avg(MEMSO) / avg(2MPSO)")
    ax.set_ylabel("leave-one-out prediction")
    ax.set_title("MEMSO chosen below the horizontal line; MEMSO better left of the vertical one", fontsize=9)
    ax.legend(
        handles=[
            Line2D(
                [],
                [],
                marker="o",
                linestyle="",
                markerfacecolor=_significance_colour(True),
                markeredgecolor="black",
                label="significant difference",
            ),
            Line2D(
                [],
                [],
                marker="o",
                linestyle="",
                markerfacecolor=_significance_colour(False),
                markeredgecolor="black",
                label="not significant",
            ),
            Line2D([], [], linestyle="--", color="grey", label="prediction = observed"),
            Line2D([], [], linestyle=":", color="black", label="ratio = 1 (decision)"),
        ],
        fontsize=8,
    )
    fig.savefig(path, dpi=150)
