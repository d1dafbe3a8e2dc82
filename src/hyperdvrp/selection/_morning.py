"""The features a portfolio chooses from: Table 2 in the morning convention, the size, dynamism and tightness.

Everything here is known at ``t = 0``: the depot, the requests known then
(those of :func:`hyperdvrp.core.known_at_start`), the vehicle capacity, the
length of the day and the cut-off the dispatcher has announced.  The four
features added to the paper's twelve say what Table 2 cannot:

``n_known``
    how many requests the morning knows (the size of the problem to plan now);
``cutoff``
    the share of the day open to new requests (the degree of dynamism the
    dispatcher declares; the share of requests still to come is not known);
``cap_tight``
    vehicles the morning's load needs per known request (``m_v / n_known``):
    1 when every request fills a vehicle, small when capacity is loose;
``day_tight``
    the share of the day one out-and-back visit takes, on average over the
    known requests (``mean(2 d(0, i) + s_i) / T``): near 1, the day length
    binds before the capacity does.
"""

from __future__ import annotations

import math

import numpy as np

from ..core._distances import leg_lengths
from ..core._instance import Instance
from ..core._simulation import known_at_start
from ._features import DEFAULT_N_REFS, FEATURES, compute_features

__all__ = ["PORTFOLIO_FEATURES", "EXTRA_FEATURES", "morning_features"]

#: what :func:`morning_features` adds to Table 2
EXTRA_FEATURES: tuple[str, ...] = ("n_known", "cutoff", "cap_tight", "day_tight")
#: the candidate variables of a portfolio's selector
PORTFOLIO_FEATURES: tuple[str, ...] = FEATURES + EXTRA_FEATURES


def morning_features(
    instance: Instance, cutoff: float = 0.5, random_state: int = 0, n_refs: int = DEFAULT_N_REFS
) -> dict[str, float]:
    """Every name in :data:`PORTFOLIO_FEATURES` for ``instance`` with ``cutoff``; NaN where undefined."""
    out = compute_features(instance, cutoff=cutoff, random_state=random_state, convention="morning", n_refs=n_refs)
    known = known_at_start(instance, cutoff).copy()
    known[0] = False
    n = int(known.sum())
    out["n_known"] = float(n)
    out["cutoff"] = float(cutoff)
    out["cap_tight"] = out["m_v"] / n if n else math.nan
    ids = np.flatnonzero(known)
    trips = 2.0 * leg_lengths(instance.coords, np.zeros_like(ids), ids) + np.asarray(instance.service)[ids]
    out["day_tight"] = float(trips.mean() / instance.day_length) if n else math.nan
    return {name: out[name] for name in PORTFOLIO_FEATURES}
