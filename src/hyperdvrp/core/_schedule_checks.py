"""Checks of a schedule's numbers on their own, before any rule of the problem.

Every comparison with NaN is false, so a validator that only compares
(``arrival < ready``) passes a NaN arrival.  :func:`finite_violations` is the
pure, instance-free first step of validation: every time, load and distance
of a schedule must be a finite, non-negative number, and every request id an
integer.  :func:`hyperdvrp.core._validate.validate` is meant to call it first and
report what it finds with its other violations.
"""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Any

__all__ = ["finite_violations"]


def _bad_number(value: Any) -> str | None:
    """Why ``value`` is not a finite non-negative number, or ``None`` if it is one."""
    if isinstance(value, bool) or not isinstance(value, Real):
        return f"is not a number ({type(value).__name__})"
    x = float(value)
    if math.isnan(x):
        return "is NaN"
    if math.isinf(x):
        return "is infinite"
    if x < 0:
        return f"is negative ({x:g})"
    return None


def finite_violations(schedule: Any) -> list[str]:
    """Every time, load, distance or id of ``schedule`` that is not a finite non-negative number.

    Parameters
    ----------
    schedule
        A :class:`hyperdvrp.core._schedule.Schedule` (anything with ``routes`` of
        objects with ``depart``, ``return_time``, ``load``, ``distance`` and
        ``stops`` of ``request``, ``arrival``, ``start``; and, if it has one,
        ``rejected`` entries with a ``request`` and a ``time``).

    Returns
    -------
    list of str
        One readable message per bad value, in the validator's wording
        (``route 3 ...``); empty when every number is usable.
    """
    out: list[str] = []
    for k, route in enumerate(getattr(schedule, "routes", ())):
        tag = f"route {k}"
        for label, attr in (
            ("departure", "depart"),
            ("return time", "return_time"),
            ("load", "load"),
            ("distance", "distance"),
        ):
            why = _bad_number(getattr(route, attr, None))
            if why:
                out.append(f"{tag}: its {label} {why}")
        for j, stop in enumerate(getattr(route, "stops", ())):
            request = getattr(stop, "request", None)
            if isinstance(request, bool) or not isinstance(request, Integral):
                out.append(f"{tag}, stop {j}: the request id is not an integer")
                who = f"stop {j}"
            else:
                who = f"request {int(request)}"
            for label, attr in (("arrival", "arrival"), ("service start", "start")):
                why = _bad_number(getattr(stop, attr, None))
                if why:
                    out.append(f"{tag}, {who}: its {label} {why}")
    for j, entry in enumerate(getattr(schedule, "rejected", None) or ()):
        request = entry.get("request") if isinstance(entry, dict) else getattr(entry, "request", None)
        time = entry.get("time") if isinstance(entry, dict) else getattr(entry, "time", None)
        if isinstance(request, bool) or not isinstance(request, Integral):
            out.append(f"rejection {j}: the request id is not an integer")
        why = _bad_number(time)
        if why:
            out.append(f"rejection {j}: its time {why}")
    return out
