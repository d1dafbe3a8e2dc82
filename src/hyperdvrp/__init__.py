"""hyperdvrp: the Dynamic VRP with 2MPSO, MEMSO and the PSO hyper-heuristic.

The layers, bottom up: :mod:`~hyperdvrp.core` (the problem and the
simulator), :mod:`~hyperdvrp.algorithms`, :mod:`~hyperdvrp.selection` (the
choice of algorithm), :mod:`~hyperdvrp.plotting`,
:mod:`~hyperdvrp.experiments`, and the command line :mod:`~hyperdvrp.cli`.
"""

from .algorithms import default_config, solve
from .core import (
    BENCHMARKS,
    Algorithm,
    DaySimulation,
    InfeasibleScheduleError,
    Instance,
    InstanceFormatError,
    KnownDay,
    Plan,
    Request,
    Result,
    SimulationConfig,
    Snapshot,
    check_schedule,
    load_instance,
    read_instance,
    simulate,
    validate,
)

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
