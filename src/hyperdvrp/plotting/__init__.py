"""Figures, one per module: routes of a schedule, and the experiments' figures."""

from ._dynamism import plot_dynamism
from ._routes import plot_routes

__all__ = ["plot_dynamism", "plot_routes"]
