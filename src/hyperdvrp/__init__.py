"""hyperdvrp: the Dynamic VRP with 2MPSO, MEMSO and the PSO hyper-heuristic."""

from .instance import BENCHMARKS, Instance, InstanceFormatError, load_instance, read_instance
from .interface import Algorithm, KnownDay, Plan, SimulationConfig, Snapshot
from .simulation import DaySimulation, Request, Result, simulate
from .solver import default_config, solve
from .validate import InfeasibleScheduleError, check_schedule, validate

__version__ = "0.1.0"

__all__ = [
    "Algorithm",
    "BENCHMARKS",
    "DaySimulation",
    "KnownDay",
    "Request",
    "Instance",
    "InstanceFormatError",
    "InfeasibleScheduleError",
    "Plan",
    "Result",
    "SimulationConfig",
    "Snapshot",
    "check_schedule",
    "default_config",
    "load_instance",
    "read_instance",
    "simulate",
    "solve",
    "validate",
    "__version__",
]
