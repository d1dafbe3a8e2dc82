"""The algorithms: a registry from names to classes, imported on demand."""

from __future__ import annotations

import importlib

from ..core._errors import HyperdvrpError
from ..core._interface import Algorithm

__all__ = ["Algorithm", "ALGORITHMS", "UnknownAlgorithmError", "algorithm_class", "column", "label", "make_algorithm"]

#: name -> "module:Class"; modules are imported only when the algorithm is used
ALGORITHMS: dict[str, str] = {
    "greedy": "hyperdvrp.algorithms._greedy:Greedy",
    "2mpso": "hyperdvrp.algorithms.twompso._twompso:TwoMPSO",
    "memso": "hyperdvrp.algorithms._memso:MEMSO",
    "hgs": "hyperdvrp.algorithms._hgs:HGS",
    "race": "hyperdvrp.algorithms._race:Race",
}


class UnknownAlgorithmError(HyperdvrpError, ValueError):
    """An algorithm name that is not in the registry."""


def algorithm_class(name: str) -> type[Algorithm]:
    """The class registered as ``name`` (case-insensitive)."""
    key = name.lower()
    if key not in ALGORITHMS:
        raise UnknownAlgorithmError(f"unknown algorithm {name!r}; choose from {', '.join(ALGORITHMS)}")
    module, cls = ALGORITHMS[key].split(":")
    return getattr(importlib.import_module(module), cls)


def label(name: str) -> str:
    """How tables and figures name the algorithm registered as ``name`` (``"2mpso"`` -> ``"2MPSO"``)."""
    return algorithm_class(name).label


def column(name: str) -> str:
    """The prefix of the columns of ``name`` in results tables (``"2mpso"`` -> ``"twompso"``)."""
    return algorithm_class(name).column


def make_algorithm(name: str, **params) -> Algorithm:
    """An instance of the algorithm registered as ``name``."""
    return algorithm_class(name)(**params)
