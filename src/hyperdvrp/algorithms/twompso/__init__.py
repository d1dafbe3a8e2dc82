"""2MPSO: two-phase multi-swarm PSO (Okulewicz and Mańdziuk); see ``docs/algorithms/twompso.md``."""

from ._clustering import capacitated_clustering
from ._twompso import TwoMPSO, TwoMPSOParameters

__all__ = ["TwoMPSO", "TwoMPSOParameters", "capacitated_clustering"]
