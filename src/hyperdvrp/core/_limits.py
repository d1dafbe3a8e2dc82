"""The limits checked before any work starts, and the one-line errors that name them.

A request beyond one of these would not fail: it would run for days or
exhaust the memory before saying anything.  Each limit is a plain constant,
checked by the command line and by the API functions that plan work
(:func:`hyperdvrp.solve`, :func:`hyperdvrp.experiments._runner.plan_grid`); each
message says how to get round it.  The number of visits has its own limit,
:func:`hyperdvrp.core._instance.max_visits`, since it depends on the memory.
"""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Any

from ._errors import HyperdvrpError

__all__ = [
    "LimitError",
    "MAX_SLICES",
    "MAX_RUNS_PER_CELL",
    "MAX_GRID_RUNS",
    "MAX_BUDGET",
    "MAX_SEED",
    "MAX_CONNECT_TIMEOUT",
    "as_count",
    "check_slices",
    "check_seed",
    "check_budget",
]

#: time slices of one day: each is an optimization; the paper uses 25 and 40
MAX_SLICES = 10_000
#: runs of one (instance, algorithm) cell in one experiment; more: several experiments with --seed-start
MAX_RUNS_PER_CELL = 100_000
#: runs of a whole grid in one experiment
MAX_GRID_RUNS = 1_000_000
#: fitness evaluations of one run (a million takes seconds to minutes; this is days)
MAX_BUDGET = 10**12
#: seeds are stored as SQLite integers (signed 64 bit), with room for run numbers above the start
MAX_SEED = 2**62
#: seconds one may wait for a Dask scheduler
MAX_CONNECT_TIMEOUT = 3600.0


class LimitError(HyperdvrpError, ValueError):
    """A value beyond one of the limits, or not a value of the right kind."""


def as_count(value: Any, what: str, *, minimum: int = 0) -> int:
    """``value`` as an integer ``>= minimum``: ints and integral floats (``1e6``), not ``True`` or ``2.5``.

    Raises
    ------
    TypeError
        For a bool or a non-number.
    LimitError
        For a non-integral, non-finite or too small number.
    """
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"{what} must be an integer, got {type(value).__name__}")
    if not isinstance(value, Integral):
        x = float(value)
        if not math.isfinite(x) or not x.is_integer():
            raise LimitError(f"{what} must be an integer, got {x!r}")
        value = int(x)
    value = int(value)
    if value < minimum:
        raise LimitError(f"{what} must be at least {minimum}, got {value}")
    return value


def check_slices(slices: Any) -> int:
    n = as_count(slices, "slices", minimum=1)
    if n > MAX_SLICES:
        raise LimitError(
            f"slices {n} is more than the {MAX_SLICES} supported (each slice is an optimization "
            "of the day); use fewer slices: the budget is split over them anyway"
        )
    return n


def check_seed(seed: Any, what: str = "seed") -> int:
    n = as_count(seed, what, minimum=0)
    if n > MAX_SEED:
        raise LimitError(
            f"{what} {n} is more than {MAX_SEED} (2^62, what the results store can hold); use a smaller seed"
        )
    return n


def check_budget(budget: Any) -> int:
    n = as_count(budget, "budget", minimum=0)
    if n > MAX_BUDGET:
        raise LimitError(
            f"budget {n} is more than the {MAX_BUDGET:.0e} evaluations supported (days of "
            "computing for one run); use a smaller budget"
        )
    return n
