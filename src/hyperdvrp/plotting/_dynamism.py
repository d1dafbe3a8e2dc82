"""Figure of the degree-of-dynamism experiment: distance against cut-off, one line per algorithm."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..experiments._dynamism import DynamismCell


def plot_dynamism(cells: Sequence[DynamismCell]) -> Figure:
    """One panel per instance: mean distance (served requests) against cut-off, per algorithm.

    The markers' labels give the mean number of rejected requests where it is not zero.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    instances = sorted({c.instance for c in cells})
    algorithms = sorted({c.algorithm for c in cells})
    fig, axes = plt.subplots(1, len(instances), figsize=(4.2 * len(instances), 3.6), squeeze=False)
    for ax, inst in zip(axes[0], instances):
        for alg in algorithms:
            mine = sorted((c for c in cells if c.instance == inst and c.algorithm == alg), key=lambda c: c.cutoff)
            if not mine:
                continue
            xs, ys = [c.cutoff for c in mine], [c.mean for c in mine]
            ax.plot(xs, ys, marker="o", label=alg)
            for c in mine:
                if c.mean_rejected > 0:
                    ax.annotate(
                        f"{c.mean_rejected:.0f}",
                        (c.cutoff, c.mean),
                        fontsize=7,
                        textcoords="offset points",
                        xytext=(3, 3),
                    )
        ax.set_title(inst)
        ax.set_xlabel("cut-off (share of the day open to new requests)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("mean distance of the served requests")
    axes[0][-1].legend(fontsize=8)
    fig.suptitle("Degree of dynamism (numbers: mean rejected requests)", fontsize=10)
    fig.tight_layout()
    return fig
