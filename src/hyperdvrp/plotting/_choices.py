"""Figure of choices against a baseline: each choice's sum of scores relative to the single best arm."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

__all__ = ["plot_choices"]


def plot_choices(values: Sequence[tuple[str, float]], path: str | Path, xlabel: str = "sum vs single best [%]") -> None:
    """Horizontal bars, one per ``(label, percent)`` in order, top to bottom; below zero is better than the baseline."""
    from matplotlib.figure import Figure

    if not values:
        raise ValueError("no choices to plot")
    labels = [label for label, _ in values]
    x = [v for _, v in values]
    fig = Figure(figsize=(8.0, 0.55 * len(values) + 1.2), layout="constrained")
    ax = fig.add_subplot()
    ys = range(len(values))[::-1]
    ax.barh(list(ys), x, color=["C2" if v < 0 else "C3" for v in x], edgecolor="black", linewidth=0.5)
    for y, v in zip(ys, x, strict=True):
        ax.annotate(f"{v:+.2f}%", (v, y), xytext=(3 if v >= 0 else -3, 0), textcoords="offset points",
                    ha="left" if v >= 0 else "right", va="center", fontsize=7)  # fmt: skip
    ax.set_yticks(list(ys), labels, fontsize=7)
    ax.axvline(0.0, color="black", linewidth=0.8)
    lo, hi = min(0.0, *x), max(0.0, *x)
    pad = 0.15 * (hi - lo or 1.0)
    ax.set_xlim(lo - pad, hi + pad)
    ax.set_xlabel(xlabel)
    fig.savefig(path, dpi=150)
