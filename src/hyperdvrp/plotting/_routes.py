"""Draw an executed schedule: the depot, customers coloured by reveal time, one colour per route."""

from __future__ import annotations

from ..core._instance import Instance
from ..core._schedule import Schedule
from ..core._simulation import SimulationConfig, reveal_slices


def plot_routes(instance: Instance, schedule: Schedule, config: SimulationConfig, ax=None, title: str | None = None):
    """Plot ``schedule`` on ``ax`` (a new figure if ``None``) and return the axes.

    Customers are filled by the time they were revealed (known in the morning
    is the darkest), each route is drawn in its own colour from the depot and
    back, and the depot is a black square.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(8, 7))
    xy = instance.coords
    reveal = reveal_slices(instance, config.slices, config.cutoff) * instance.day_length / config.slices
    cmap = plt.get_cmap("tab20")
    for k, route in enumerate(schedule.routes):
        nodes = [0, *route.requests, 0]
        ax.plot(xy[nodes, 0], xy[nodes, 1], "-", color=cmap(k % 20), lw=1.4, alpha=0.9, zorder=1)
    pts = ax.scatter(
        xy[1:, 0], xy[1:, 1], c=reveal[1:], cmap="viridis", s=28, edgecolors="black", linewidths=0.4, zorder=2
    )
    ax.scatter(xy[0, 0], xy[0, 1], marker="s", s=90, c="black", zorder=3, label="depot")
    ax.figure.colorbar(pts, ax=ax, label="revealed at (time)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title or f"{instance.name}: {schedule.total_distance:.2f} over {schedule.vehicles} vehicles")
    ax.legend(loc="best", fontsize="small")
    return ax
