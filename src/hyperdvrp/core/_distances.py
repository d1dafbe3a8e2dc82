"""Euclidean distances, all computed by one formula, ``sqrt(dx*dx + dy*dy)``, so they agree bit for bit.

The matrix of the known day (compiled: numba, cached) and the leg lengths
of a schedule (vectorized numpy) give the same ``float64`` for the same pair
of points, whichever computes it.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["distance_matrix", "leg_lengths"]


@njit(cache=True)
def distance_matrix(coords: np.ndarray) -> np.ndarray:
    """Euclidean distances between all pairs of rows of ``coords``."""
    n = coords.shape[0]
    d = np.empty((n, n))
    for i in range(n):
        d[i, i] = 0.0
        for j in range(i + 1, n):
            dx = coords[i, 0] - coords[j, 0]
            dy = coords[i, 1] - coords[j, 1]
            v = np.sqrt(dx * dx + dy * dy)
            d[i, j] = v
            d[j, i] = v
    return d


def leg_lengths(coords: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from the rows ``a`` to the rows ``b`` of ``coords``, pairwise: what ``distance_matrix[a, b]`` holds."""
    xy = np.asarray(coords, dtype=np.float64)
    dx = xy[a, 0] - xy[b, 0]
    dy = xy[a, 1] - xy[b, 1]
    return np.sqrt(dx * dx + dy * dy)
