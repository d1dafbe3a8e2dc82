"""One call from names to a checked result: the entry point of the API and the CLI."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import fields, replace
from numbers import Real
from pathlib import Path

from ..core._instance import Instance, load_instance
from ..core._limits import check_budget, check_seed, check_slices
from ..core._simulation import Result, SimulationConfig, simulate
from ..core._validate import check_schedule
from ._registry import ALGORITHMS, Algorithm, algorithm_class

__all__ = ["default_config", "solve"]


def default_config(algorithm: str, **overrides) -> SimulationConfig:
    """The simulation settings ``algorithm`` was published with, then ``overrides``.

    ``None`` values in ``overrides`` are ignored, so CLI options left unset
    keep the algorithm's defaults.
    """
    base = SimulationConfig(**algorithm_class(algorithm).config_defaults)
    names = {f.name for f in fields(SimulationConfig)}
    unknown = set(overrides) - names
    if unknown:
        raise TypeError(f"unknown simulation settings: {', '.join(sorted(unknown))}")
    given = {k: v for k, v in overrides.items() if v is not None}
    return replace(base, **given) if given else base


def _algorithm(algorithm: object, params: dict | None) -> Algorithm:
    """The algorithm object ``solve`` runs: from a registered name, an :class:`Algorithm` class or instance."""
    if params is not None and not isinstance(params, dict):
        raise TypeError(f"params must be a dict of the algorithm's parameters, got {type(params).__name__}")
    if isinstance(algorithm, str):
        return algorithm_class(algorithm)(**(params or {}))
    if isinstance(algorithm, type) and issubclass(algorithm, Algorithm):
        return algorithm(**(params or {}))
    if isinstance(algorithm, Algorithm):
        if params:
            raise ValueError(
                "params are for a registered name or an Algorithm class; an Algorithm instance "
                "already has its parameters"
            )
        return algorithm
    raise TypeError(
        f"algorithm must be a registered name ({', '.join(ALGORITHMS)}), an Algorithm subclass or an instance "
        f"of one, got {type(algorithm).__name__ if algorithm is not None else 'None'}"
    )


def _config_for(algo: Algorithm, overrides: dict) -> SimulationConfig:
    """The algorithm's published settings (its ``config_defaults``) with ``overrides``, checked."""
    names = {f.name for f in fields(SimulationConfig)}
    unknown = set(overrides) - names
    if unknown:
        raise TypeError(f"unknown simulation settings: {', '.join(sorted(unknown))}")
    given = {k: v for k, v in overrides.items() if v is not None}
    if "slices" in given:
        given["slices"] = check_slices(given["slices"])
    if "budget" in given:
        given["budget"] = check_budget(given["budget"])
    for key in ("cutoff", "advance"):
        if key in given and (isinstance(given[key], bool) or not isinstance(given[key], Real)):
            raise TypeError(f"{key} must be a number, got {type(given[key]).__name__}")
    base = SimulationConfig(**getattr(type(algo), "config_defaults", {}))
    return replace(base, **given) if given else base


def solve(
    instance: Instance | str | Path,
    algorithm: str | Algorithm | type[Algorithm] = "greedy",
    seed: int = 1,
    *,
    config: SimulationConfig | None = None,
    params: dict | None = None,
    progress: Callable[[int, int], None] | None = None,
    **overrides,
) -> Result:
    """Simulate one day of ``instance`` with ``algorithm`` and validate the schedule.

    Parameters
    ----------
    instance
        An :class:`Instance`, a shipped benchmark name (``"c50"``) or a file path.
    algorithm
        A registry name (``"greedy"``, ``"2mpso"``, ``"memso"``, ``"hgs"``), an
        :class:`~hyperdvrp.core._interface.Algorithm` subclass (made with
        ``params``) or an instance of one.
    seed
        Seed of the run, a non-negative integer; the same seed gives the same result.
    config
        Full simulation settings; by default the algorithm's own, updated
        with ``overrides`` (``slices=40``, ``budget=10_000``, ...).  Not
        together with ``overrides``.
    params
        Parameters of the algorithm (its parameter dataclass's fields).

    Raises
    ------
    TypeError, ValueError
        For an argument of the wrong kind or out of range (``algorithm=None``,
        ``config={}``, ``budget=True``, ``seed=-1``), with a sentence.
    hyperdvrp.core._validate.InfeasibleScheduleError
        If the executed schedule breaks any rule; a result is never infeasible.
    """
    if not isinstance(instance, (Instance, str, Path)):
        raise TypeError(f"instance must be an Instance, a benchmark name or a path, got {type(instance).__name__}")
    if config is not None and not isinstance(config, SimulationConfig):
        raise TypeError(
            f"config must be a SimulationConfig (hyperdvrp.default_config makes one), got {type(config).__name__}"
        )
    if config is not None and any(v is not None for v in overrides.values()):
        raise ValueError(f"give either config or settings ({', '.join(sorted(overrides))}), not both")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a callable progress(done, total), got {type(progress).__name__}")
    seed = check_seed(seed)
    algo = _algorithm(algorithm, params)
    cfg = config if config is not None else _config_for(algo, overrides)
    check_slices(cfg.slices)
    check_budget(cfg.budget)
    inst = load_instance(instance) if not isinstance(instance, Instance) else instance
    result = simulate(inst, algo, cfg, seed=seed, progress=progress)
    check_schedule(inst, result.schedule, cfg)
    return result
