"""The one interface every algorithm implements: start a day, then plan each slice."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import asdict, is_dataclass
from typing import Any, ClassVar

import numpy as np

from ..instance import Instance
from ..simulation import Plan, SimulationConfig, Snapshot


class Algorithm(ABC):
    """A dynamic VRP optimizer driven by :func:`hyperdvrp.simulation.simulate`.

    The simulator calls :meth:`start` once at the beginning of the day, then
    :meth:`optimize` at every time slice with a frozen :class:`Snapshot`; the
    returned :class:`Plan` must place every pending request exactly once,
    keep every route feasible (capacity, back by the end of the day) and
    spend no more than ``snapshot.budget`` fitness evaluations.  State kept
    between calls is the algorithm's knowledge transfer.
    """

    #: registry name (``"greedy"``, ``"2mpso"``, ``"memso"``)
    name: ClassVar[str]
    #: simulation settings this algorithm was published with (override SimulationConfig defaults)
    config_defaults: ClassVar[dict] = {}
    #: frozen dataclass of the algorithm's parameters (``None``: it has none)
    parameters_class: ClassVar[type | None] = None

    def __init__(self, **params: Any) -> None:
        """Keep ``params`` as :attr:`parameters`, an instance of :attr:`parameters_class`.

        The dataclass checks the values, so a bad one fails here, before a day starts.
        """
        if self.parameters_class is None:
            if params:
                raise TypeError(f"{self.name} takes no parameters, got {', '.join(sorted(params))}")
            self.parameters = None
        else:
            self.parameters = self.parameters_class(**params)

    def start(self, instance: Instance, config: SimulationConfig, rng: np.random.Generator) -> None:
        """Begin a new day; ``rng`` is the only source of randomness allowed."""
        self.instance = instance
        self.config = config
        self.rng = rng

    @abstractmethod
    def optimize(self, snapshot: Snapshot) -> Plan:
        """Plan the pending requests of ``snapshot``."""

    def params(self) -> dict:
        """The algorithm's parameters, for the results and the configuration hash."""
        return asdict(self.parameters) if is_dataclass(self.parameters) else {}
