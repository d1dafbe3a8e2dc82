"""Sampled future requests: what the day should still bring before the cut-off, drawn from what it has brought.

Okulewicz & Mańdziuk (2015, "A Monte Carlo approach") let 2MPSO plan with
artificial requests made from the known ones, to account for those not yet
known; 2MPSO and HGS both can (their ``anticipation`` parameter).  Here a
slice before the cut-off plans the known requests together with
``share × expected`` sampled ones: the expected number follows from the
rate at which the known requests arrived, each sample copies the demand and
service time of a random known request and lies near it (a Gaussian step
of the size of the distance to its ``JITTER_NEIGHBOURS``-th nearest known
request, so a sample stays inside a cluster and spreads over a sparse
region).  Only what is known at the slice is read: the sampled day is a
function of the :class:`KnownDay`, the time, the cut-off and the generator.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from ..core._distances import distance_matrix
from ..core._interface import KnownDay, Snapshot
from ._param_validation import Interval, param
from ._routing import route_cost

__all__ = [
    "JITTER_NEIGHBOURS",
    "SAMPLING_DEFAULTS",
    "anticipation_param",
    "drop_samples",
    "expected_arrivals",
    "morning_weight_param",
    "sampled_day",
    "with_samples",
    "without_sampling_defaults",
]

#: a sample lies about as far from its known request as that one's this-many-th nearest known request
JITTER_NEIGHBOURS = 5
#: rows of the distance matrix read at a time when finding those neighbours
_ROWS = 256
#: the sampling parameters' defaults, at which an algorithm plans as it did before they existed
SAMPLING_DEFAULTS = {"anticipation": 0.0, "morning_weight": 1.0}


def anticipation_param(none: str) -> Any:
    """The ``anticipation`` field of an algorithm's parameters; ``none`` says what the algorithm is without samples."""
    return param(
        SAMPLING_DEFAULTS["anticipation"],
        "before the cut-off, plan with this many sampled future requests per request the known ones' rate says is "
        f"still to come, and send a new vehicle off in time for its route's samples (0: none, {none}; "
        "1: as many as expected)",
        Interval(0, 2),
    )


def morning_weight_param() -> Any:
    """The ``morning_weight`` field of an algorithm's parameters (:func:`expected_arrivals`)."""
    return param(
        SAMPLING_DEFAULTS["morning_weight"],
        "with anticipation, how much the requests known in the morning count in the arrival rate the samples follow "
        "against those revealed during the day (1: the benchmarks' convention, that they arrived after the previous "
        "day's cut-off; 0: the day's own arrivals only)",
        Interval(0, 1),
    )


def without_sampling_defaults(params: dict) -> dict:
    """``params`` without the sampling parameters at their defaults, so that runs stored before them keep their key."""
    return {k: v for k, v in params.items() if k not in SAMPLING_DEFAULTS or v != SAMPLING_DEFAULTS[k]}


def expected_arrivals(day: KnownDay, time: float, cutoff: float, morning_weight: float = 1.0) -> float:
    """How many requests should still be revealed after ``time``.

    By the benchmarks' convention the requests known in the morning arrived
    during ``[cutoff·T, T]`` of the day before, and the others during
    ``[0, time]``; at their rate, ``[time, cutoff·T]`` brings the rest.  None
    after the cut-off.  ``morning_weight`` is how much the morning's requests
    and their stretch of time count in that rate against the day's own
    arrivals: 1 is the convention; 0 the day's own arrivals only, which
    makes no estimate (none) before a slice has passed.  A real day need not
    keep the convention: a generated day with dynamism ``d`` knows ``(1 - d)``
    of its requests in the morning, so at ``t = 0`` and ``cutoff = 0.5`` the
    convention expects ``(1 - d) / d`` times the requests still to come.
    """
    T = float(day.day_length)
    if day.n_requests == 0 or time >= cutoff * T:
        return 0.0
    morning = int(np.count_nonzero(day.reveal_time[1:] == 0.0))
    arrived = morning_weight * morning + (day.n_requests - morning)
    span = morning_weight * (1.0 - cutoff) * T + time
    return arrived * (cutoff * T - time) / span if span > 0 else 0.0


def _neighbour_distance(D: np.ndarray, nodes: np.ndarray, rank: int) -> np.ndarray:
    """Distance from each of ``nodes`` to its ``rank``-th nearest known request, reading a few rows at a time."""
    out = np.empty(nodes.size)
    for lo in range(0, nodes.size, _ROWS):
        rows = D[nodes[lo : lo + _ROWS], 1:]
        out[lo : lo + _ROWS] = np.partition(rows, rank, axis=1)[:, rank]  # rank 0 is the request itself
    return out


def sampled_day(
    day: KnownDay, time: float, cutoff: float, share: float, rng: np.random.Generator, morning_weight: float = 1.0
) -> KnownDay | None:
    """``day`` with ``round(share × expected_arrivals)`` sampled requests after its own, or ``None`` if that is none.

    The known requests keep their indices; the samples take ``k+1, k+2, ...``.
    """
    n = int(round(share * expected_arrivals(day, time, cutoff, morning_weight)))
    k = day.n_requests
    if n == 0:
        return None
    src = rng.integers(1, k + 1, size=n)
    rank = min(JITTER_NEIGHBOURS, k - 1)
    step = _neighbour_distance(day.distances, src, rank) / math.sqrt(2.0) if rank > 0 else np.zeros(n)
    xy = day.coords[src] + rng.normal(size=(n, 2)) * step[:, None]
    coords = np.ascontiguousarray(np.vstack([day.coords, xy]), dtype=np.float64)
    return KnownDay(
        capacity=day.capacity,
        day_length=day.day_length,
        coords=coords,
        demand=np.concatenate([day.demand, day.demand[src]]),
        service=np.concatenate([day.service, day.service[src]]),
        reveal_time=np.concatenate([day.reveal_time, np.full(n, time)]),
        distances=distance_matrix(coords),
    )


def with_samples(snapshot: Snapshot, share: float, rng: np.random.Generator, morning_weight: float = 1.0) -> Snapshot:
    """``snapshot`` whose day holds :func:`sampled_day`'s samples, pending like the known requests; else itself."""
    day = None
    if share > 0:
        day = sampled_day(snapshot.day, snapshot.time, snapshot.config.cutoff, share, rng, morning_weight)
    if day is None:
        return snapshot
    pending = np.concatenate([snapshot.pending, np.arange(snapshot.day.n_requests + 1, day.n_requests + 1)])
    return replace(snapshot, day=day, pending=pending)


def drop_samples(sampled: Snapshot, routes: list[list[int]], known: int) -> tuple[list[list[int]], dict[int, float]]:
    """The routes without the samples (requests above ``known``), and each new route's latest departure for them.

    A new route that holds known and sampled requests leaves the depot by the
    time at which all of them still fit in the day (:attr:`Plan.leave_by`), so
    the vehicle is on the road when the requests it kept room for arrive.
    """
    T = float(sampled.day.day_length)
    leave_by = {}
    for i in range(len(sampled.vehicles), len(routes)):
        route = routes[i]
        if any(r > known for r in route) and any(r <= known for r in route):
            leave_by[i] = T - route_cost(sampled, i, route) - float(sampled.day.service[route].sum())
    return [[r for r in route if r <= known] for route in routes], leave_by
