"""When each thing happened in a finished run, derived from its result alone.

A result (``hyperdvrp solve --output``) stores the executed routes but not the
slice at which each stop was committed.  The simulator's rule recovers it: a
stop is committed at slice ``s`` when its vehicle must leave for it before
``t_{s+1} + advance*T`` (or at the last slice), never before the request is
revealed, and never before the stop ahead of it on the same vehicle.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core import HyperdvrpError, Instance, SimulationConfig, leg_lengths, reveal_slices

__all__ = ["ResultMismatchError", "commit_slices", "day_timeline"]


class ResultMismatchError(HyperdvrpError):
    """A result whose requests are not the given instance's."""


def commit_slices(
    departures: Sequence[float], reveal: Sequence[int], slices: int, day_length: float, advance: float
) -> list[int]:
    """The slice at which each stop of one route was committed, in route order.

    ``departures[i]`` is when the vehicle left for stop ``i`` and ``reveal[i]``
    the slice its request was revealed at.  Stop ``i`` is committed at the first
    slice ``s >= max(reveal[i], slice of stop i-1)`` with
    ``departures[i] < (s+1)*T/slices + advance*T``, or at the last slice.  With
    ``advance = 0`` that is exactly the simulator's slice; with a look-ahead it
    is the earliest slice the record allows (the plans of earlier slices,
    which might have put the stop later, are not kept).
    """
    tol = 1e-9 * day_length  # a departure recomputed as arrival - distance may miss a boundary by round-off
    out: list[int] = []
    s = 0
    for d, r in zip(departures, reveal, strict=True):
        s = max(s, int(r))
        while s < slices - 1 and d >= (s + 1) * day_length / slices + advance * day_length - tol:
            s += 1
        out.append(s)
    return out


def day_timeline(result: dict, instance: Instance) -> dict:
    """The replay's data: every request's life and every vehicle's legs, in times.

    Requests are ``posted`` when they come in (0 for those known in the
    morning), revealed to the planner at their slice, ``committed`` at the slice
    :func:`commit_slices` gives, and served on ``arrival``.  Each stop also
    carries ``depart``, when its vehicle left for it, so the page can move the
    vehicle along the leg.
    """
    config = SimulationConfig(**result["config"])
    T, n = instance.day_length, config.slices
    xy = instance.coords
    reveal = reveal_slices(instance, n, config.cutoff)
    requests = {
        r: {
            "id": r,
            "x": float(xy[r, 0]),
            "y": float(xy[r, 1]),
            "demand": float(instance.demand[r]),
            "service": float(instance.service[r]),
            "posted": float(instance.available[r]) if reveal[r] else 0.0,
            "slice": int(reveal[r]),
            "revealed": config.slice_start(int(reveal[r]), T),
        }
        for r in range(1, instance.n_requests + 1)
    }
    seen: set[int] = set()

    def entry(r: int) -> dict:
        if r not in requests:
            raise ResultMismatchError(
                f"the result has request {r}, which instance {instance.name} (n={instance.n_requests}) does not; "
                "pass the instance it was run on"
            )
        if r in seen:
            raise ResultMismatchError(f"the result serves or rejects request {r} twice")
        seen.add(r)
        return requests[r]

    vehicles = []
    for k, route in enumerate(result["routes"]):
        nodes = [0] + [int(s["request"]) for s in route["stops"]]
        for r in nodes[1:]:
            entry(r)
        legs = leg_lengths(xy, np.array(nodes[1:-1], dtype=np.int64), np.array(nodes[2:], dtype=np.int64))
        departs = [float(route["depart"])] + [float(s["arrival"]) - float(d) for d, s in zip(legs, route["stops"][1:])]
        slices = commit_slices(departs, [int(reveal[r]) for r in nodes[1:]], n, T, config.advance)
        stops = []
        for stop, d, s in zip(route["stops"], departs, slices):
            req = requests[int(stop["request"])]
            req.update(vehicle=k, commit_slice=s, committed=config.slice_start(s, T), arrival=float(stop["arrival"]))
            stops.append(
                {
                    "request": req["id"],
                    "depart": d,
                    "arrival": float(stop["arrival"]),
                    "start": float(stop["start"]),
                    "committed": req["committed"],
                }
            )
        vehicles.append(
            {
                "vehicle": k,
                "depart": float(route["depart"]),
                "return": float(route["return"]),
                "distance": float(route["distance"]),
                "load": float(route["load"]),
                "stops": stops,
            }
        )
    for rej in result.get("rejected", []):
        entry(int(rej["request"])).update(rejected=float(rej["time"]), reason=str(rej["reason"]))
    missing = sorted(set(requests) - seen)
    if missing:
        raise ResultMismatchError(
            f"the result neither serves nor rejects requests {missing[:5]} of instance {instance.name}; "
            "pass the instance it was run on"
        )
    return {
        "name": instance.name,
        "algorithm": result["algorithm"],
        "seed": result.get("seed"),
        "config": config.to_dict(),
        "day_length": T,
        "n_slices": n,
        "capacity": instance.capacity,
        "total_distance": float(result["total_distance"]),
        "depot": {"x": float(xy[0, 0]), "y": float(xy[0, 1])},
        "requests": list(requests.values()),
        "vehicles": vehicles,
    }
