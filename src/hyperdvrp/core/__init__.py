"""The problem: instances, schedules, the simulator and its interface, validation, limits and errors.

The layer at the bottom: it imports nothing else from hyperdvrp.
"""

from ._errors import HyperdvrpError, LocatedError
from ._instance import (
    BENCHMARKS,
    DEFAULT_MAX_VISITS,
    AmbiguousInstanceError,
    Instance,
    InstanceDataError,
    InstanceFormatError,
    UnknownInstanceError,
    instance_key,
    load_instance,
    read_instance,
    resolve_instance,
)
from ._interface import Algorithm, ConfigError, Dispatch, KnownDay, Plan, SimulationConfig, Snapshot, VehicleState
from ._limits import (
    MAX_BUDGET,
    MAX_CONNECT_TIMEOUT,
    MAX_GRID_RUNS,
    MAX_RUNS_PER_CELL,
    MAX_SEED,
    MAX_SLICES,
    LimitError,
)
from ._reference import paper_table2, paper_table3, static_bks
from ._schedule import Rejection, Route, Schedule, Stop
from ._simulation import (
    Admission,
    CommittedStop,
    DayClosedError,
    DaySimulation,
    PlanError,
    Request,
    Result,
    SliceReport,
    known_at_start,
    reveal_slices,
    simulate,
)
from ._validate import InfeasibleScheduleError, check_schedule, validate

__all__ = [
    "Admission",
    "Algorithm",
    "AmbiguousInstanceError",
    "BENCHMARKS",
    "check_schedule",
    "CommittedStop",
    "ConfigError",
    "DayClosedError",
    "DaySimulation",
    "DEFAULT_MAX_VISITS",
    "Dispatch",
    "HyperdvrpError",
    "InfeasibleScheduleError",
    "Instance",
    "instance_key",
    "InstanceDataError",
    "InstanceFormatError",
    "known_at_start",
    "KnownDay",
    "LimitError",
    "load_instance",
    "LocatedError",
    "MAX_BUDGET",
    "MAX_CONNECT_TIMEOUT",
    "MAX_GRID_RUNS",
    "MAX_RUNS_PER_CELL",
    "MAX_SEED",
    "MAX_SLICES",
    "paper_table2",
    "paper_table3",
    "Plan",
    "PlanError",
    "read_instance",
    "Rejection",
    "Request",
    "resolve_instance",
    "Result",
    "reveal_slices",
    "Route",
    "Schedule",
    "simulate",
    "SimulationConfig",
    "SliceReport",
    "Snapshot",
    "static_bks",
    "Stop",
    "UnknownInstanceError",
    "validate",
    "VehicleState",
]
