"""``hyperdvrp validate``: check any schedule in the documented JSON against an instance.

The schedule may come from ``hyperdvrp solve --output`` or from any other
tool that writes the same JSON (``docs/format.md``): ``routes`` (each with
``depart``, ``return``, ``load``, ``distance`` and ``stops`` of ``request``,
``arrival``, ``start``), ``config`` (at least ``slices`` and ``cutoff``:
they fix when each request was revealed) and, optionally, ``rejected``.
A document that does not have that shape is a user error (exit 2, one
line); a schedule that breaks a rule lists its violations (exit 3).
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import fields
from numbers import Real
from pathlib import Path
from typing import Any

from ..core._errors import HyperdvrpError, path_is_file, printable, shorten
from ..core._instance import load_instance
from ..core._schedule import Rejection, Route, Schedule, Stop
from ..core._schedule_checks import finite_violations
from ..core._simulation import SimulationConfig
from ..core._validate import validate
from ..core.constants import VALIDATION_TOLERANCE

__all__ = ["register", "run", "read_schedule_json", "ScheduleFormatError"]


class ScheduleFormatError(HyperdvrpError, ValueError):
    """A schedule file that is not the documented JSON; the message names the file and the field."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "validate",
        help="check a schedule (JSON, ours or another tool's) against an instance",
        description="Check every rule of the problem on SCHEDULE.json, a schedule in the JSON that "
        "'hyperdvrp solve --output' writes (described in docs/format.md), whichever tool wrote it: "
        "each request served once, loads within the capacity, no departure toward a request before "
        "it is revealed, arrivals after travel, back by the end of the day, distances as reported; "
        "every time, load and distance a finite non-negative number. Exit 0 and the total distance "
        "if it is valid; exit 3 and one violation per line if not.",
    )
    p.add_argument("instance", help="the instance the schedule serves: a shipped benchmark name or a .vrp file")
    p.add_argument("schedule", metavar="SCHEDULE.json", help="the schedule to check")
    p.set_defaults(func=run)


def _fail(path: Path, where: str, problem: str) -> ScheduleFormatError:
    return ScheduleFormatError(f"{shorten(path)}: {where} {problem}; see docs/format.md for the schedule JSON")


def _object(value: Any, path: Path, where: str, keys: tuple[str, ...]) -> dict:
    if not isinstance(value, dict):
        raise _fail(path, where, "is not a JSON object")
    missing = [k for k in keys if k not in value]
    if missing:
        raise _fail(path, where, f"has no {', '.join(repr(k) for k in missing)}")
    return value


def _request_id(value: Any) -> Any:
    """JSON ``7`` or ``7.0`` -> 7; anything else stays as it is, for :func:`finite_violations` to name."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


def _config(data: dict, path: Path) -> SimulationConfig:
    cfg = data.get("config")
    if not isinstance(cfg, dict):
        raise _fail(
            path,
            "the document",
            "has no 'config' object (the validator needs its slices and cutoff to know when each request was revealed)",
        )
    known = {f.name for f in fields(SimulationConfig)}
    missing = [k for k in ("slices", "cutoff") if k not in cfg]
    if missing:
        raise _fail(path, "config", f"has no {', '.join(repr(k) for k in missing)}")
    given = {k: v for k, v in cfg.items() if k in known}
    if isinstance(given.get("slices"), float) and given["slices"].is_integer():
        given["slices"] = int(given["slices"])
    if isinstance(given.get("budget"), float) and given["budget"].is_integer():
        given["budget"] = int(given["budget"])
    try:
        return SimulationConfig(**given)
    except (TypeError, ValueError) as exc:
        raise _fail(path, "config", f"is not usable: {exc}") from None


def _build_schedule(routes: list[Route], rejected: list[dict] | None) -> Schedule:
    """The :class:`Schedule` with its rejections, values kept as written for :func:`finite_violations`."""
    rejections = tuple(Rejection(e["request"], e["time"], e.get("reason", "")) for e in rejected or ())
    return Schedule(tuple(routes), rejections)


def read_schedule_json(path: str | Path) -> tuple[Schedule, SimulationConfig, dict]:
    """Read a schedule file into ``(schedule, config, document)``.

    Values are kept as written (NaN stays NaN, a string stays a string) so
    that :func:`finite_violations` can report them; only the document's
    shape is checked here.

    Raises
    ------
    ScheduleFormatError
        If the file is not JSON or lacks a field of the documented format.
    """
    path = Path(path)
    if not path_is_file(path):
        raise ScheduleFormatError(f"{shorten(path)}: no such file")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise ScheduleFormatError(
            f"{shorten(path)}: not a UTF-8 text file; expected the schedule JSON described in docs/format.md"
        ) from None
    except OSError as exc:
        raise ScheduleFormatError(f"{shorten(path)}: {exc.strerror or exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ScheduleFormatError(f"{shorten(path)}:{exc.lineno}: not valid JSON ({exc.msg})") from None
    except RecursionError:
        raise ScheduleFormatError(f"{shorten(path)}: JSON nested too deeply") from None
    _object(data, path, "the document", ("routes",))
    if not isinstance(data["routes"], list):
        raise _fail(path, "'routes'", "is not a list")
    routes = []
    for k, r in enumerate(data["routes"]):
        r = _object(r, path, f"routes[{k}]", ("depart", "return", "load", "distance", "stops"))
        if not isinstance(r["stops"], list):
            raise _fail(path, f"routes[{k}].stops", "is not a list")
        stops = []
        for j, s in enumerate(r["stops"]):
            s = _object(s, path, f"routes[{k}].stops[{j}]", ("request", "arrival", "start"))
            stops.append(Stop(_request_id(s["request"]), s["arrival"], s["start"]))
        routes.append(Route(r["depart"], r["return"], r["load"], r["distance"], tuple(stops)))
    rejected = data.get("rejected")
    if rejected is not None:
        if not isinstance(rejected, list):
            raise _fail(path, "'rejected'", "is not a list")
        rejected = [
            {**_object(e, path, f"rejected[{j}]", ("request", "time")), "request": _request_id(e.get("request"))}
            for j, e in enumerate(rejected)
        ]
    return _build_schedule(routes, rejected), _config(data, path), data


def _numbers_are_numbers(violations: list[str]) -> bool:
    return not any("not a number" in v or "not an integer" in v for v in violations)


def check(instance_name: str, schedule_path: str) -> tuple[list[str], Schedule]:
    """Every violation of the schedule file against the instance (empty: valid)."""
    instance = load_instance(instance_name)
    schedule, config, data = read_schedule_json(schedule_path)
    violations = finite_violations(schedule)
    if not _numbers_are_numbers(violations):
        return violations, schedule  # the rules compare numbers: they cannot be checked on strings
    violations += validate(instance, schedule, config)
    total = data.get("total_distance")
    if isinstance(total, Real) and not isinstance(total, bool):
        recomputed = sum(float(r.distance) for r in schedule.routes)
        if not (
            math.isfinite(float(total))
            and abs(float(total) - recomputed) <= VALIDATION_TOLERANCE * max(1.0, recomputed)
        ):
            violations.append(f"total_distance {float(total):g} is not the sum of the route distances {recomputed:g}")
    return list(dict.fromkeys(violations)), schedule  # validate() may report the finite checks too


def run(args: argparse.Namespace) -> int:
    violations, schedule = check(args.instance, args.schedule)
    if violations:
        for v in violations:
            print(printable(v))
        return 3
    served = sum(len(r.stops) for r in schedule.routes)
    print(
        f"valid: total distance {schedule.total_distance:.2f}, {schedule.vehicles} vehicles, {served} requests served"
    )
    return 0
