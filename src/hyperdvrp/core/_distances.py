"""The distance matrix of an instance, compiled (numba, cached): the one kernel the problem itself needs."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["distance_matrix"]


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
