"""Arms of a portfolio: an algorithm with its parameters and its simulation settings, under one name.

A hyper-heuristic chooses among arms, not among algorithms: "2MPSO that
dispatches early" and "2MPSO" are two arms of one algorithm.  An arm is
named in a TOML file::

    [arms.2mpso]
    algorithm = "2mpso"

    [arms.2mpso-early]
    algorithm = "2mpso"
    dispatch = "early"        # a simulation setting
    advance = 0.1

    [arms.hgs]
    algorithm = "hgs"
    iterations = 40           # anything else is a parameter of the algorithm

or on the command line as ``NAME=ALGORITHM:KEY=VALUE,KEY=VALUE``.  The keys
in :data:`SETTINGS` are simulation settings; every other key is one of the
algorithm's declared parameters (``hyperdvrp algorithms``), checked by the
algorithm's own parameter dataclass.  An arm that sets no budget takes the
budget of the command (the paper's 10^6 evaluations by default), so the
PSOs of one portfolio are compared at the same number of evaluations.

:data:`DEFAULT_ARMS` is the paper's pair at its published settings: with it,
every portfolio command is the paper's two-algorithm experiment.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..algorithms._parameters import ParameterError, parse_params
from ..algorithms._registry import UnknownAlgorithmError, algorithm_class, make_algorithm
from ..algorithms._solve import default_config
from ..core._errors import HyperdvrpError, shorten
from ..core._interface import ConfigError
from ..core._simulation import SimulationConfig

__all__ = ["SETTINGS", "Arm", "ArmsError", "DEFAULT_ARMS", "parse_arm", "read_arms", "arms_from"]

#: the keys of an arm that are simulation settings rather than algorithm parameters
SETTINGS: tuple[str, ...] = ("budget", "slices", "cutoff", "advance", "dispatch")

_NAME_CHARS = set("abcdefghijklmnopqrstuvwxyz0123456789-_.")


class ArmsError(HyperdvrpError):
    """An arms file or ``--arms`` item that does not define a portfolio."""


@dataclass(frozen=True)
class Arm:
    """One member of a portfolio.

    ``params`` and ``settings`` hold only what was given; the rest are the
    algorithm's defaults (its published simulation settings).
    """

    name: str
    algorithm: str
    params: Mapping[str, Any] = field(default_factory=dict)
    settings: Mapping[str, Any] = field(default_factory=dict)

    def config(self, **day: Any) -> SimulationConfig:
        """The arm's simulation settings; ``day`` (a corpus day's cut-off, the command's budget) fills the gaps.

        The arm's own settings win over ``day`` except for ``cutoff`` given
        by a day: a day's cut-off says which requests its morning knows, so
        it is part of the day, not of the way it is planned.
        """
        merged = {k: v for k, v in day.items() if v is not None}
        for key, value in self.settings.items():
            if key == "cutoff" and day.get("cutoff") is not None:
                continue
            merged[key] = value
        return default_config(self.algorithm, **merged)

    def full_params(self) -> dict[str, Any]:
        """Every parameter of the algorithm, defaults included (what a run's configuration hash covers)."""
        return make_algorithm(self.algorithm, **dict(self.params)).params()

    def describe(self) -> str:
        """``2mpso (dispatch=early, particles=40)``: the algorithm and what differs from its defaults."""
        given = [f"{k}={v}" for k, v in {**dict(self.settings), **dict(self.params)}.items()]
        return self.algorithm + (f" ({', '.join(given)})" if given else " (published settings)")

    @property
    def resource(self) -> str:
        """What the arm's budget counts, for every table: PSO evaluations, or HGS iterations."""
        return "HGS iterations (capped per slice)" if self.algorithm == "hgs" else "fitness evaluations"


#: the paper's pair at its published settings
DEFAULT_ARMS: tuple[Arm, ...] = (Arm("2mpso", "2mpso"), Arm("memso", "memso"))


def _check_name(name: str, where: str) -> str:
    if not isinstance(name, str) or not name or not set(name.lower()) <= _NAME_CHARS:
        raise ArmsError(f"{where}: an arm's name is letters, digits, '-', '_' or '.', got {shorten(str(name))!r}")
    return name.lower()


def _build(name: str, values: Mapping[str, Any], where: str) -> Arm:
    """An arm from typed values; ``where`` starts every error (file and arm, or the ``--arms`` item)."""
    algorithm = values.get("algorithm")
    if not isinstance(algorithm, str):
        raise ArmsError(f"{where}: field 'algorithm' is missing (one of the registered algorithms)")
    try:
        algorithm_class(algorithm)
    except UnknownAlgorithmError as exc:
        raise ArmsError(f"{where}: field 'algorithm': {exc}") from None
    settings = {k: values[k] for k in SETTINGS if k in values}
    params = {k: v for k, v in values.items() if k != "algorithm" and k not in SETTINGS}
    if "budget" in settings and isinstance(settings["budget"], float) and settings["budget"].is_integer():
        settings["budget"] = int(settings["budget"])  # 1e5 in TOML is a float
    arm = Arm(name, algorithm.lower(), params, settings)
    try:
        arm.config()
    except (ConfigError, TypeError, ValueError) as exc:
        raise ArmsError(f"{where}: {exc}") from None
    try:
        arm.full_params()
    except TypeError as exc:
        unknown = next((k for k in params if f"'{k}'" in str(exc)), None)
        if unknown is None:
            raise ArmsError(f"{where}: {exc}") from None
        raise ArmsError(
            f"{where}: field {unknown!r} is neither a simulation setting ({', '.join(SETTINGS)}) nor a parameter "
            f"of {algorithm} (see 'hyperdvrp algorithms')"
        ) from None
    except ValueError as exc:
        raise ArmsError(f"{where}: {exc}") from None
    return arm


def _unique(arms: Sequence[Arm], where: str) -> tuple[Arm, ...]:
    if not arms:
        raise ArmsError(f"{where}: no arms defined")
    seen: set[str] = set()
    for arm in arms:
        if arm.name in seen:
            raise ArmsError(f"{where}: arm {arm.name!r} is defined twice")
        seen.add(arm.name)
    return tuple(arms)


def read_arms(path: str | Path) -> tuple[Arm, ...]:
    """The arms of a TOML file (``[arms.NAME]`` tables, see the module's docstring), in file order.

    Raises
    ------
    ArmsError
        One sentence naming the file and the arm and field at fault.
    """
    path = Path(path)
    shown = shorten(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ArmsError(f"{shown}: no such arms file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ArmsError(f"{shown}: cannot read the arms file ({type(exc).__name__})") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ArmsError(f"{shown}: not valid TOML ({exc})") from None
    stray = sorted(set(doc) - {"arms"})
    if stray:
        raise ArmsError(f"{shown}: unknown top-level field {stray[0]!r}; arms are tables [arms.NAME]")
    table = doc.get("arms")
    if not isinstance(table, dict) or not table:
        raise ArmsError(f'{shown}: no arms defined; write one table [arms.NAME] with algorithm = "..." per arm')
    arms = []
    for raw, values in table.items():
        where = f"{shown}: arm {raw!r}"
        name = _check_name(raw, where)
        if not isinstance(values, dict):
            raise ArmsError(f'{where}: expected a table with at least algorithm = "..."')
        arms.append(_build(name, values, where))
    return _unique(arms, shown)


def parse_arm(text: str) -> Arm:
    """An arm from ``NAME=ALGORITHM:KEY=VALUE,...`` (``2mpso-early=2mpso:dispatch=early``).

    Values take the type the setting or the parameter declares.
    """
    where = f"--arm {shorten(text)!r}"
    name, sep, rest = text.partition("=")
    if not sep or not rest:
        raise ArmsError(f"{where}: expected NAME=ALGORITHM or NAME=ALGORITHM:KEY=VALUE,...")
    name = _check_name(name.strip(), where)
    algorithm, _, assignments = rest.partition(":")
    algorithm = algorithm.strip().lower()
    try:
        algorithm_class(algorithm)
    except UnknownAlgorithmError as exc:
        raise ArmsError(f"{where}: {exc}") from None
    items = [a for a in assignments.split(",") if a.strip()]
    settings: dict[str, Any] = {}
    others = []
    for item in items:
        key, eq, value = item.partition("=")
        key = key.strip().lower()
        if not eq or not key or not value.strip():
            raise ArmsError(f"{where}: expected KEY=VALUE, got {shorten(item)!r}")
        if key in SETTINGS:
            settings[key] = _setting(key, value.strip(), where)
        else:
            others.append(f"{key}={value}")
    try:
        params = parse_params(algorithm, others)
    except ParameterError as exc:
        raise ArmsError(f"{where}: {exc}") from None
    return _build(name, {"algorithm": algorithm, **settings, **params}, where)


def _setting(key: str, text: str, where: str) -> Any:
    if key == "dispatch":
        return text.lower()
    try:
        number = float(text)
    except ValueError:
        raise ArmsError(f"{where}: {key} must be a number, got {shorten(text)!r}") from None
    if key in ("budget", "slices"):
        if not number.is_integer():
            raise ArmsError(f"{where}: {key} must be a whole number, got {shorten(text)!r}")
        return int(number)
    return number


def arms_from(file: str | Path | None = None, items: Iterable[str] = ()) -> tuple[Arm, ...]:
    """The portfolio of a command: a file's arms, then the ``--arms`` items; :data:`DEFAULT_ARMS` if neither."""
    arms = list(read_arms(file)) if file is not None else []
    arms += [parse_arm(item) for item in items]
    return _unique(arms, "the portfolio") if arms else DEFAULT_ARMS
