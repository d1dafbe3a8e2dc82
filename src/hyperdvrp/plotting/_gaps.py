"""Figure of an experiment's summary: each algorithm's gaps to the static best-known value, per instance."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

__all__ = ["plot_gaps"]


def plot_gaps(instances: Sequence[str], gaps: Mapping[str, Mapping[str, Sequence[float]]], path: str | Path) -> None:
    """Draw, per instance, a box plot of each series' gaps (in percent), side by side.

    ``gaps`` maps a series' label to its gaps per instance, as
    :func:`hyperdvrp.experiments.gap_series` computes them from a store's
    runs.  Drawn on a bare :class:`matplotlib.figure.Figure` (Agg canvas), so
    no GUI backend or global pyplot state is involved; the format follows
    ``path``'s suffix.
    """
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    labels = list(gaps)
    width = 0.8 / len(labels)
    fig = Figure(figsize=(max(6.0, 0.3 * len(instances) * len(labels) + 2.0), 4.5), layout="constrained")
    ax = fig.add_subplot()
    colours = [f"C{i % 10}" for i in range(len(labels))]
    for j, per_instance in enumerate(gaps.values()):
        data, positions = [], []
        for i, inst in enumerate(instances):
            if inst in per_instance:
                data.append(per_instance[inst])
                positions.append(i + (j - (len(labels) - 1) / 2) * width)
        boxes = ax.boxplot(
            data,
            positions=positions,
            widths=width * 0.9,
            patch_artist=True,
            manage_ticks=False,
            medianprops={"color": "black"},
            flierprops={"markersize": 3},
        )
        for box in boxes["boxes"]:
            box.set_facecolor(colours[j])
            box.set_alpha(0.7)
    ax.axhline(0.0, color="grey", linewidth=0.8)
    ax.set_xticks(range(len(instances)), instances, rotation=45, ha="right")
    ax.set_xlim(-0.6, len(instances) - 0.4)
    ax.set_ylabel("gap to static best-known value [%]")
    ax.legend(handles=[Patch(facecolor=c, alpha=0.7, label=text) for c, text in zip(colours, labels)])
    fig.savefig(path, dpi=150)
