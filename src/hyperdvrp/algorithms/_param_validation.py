"""Parameters declared once: each dataclass field carries its range and its help text.

An algorithm's parameters are a frozen dataclass whose fields are made by
:func:`param`; :func:`check_ranges` (called from ``__post_init__``) refuses a
value outside its field's :class:`Interval`, and the command line reads the
ranges and help texts from the same metadata (:mod:`._parameters`), so nothing
is checked twice or read back from a docstring (scikit-learn's
``_param_validation`` in a dataclass).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Literal

__all__ = ["Interval", "param", "check_ranges"]


@dataclass(frozen=True)
class Interval:
    """The numbers from ``left`` to ``right`` (``None``: unbounded), ``closed`` at the ends it names."""

    left: float | None
    right: float | None = None
    closed: Literal["both", "left", "right", "neither"] = "both"

    def __contains__(self, value: float) -> bool:
        if self.left is not None and (
            value < self.left or (value == self.left and self.closed in ("right", "neither"))
        ):
            return False
        if self.right is not None and (
            value > self.right or (value == self.right and self.closed in ("left", "neither"))
        ):
            return False
        return True

    def __str__(self) -> str:
        left_closed = self.closed in ("both", "left")
        if self.right is None and self.left is not None:
            if self.left == 0:
                return "non-negative" if left_closed else "positive"
            return f"at least {self.left:g}" if left_closed else f"greater than {self.left:g}"
        lo = "-inf" if self.left is None else f"{self.left:g}"
        hi = f"{self.right:g}"
        return f"in {'[' if left_closed else '('}{lo}, {hi}{']' if self.closed in ('both', 'right') else ')'}"


def param(default: Any, help: str, range: Interval | None = None) -> Any:
    """A dataclass field with its default, what it does (``help``) and the values it takes (``range``)."""
    return field(default=default, metadata={"help": help, "range": range})


def check_ranges(parameters: Any) -> None:
    """Raise ``ValueError`` for the first field of ``parameters`` outside its declared range."""
    for f in fields(parameters):
        interval = f.metadata.get("range")
        value = getattr(parameters, f.name)
        if interval is None or value is None:
            continue
        if value not in interval:
            optional = f.default is None or "None" in str(f.type)
            raise ValueError(f"{f.name} must be {interval}{' or None' if optional else ''}, got {value}")
