"""Figures, one per module: they draw data the layers below compute, and import nothing above ``core``."""

from ._choices import plot_choices
from ._dynamism import plot_dynamism
from ._gains import plot_gains
from ._gaps import plot_gaps
from ._predictions import plot_predictions
from ._routes import plot_routes
from ._wins import plot_wins

__all__ = ["plot_choices", "plot_dynamism", "plot_gains", "plot_gaps", "plot_predictions", "plot_routes", "plot_wins"]
