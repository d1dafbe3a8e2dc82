"""An independent check of an executed schedule.

This module trusts neither the optimizers nor the simulator: it recomputes
reveal times from the instance and the configuration, distances from the
coordinates, and checks every rule of the problem.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ._errors import HyperdvrpError
from ._instance import Instance
from ._schedule import Schedule
from ._schedule_checks import finite_violations
from .constants import VALIDATION_TOLERANCE

if TYPE_CHECKING:
    from ._simulation import SimulationConfig

__all__ = ["validate", "check_schedule", "InfeasibleScheduleError"]


class InfeasibleScheduleError(HyperdvrpError):
    """A schedule breaks a rule of the problem; ``violations`` lists each breach."""

    def __init__(self, violations: list[str]):
        self.violations = violations
        more = f" (and {len(violations) - 1} more)" if len(violations) > 1 else ""
        super().__init__(f"infeasible schedule: {violations[0]}{more}")


def _reveal_time(a: float, day: float, slices: int, cutoff: float) -> float:
    if a == 0 or a > cutoff * day:
        return 0.0
    return math.ceil(a * slices / day) * day / slices


def validate(instance: Instance, schedule: Schedule, config: SimulationConfig) -> list[str]:
    """Every rule the schedule breaks, as readable messages (empty when feasible).

    Numbers that are not finite and non-negative (NaN passes every comparison)
    are reported first, and alone: the rules below compare numbers.
    """
    out: list[str] = finite_violations(schedule)
    if out:
        return out
    xy = instance.coords
    day = instance.day_length

    def dist(a: int, b: int) -> float:
        return math.hypot(xy[a][0] - xy[b][0], xy[a][1] - xy[b][1])

    seen: dict[int, int] = {}
    for k, route in enumerate(schedule.routes):
        tag = f"route {k}"  # a departure before the day starts is negative: finite_violations reports it
        prev, ready, load, length = 0, route.depart, 0.0, 0.0
        for stop in route.stops:
            r = stop.request
            if not 1 <= r <= instance.n_requests:
                out.append(f"{tag} visits unknown request {r}")
                continue
            if r in seen:
                out.append(f"request {r} is served twice (routes {seen[r]} and {k})")
            seen[r] = k
            leg = dist(prev, r)
            leave = stop.arrival - leg
            if leave < ready - VALIDATION_TOLERANCE:
                out.append(
                    f"{tag} arrives at request {r} at {stop.arrival:g}, but cannot leave its previous "
                    f"location before {ready:g} (travel {leg:g})"
                )
            reveal = _reveal_time(float(instance.available[r]), day, config.slices, config.cutoff)
            if leave < reveal - VALIDATION_TOLERANCE:
                out.append(f"{tag} leaves toward request {r} at {leave:g}, before it is revealed at {reveal:g}")
            if stop.start < stop.arrival - VALIDATION_TOLERANCE:
                out.append(f"{tag} starts serving request {r} at {stop.start:g}, before arriving at {stop.arrival:g}")
            load += float(instance.demand[r])
            length += leg
            prev, ready = r, stop.start + float(instance.service[r])
        leg = dist(prev, 0)
        length += leg
        if route.stops and route.return_time < ready + leg - VALIDATION_TOLERANCE:
            out.append(f"{tag} is back at {route.return_time:g}, but cannot be back before {ready + leg:g}")
        if route.return_time > day + VALIDATION_TOLERANCE:
            out.append(f"{tag} returns at {route.return_time:g}, after the day ends at {day:g}")
        if load > instance.capacity + VALIDATION_TOLERANCE:
            out.append(f"{tag} carries {load:g}, more than the capacity {instance.capacity:g}")
        if abs(route.load - load) > VALIDATION_TOLERANCE:
            out.append(f"{tag} reports load {route.load:g}, but its requests total {load:g}")
        if not route.stops:
            length = 0.0
        if abs(route.distance - length) > VALIDATION_TOLERANCE * max(1.0, length):
            out.append(f"{tag} reports distance {route.distance:g}, recomputed {length:g}")
    rejected = _check_rejections(instance, schedule, config, seen, out)
    missing = sorted(set(range(1, instance.n_requests + 1)) - set(seen) - rejected)
    if missing:
        shown = ", ".join(map(str, missing[:10])) + (" ..." if len(missing) > 10 else "")
        out.append(f"{len(missing)} requests are neither served nor rejected: {shown}")
    return out


def _check_rejections(
    instance: Instance, schedule: Schedule, config: SimulationConfig, served: dict[int, int], out: list[str]
) -> set[int]:
    """Check every rejection; returns the rejected requests.

    A rejection is justified when the demand exceeds the capacity, or when a
    vehicle leaving the depot at the reveal time could not serve the request
    alone and be back by the end of the day.  (Whether a vehicle already on
    the road could have taken it depends on the plans, which a schedule does
    not record; the simulator checks that part against its plan.)
    """
    xy, day = instance.coords, instance.day_length
    rejected: set[int] = set()
    for rej in schedule.rejected:
        r = rej.request
        if not 1 <= r <= instance.n_requests:
            out.append(f"rejection of unknown request {r}")
            continue
        if r in rejected:
            out.append(f"request {r} is rejected twice")
        rejected.add(r)
        if r in served:
            out.append(f"request {r} is both rejected and served (route {served[r]})")
        reveal = _reveal_time(float(instance.available[r]), day, config.slices, config.cutoff)
        if abs(rej.time - reveal) > VALIDATION_TOLERANCE:
            out.append(f"request {r} is rejected at {rej.time:g}, but it is revealed at {reveal:g}")
        if float(instance.demand[r]) > instance.capacity + VALIDATION_TOLERANCE:
            continue
        alone = reveal + 2 * math.hypot(xy[r][0] - xy[0][0], xy[r][1] - xy[0][1]) + float(instance.service[r])
        if alone <= day - VALIDATION_TOLERANCE:
            out.append(
                f"request {r} is rejected, but a vehicle leaving the depot at its reveal time {reveal:g} "
                f"could serve it and be back at {alone:g}, before the day ends at {day:g}"
            )
    return rejected


def check_schedule(instance: Instance, schedule: Schedule, config: SimulationConfig) -> None:
    """Raise :class:`InfeasibleScheduleError` unless the schedule is feasible."""
    violations = validate(instance, schedule, config)
    if violations:
        raise InfeasibleScheduleError(violations)
