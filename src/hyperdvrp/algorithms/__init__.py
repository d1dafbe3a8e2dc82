"""The algorithms: a registry from names to classes, their parameters, and :func:`solve`.

The algorithm classes (``Greedy``, ``TwoMPSO``, ``MEMSO``, ``HGS``, ``Race``) are
imported on first use, as the registry does, so that ``import hyperdvrp``
compiles no kernel and loads no PyVRP.
"""

from __future__ import annotations

import importlib

from ._parameters import ParameterError, ParameterSpec, parameter_specs, parse_params, split_assignment
from ._registry import ALGORITHMS, Algorithm, UnknownAlgorithmError, algorithm_class, column, label, make_algorithm
from ._solve import default_config, solve
from ._switching import SlicePolicy, Switching

#: class name -> module, for the registered classes, loaded on first use
_LAZY = {path.split(":")[1]: path.split(":")[0] for path in ALGORITHMS.values()}

__all__ = [
    "ALGORITHMS",
    "Algorithm",
    "Greedy",
    "HGS",
    "MEMSO",
    "ParameterError",
    "ParameterSpec",
    "Race",
    "SlicePolicy",
    "Switching",
    "TwoMPSO",
    "UnknownAlgorithmError",
    "algorithm_class",
    "column",
    "default_config",
    "label",
    "make_algorithm",
    "parameter_specs",
    "parse_params",
    "solve",
    "split_assignment",
]


def __getattr__(name: str) -> object:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
