"""An algorithm's parameters as the command line sees them: listed, described, parsed from text.

Every algorithm keeps its parameters in a frozen dataclass
(:attr:`~hyperdvrp.core.Algorithm.parameters_class`) whose fields declare
their range and help text (:func:`~._param_validation.param`).  This module
reads the types and defaults from the dataclass and the rest from the
fields' metadata, so ``hyperdvrp algorithms`` and ``--param NAME=VALUE``
never drift from the code, and the dataclass alone checks the values.
"""

from __future__ import annotations

import math
import typing
from collections.abc import Iterable
from dataclasses import MISSING, dataclass, fields
from typing import Any

from ..core._errors import HyperdvrpError
from ._registry import algorithm_class

__all__ = ["ParameterError", "ParameterSpec", "parameter_specs", "parse_params", "split_assignment"]

_TRUE = {"true", "yes", "on", "1"}
_FALSE = {"false", "no", "off", "0"}


class ParameterError(HyperdvrpError, ValueError):
    """A parameter name an algorithm does not have, or a value it does not accept."""


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: its name, its type as the user types it, its default, what it does, what it takes."""

    name: str
    type: str
    default: Any
    description: str
    range: str = ""


def _base_type(hint: Any) -> tuple[type, bool]:
    """``(int, False)`` for ``int``; ``(float, True)`` for ``float | None``."""
    args = typing.get_args(hint)
    if not args:
        return hint, False
    rest = [a for a in args if a is not type(None)]
    if len(rest) != 1 or len(rest) == len(args):
        raise TypeError(f"parameters must be of one type or that type or None, not {hint}")
    return rest[0], True


#: how a type reads in the listing and the errors
_LABELS = {int: "integer", float: "number", bool: "true|false", str: "text"}


def _type_label(hint: Any) -> str:
    base, optional = _base_type(hint)
    return _LABELS.get(base, base.__name__) + ("|none" if optional else "")


def _hints(name: str) -> tuple[type | None, dict[str, Any]]:
    cls = algorithm_class(name).parameters_class
    return cls, (typing.get_type_hints(cls) if cls is not None else {})


def parameter_specs(name: str) -> list[ParameterSpec]:
    """The parameters of the algorithm registered as ``name``, in declaration order.

    Raises
    ------
    hyperdvrp.algorithms.UnknownAlgorithmError
        For a name that is not registered.
    """
    cls, hints = _hints(name)
    if cls is None:
        return []
    specs = []
    for f in fields(cls):
        default = f.default_factory() if f.default is MISSING and callable(f.default_factory) else f.default
        interval = f.metadata.get("range")
        specs.append(
            ParameterSpec(
                f.name,
                _type_label(hints[f.name]),
                default,
                f.metadata.get("help", ""),
                "" if interval is None else str(interval),
            )
        )
    return specs


def _convert(text: str, hint: Any, where: str) -> Any:
    base, optional = _base_type(hint)
    word = text.strip().lower()
    if optional and word == "none":
        return None
    if base is bool:
        if word in _TRUE | _FALSE:
            return word in _TRUE
        raise ParameterError(f"{where}: expected true or false, got {text!r}")
    try:
        value = base(text.strip())
    except ValueError:
        raise ParameterError(f"{where}: expected {_type_label(hint)}, got {text!r}") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise ParameterError(f"{where}: expected a finite number, got {text!r}")
    return value


def split_assignment(item: str) -> tuple[str, str]:
    """``"particles=40"`` -> ``("particles", "40")``."""
    key, sep, value = item.partition("=")
    if not sep or not key.strip() or not value.strip():
        raise ParameterError(f"--param {item!r}: expected NAME=VALUE, like particles=40")
    return key.strip().lower(), value


def parse_params(name: str, items: Iterable[str]) -> dict[str, Any]:
    """Typed parameters of algorithm ``name`` from ``NAME=VALUE`` strings.

    A name may carry the algorithm as a prefix (``2mpso.particles=40``), as
    the experiment grid's ``--param`` does.  Values take the field's type (``true``/``false`` for flags, ``none``
    where the field allows it).  The whole set is checked by building the
    parameters dataclass, so a value out of range fails here, before any run.

    Raises
    ------
    ParameterError
        For a malformed item, another algorithm's prefix, an unknown or
        repeated name, a value of the wrong type, or one the dataclass rejects.
    """
    cls, hints = _hints(name)
    values: dict[str, Any] = {}
    for item in items:
        key, text = split_assignment(item)
        prefix, dot, bare = key.rpartition(".")
        if dot:
            if prefix != name:
                raise ParameterError(f"--param {item}: a parameter of {prefix}, not of {name}")
            key = bare
        if cls is None:
            raise ParameterError(f"--param {item}: {name} takes no parameters")
        if key not in hints:
            raise ParameterError(
                f"--param {item}: {name} has no parameter {key!r}; "
                f"its parameters are {', '.join(f.name for f in fields(cls))}"
            )
        if key in values:
            raise ParameterError(f"--param {item}: {key} is given twice")
        values[key] = _convert(text, hints[key], f"--param {item}")
    if cls is not None and values:
        try:
            cls(**values)
        except ValueError as exc:
            raise ParameterError(f"{name}: {exc}") from None
    return values
