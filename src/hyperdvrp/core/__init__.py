"""The problem: instances, schedules, the simulator and its interface, validation, limits and errors.

The layer at the bottom: it imports nothing else from hyperdvrp.
"""

from ._errors import HyperdvrpError, LocatedError
from ._limits import (
    LimitError,
    MAX_SLICES,
    MAX_RUNS_PER_CELL,
    MAX_GRID_RUNS,
    MAX_BUDGET,
    MAX_SEED,
    MAX_CONNECT_TIMEOUT,
)
from ._instance import (
    Instance,
    InstanceFormatError,
    UnknownInstanceError,
    AmbiguousInstanceError,
    InstanceDataError,
    DEFAULT_MAX_VISITS,
    resolve_instance,
    BENCHMARKS,
    read_instance,
    load_instance,
    instance_key,
)
from ._schedule import Stop, Route, Rejection, Schedule
from ._interface import Dispatch, ConfigError, SimulationConfig, KnownDay, VehicleState, Snapshot, Plan, Algorithm
from ._simulation import (
    PlanError,
    DayClosedError,
    Request,
    Admission,
    CommittedStop,
    SliceReport,
    Result,
    DaySimulation,
    known_at_start,
    reveal_slices,
    simulate,
)
from ._validate import validate, check_schedule, InfeasibleScheduleError
from ._reference import static_bks, paper_table2, paper_table3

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
