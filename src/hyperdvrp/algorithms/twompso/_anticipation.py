"""Sampled future requests: what the day should still bring before the cut-off, drawn from what it has brought.

Okulewicz & Mańdziuk (2015, "A Monte Carlo approach") let 2MPSO plan with
artificial requests made from the known ones, to account for those not yet
known.  Here a slice before the cut-off plans the known requests together with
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

import numpy as np

from ...core._distances import distance_matrix
from ...core._interface import KnownDay

__all__ = ["JITTER_NEIGHBOURS", "expected_arrivals", "sampled_day"]

#: a sample lies about as far from its known request as that one's this-many-th nearest known request
JITTER_NEIGHBOURS = 5
#: rows of the distance matrix read at a time when finding those neighbours
_ROWS = 256


def expected_arrivals(day: KnownDay, time: float, cutoff: float) -> float:
    """How many requests should still be revealed after ``time``.

    By the benchmarks' convention the requests known at ``time`` arrived
    during ``[cutoff·T, T]`` (those known in the morning) and ``[0, time]``;
    at their rate, ``[time, cutoff·T]`` brings the rest.  None after the cut-off.
    """
    T = float(day.day_length)
    if day.n_requests == 0 or time >= cutoff * T:
        return 0.0
    return day.n_requests * (cutoff * T - time) / ((1.0 - cutoff) * T + time)


def _neighbour_distance(D: np.ndarray, nodes: np.ndarray, rank: int) -> np.ndarray:
    """Distance from each of ``nodes`` to its ``rank``-th nearest known request, reading a few rows at a time."""
    out = np.empty(nodes.size)
    for lo in range(0, nodes.size, _ROWS):
        rows = D[nodes[lo : lo + _ROWS], 1:]
        out[lo : lo + _ROWS] = np.partition(rows, rank, axis=1)[:, rank]  # rank 0 is the request itself
    return out


def sampled_day(day: KnownDay, time: float, cutoff: float, share: float, rng: np.random.Generator) -> KnownDay | None:
    """``day`` with ``round(share × expected_arrivals)`` sampled requests after its own, or ``None`` if that is none.

    The known requests keep their indices; the samples take ``k+1, k+2, ...``.
    """
    n = int(round(share * expected_arrivals(day, time, cutoff)))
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
