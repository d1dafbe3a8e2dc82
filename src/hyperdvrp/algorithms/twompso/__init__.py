"""2MPSO: two-phase multi-swarm PSO (Okulewicz and Mańdziuk); see ``docs/algorithms/twompso.md``."""

from ._twompso import TwoMPSO, TwoMPSOParameters, capacitated_clustering

__all__ = ["TwoMPSO", "TwoMPSOParameters", "capacitated_clustering"]
