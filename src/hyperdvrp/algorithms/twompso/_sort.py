"""``np.argsort`` of a float array, in a fraction of its time.

The capacity-aware division of 2MPSO takes the requests in decreasing order
of regret for every evaluation, and numba's ``np.argsort`` (a quicksort)
took as long as the rest of the division.  A radix sort of the floats'
bits orders ``n`` keys in a few linear passes.  It is stable: equal keys
(requests at the same place, or as far from two vehicles) keep their
order.  Below ``_SHORT`` keys the quicksort is faster and is used, with its
own order of equal keys; the 21 benchmarks never have that many pending
requests, so their results are those of the quicksort throughout.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_FLIP = np.int64(0x7FFFFFFFFFFFFFFF)
_SIGN = np.int64(-0x8000000000000000)
#: below this many keys the quicksort is the faster
_SHORT = 256


@njit(cache=True)
def sort_scratch(n):
    """The work arrays of :func:`argsort_desc` for ``n`` keys: ``(key, order, spare, count)``."""
    return (
        np.empty(n, dtype=np.int64),
        np.empty(n, dtype=np.int64),
        np.empty(n, dtype=np.int64),
        np.empty((8, 256), dtype=np.int64),
    )


@njit(cache=True)
def argsort_desc(values, key, order, spare, count):
    """``np.argsort(-values, kind="stable")`` for a float array without NaN (``np.argsort(-values)`` for
    fewer than ``_SHORT``), in ``order`` (which is returned).

    ``key``, ``order`` and ``spare`` are work arrays of ``len(values)`` ints,
    ``count`` one of 8 × 256.
    """
    n = values.shape[0]
    neg = -values
    if n < _SHORT:
        order[:] = np.argsort(neg)
        return order
    neg += 0.0  # -0.0 becomes 0.0: equal keys must have equal bits
    bits = neg.view(np.int64)
    for a in range(n):
        b = bits[a]
        if b < 0:
            b ^= _FLIP
        key[a] = b ^ _SIGN
        order[a] = a
    count[:, :] = 0
    for a in range(n):
        b = key[a]
        for p in range(8):
            count[p, (b >> (8 * p)) & 0xFF] += 1
    src = order
    dst = spare
    for p in range(8):
        shift = 8 * p
        cp = count[p]
        if cp[(key[0] >> shift) & 0xFF] == n:
            continue
        total = 0
        for d in range(256):
            c = cp[d]
            cp[d] = total
            total += c
        for q in range(n):
            a = src[q]
            d = (key[a] >> shift) & 0xFF
            dst[cp[d]] = a
            cp[d] += 1
        src, dst = dst, src
    if src is not order:
        order[:] = src
    return order
