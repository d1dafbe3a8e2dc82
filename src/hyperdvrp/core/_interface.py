"""The one interface between the simulator and the algorithms.

An algorithm sees the day only through what this module defines: the
simulation settings, a :class:`KnownDay` (the depot, the fleet and the
requests revealed so far), a :class:`Snapshot` per time slice, and the
:class:`Plan` it answers with.  Non-anticipation holds by construction: a
:class:`KnownDay` holds arrays over the revealed requests only, indexed by
*known index* (0 is the depot, ``1..k`` the revealed requests in the order
they were revealed), so a request that has not been revealed has no index,
no location and no demand an algorithm could read.  Known indices never
change once given, so an algorithm may carry them from one slice to the
next; the simulator maps them back to request ids.
"""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass, field, is_dataclass
from typing import Any, ClassVar, Literal

import numpy as np

from ._errors import HyperdvrpError
from ._limits import MAX_SLICES
from .constants import MIN_EXTENT

__all__ = [
    "Dispatch",
    "ConfigError",
    "SimulationConfig",
    "KnownDay",
    "VehicleState",
    "Snapshot",
    "Plan",
    "Algorithm",
]

Dispatch = Literal["early", "late"]


class ConfigError(HyperdvrpError, ValueError):
    """A simulation parameter out of its range."""


@dataclass(frozen=True)
class SimulationConfig:
    """Parameters of the dynamic simulation.

    Parameters
    ----------
    slices
        Number of time slices ``n_ts``; the algorithm optimizes once per slice.
    cutoff
        Cut-off ratio ``T_co``: requests arriving after ``cutoff*T`` are known
        at the start of the day (the benchmarks' convention).
    advance
        Advance-commitment ratio ``T_ac``: a stop is committed when its vehicle
        must leave for it before the next slice plus ``advance*T``.
    budget
        Fitness evaluations for the whole day, split evenly over the slices.
    dispatch
        ``"late"`` (wait at the depot while the route still fits) or ``"early"``.
    """

    slices: int = 25
    cutoff: float = 0.5
    advance: float = 0.0
    budget: int = 1_000_000
    dispatch: Dispatch = "late"

    def __post_init__(self) -> None:
        if isinstance(self.slices, bool) or not isinstance(self.slices, int) or self.slices < 1:
            raise ConfigError(f"slices must be a positive integer, got {self.slices!r}")
        if self.slices > MAX_SLICES:
            raise ConfigError(f"slices {self.slices} is more than the {MAX_SLICES} supported; use fewer slices")
        for name in ("cutoff", "advance"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ConfigError(f"{name} must be a finite number, got {value!r}")
        if not 0.0 <= self.cutoff < 1.0:
            raise ConfigError(f"cutoff must be in [0, 1), got {self.cutoff!r}")
        if math.ceil(self.cutoff * self.slices) > self.slices - 1 and self.cutoff > 0:
            raise ConfigError(
                f"cutoff {self.cutoff} with {self.slices} slices reveals requests at the last slice "
                "boundary or later, leaving no time to serve them; use more slices or an earlier cut-off"
            )
        if not 0.0 <= self.advance <= 1.0:
            raise ConfigError(f"advance must be in [0, 1], got {self.advance!r}")
        if isinstance(self.budget, bool) or not isinstance(self.budget, int) or self.budget < 0:
            raise ConfigError(f"budget must be a non-negative integer, got {self.budget!r}")
        if self.dispatch not in ("early", "late"):
            raise ConfigError(f"dispatch must be 'early' or 'late', got {self.dispatch!r}")

    def slice_budget(self, s: int) -> int:
        """Evaluations for slice ``s``: an even share, the remainder to the first slices."""
        q, r = divmod(self.budget, self.slices)
        return q + (1 if s < r else 0)

    def slice_start(self, s: int, day_length: float) -> float:
        """Start ``t_s = s*T/n_ts`` of slice ``s``."""
        return s * day_length / self.slices

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True, eq=False)
class KnownDay:
    """What a dispatcher knows at one moment: the day's constants and the revealed requests.

    Every array is indexed by known index: entry 0 is the depot, entries
    ``1..n_requests`` the revealed requests in reveal order.  The arrays are
    read-only.

    Attributes
    ----------
    capacity, day_length
        Vehicle capacity ``Q`` and end of the working day ``T``; the fleet is
        homogeneous and as large as needed.
    coords
        ``(k+1, 2)`` locations.
    demand, service
        ``(k+1,)`` cargo sizes and service durations (0 for the depot).
    reveal_time
        ``(k+1,)`` time at which each request became known (0 for the depot).
    distances
        ``(k+1, k+1)`` Euclidean distances; travel time equals distance.
    """

    capacity: float
    day_length: float
    coords: np.ndarray
    demand: np.ndarray
    service: np.ndarray
    reveal_time: np.ndarray
    distances: np.ndarray

    def __post_init__(self) -> None:
        for arr in (self.coords, self.demand, self.service, self.reveal_time, self.distances):
            arr.setflags(write=False)

    @property
    def n_requests(self) -> int:
        """Number of revealed requests ``k``."""
        return self.coords.shape[0] - 1

    def extent(self) -> float:
        """Largest side of the bounding box of the depot and the revealed requests (at least ``MIN_EXTENT``)."""
        return max(float(np.ptp(self.coords, axis=0).max()), MIN_EXTENT)


@dataclass(frozen=True)
class VehicleState:
    """A vehicle with committed stops, as the optimizer sees it.

    ``committed`` are known indices; ``position`` is the known index of its
    last committed stop and ``free_at`` the time it has served it; new stops
    can only be appended after that.
    """

    committed: tuple[int, ...]
    position: int
    free_at: float
    load: float


@dataclass(frozen=True)
class Snapshot:
    """The frozen world the optimizer plans on at the start of a time slice.

    Attributes
    ----------
    day
        What is known at ``time``: every index below refers to it.
    time
        Current time ``t_s``.
    slice_index, n_slices
        Which slice this is, of how many.
    vehicles
        Vehicles that already have committed stops, in a fixed order.
    pending
        Revealed, accepted, not yet committed requests: every one must appear in the plan.
    new
        The requests revealed at this slice (a subset of ``pending``).
    budget
        Fitness evaluations this slice may spend.
    config
        The simulation parameters.
    deadline
        :func:`time.monotonic` time by which the plan is due (the real
        clock's slice deadline), or ``None`` when only the budget limits it.
    previous
        The previous slice's plan minus what it committed, as the simulator
        executes from it: route ``i < len(vehicles)`` continues vehicle ``i``,
        the others are routes not yet on the road.  It holds the pending
        requests of the previous slice (not the new ones).  An algorithm that
        did not plan the previous slice (:meth:`handover`) starts from it:
        that is how arms hand over within a day.
    """

    day: KnownDay
    time: float
    slice_index: int
    n_slices: int
    vehicles: tuple[VehicleState, ...]
    pending: np.ndarray
    new: np.ndarray
    budget: int
    config: SimulationConfig
    deadline: float | None = None
    previous: tuple[tuple[int, ...], ...] = ()

    def handover(self, planned: int) -> bool:
        """Whether an algorithm whose last planned slice was ``planned`` must start from :attr:`previous`.

        True when another algorithm planned the previous slice: an
        algorithm's own state is then stale.  An algorithm that plans every
        slice of its day never takes this path.
        """
        return self.slice_index > 0 and planned != self.slice_index - 1

    def out_of_time(self) -> bool:
        """Whether the slice's deadline has passed: an optimizer checks this between iterations."""
        return self.deadline is not None and time.monotonic() >= self.deadline

    @property
    def capacity(self) -> float:
        return float(self.day.capacity)

    def start_nodes(self) -> np.ndarray:
        """Where each existing vehicle's free part starts (int64)."""
        return np.array([v.position for v in self.vehicles], dtype=np.int64)

    def start_times(self) -> np.ndarray:
        """Earliest time each existing vehicle can leave toward a new stop."""
        return np.array([max(v.free_at, self.time) for v in self.vehicles], dtype=np.float64)

    def start_loads(self) -> np.ndarray:
        """Load already committed to each existing vehicle."""
        return np.array([v.load for v in self.vehicles], dtype=np.float64)


@dataclass(frozen=True)
class Plan:
    """An optimizer's answer: the free stops of every vehicle, in order, as known indices.

    ``routes[i]`` for ``i < len(snapshot.vehicles)`` is appended after the
    committed stops of vehicle ``i``; further lists are new vehicles leaving
    the depot.  ``evaluations`` is the number of fitness evaluations spent.
    ``leave_by`` maps a new vehicle's route index to the latest time it may
    leave the depot: a plan that expects its route to take on more stops
    than it holds yet (2MPSO's sampled requests) sends it off early enough
    for them.  Under late dispatch the vehicle leaves at the earlier of that
    time and the last one at which its route still fits in the day; early
    dispatch sends it at once anyway.
    """

    routes: list[list[int]]
    evaluations: int = 0
    leave_by: dict[int, float] = field(default_factory=dict)


class Algorithm(ABC):
    """A dynamic VRP optimizer driven by the simulator.

    The simulator calls :meth:`start` once at the beginning of the day with
    what is known then, then :meth:`optimize` at every time slice with a
    frozen :class:`Snapshot`; the returned :class:`Plan` must place every
    pending request exactly once, keep every route feasible (capacity, back
    by the end of the day) and spend no more than ``snapshot.budget`` fitness
    evaluations.  State kept between calls is the algorithm's knowledge
    transfer.
    """

    #: registry name (``"greedy"``, ``"2mpso"``, ``"memso"``)
    name: ClassVar[str]
    #: the name in tables and figures, as the papers write it (``"2MPSO"``); the registry name if not set
    label: ClassVar[str]
    #: the prefix of the algorithm's columns in results tables (``twompso_avg``); the registry name if not set
    column: ClassVar[str]
    #: simulation settings this algorithm was published with (override SimulationConfig defaults)
    config_defaults: ClassVar[dict] = {}
    #: frozen dataclass of the algorithm's parameters (``None``: it has none)
    parameters_class: ClassVar[type | None] = None
    #: the instance of :attr:`parameters_class` (``None`` without one); subclasses narrow the type
    parameters: Any

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        name = cls.__dict__.get("name")
        if isinstance(name, str):
            cls.label = cls.__dict__.get("label", name)
            cls.column = cls.__dict__.get("column", name)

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

    def start(self, day: KnownDay, config: SimulationConfig, rng: np.random.Generator) -> None:
        """Begin a new day knowing ``day`` (the requests known at ``t = 0``).

        ``rng`` is the only source of randomness allowed.
        """
        self.config = config
        self.rng = rng

    @abstractmethod
    def optimize(self, snapshot: Snapshot) -> Plan:
        """Plan the pending requests of ``snapshot``."""

    def discard(self) -> None:
        """The last plan was not executed (a race took another member's): start the next slice from the executed one.

        The algorithms keep the last slice they planned in ``_planned``;
        forgetting it sends the next :meth:`optimize` down the handover path
        (:meth:`Snapshot.handover`), from :attr:`Snapshot.previous`.
        """
        self._planned = -1

    def params(self) -> dict:
        """The algorithm's parameters, for the results and the configuration hash."""
        p = self.parameters
        return asdict(p) if is_dataclass(p) and not isinstance(p, type) else {}
