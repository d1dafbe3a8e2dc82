"""The choice during the day: the morning's features of the rest of the day, and a policy over them.

At slice ``s`` the rest of the day is the pending requests (revealed, not
yet committed) and the time left; :func:`rest_of_day` computes the
features of :data:`~hyperdvrp.selection._morning.PORTFOLIO_FEATURES` for it,
each the morning feature with the pending requests for the known ones and
the time left for the day:

``n_known``, Table 2, ``cap_tight``
    over the pending requests (the frame is the depot and those requests);
``cutoff``
    the share of the time left still open to new requests,
    ``max(0, cutoff*T - t) / (T - t)``;
``day_tight``
    ``mean(2 d(0, i) + s_i) / (T - t)`` over the pending requests;

and two that the morning does not have, ``time_left`` (``1 - t/T``) and
``committed`` (the share of the revealed requests already committed).  At
slice 0 nothing is committed and no time has passed, so the features are the
morning's and the choice is the per-day choice.

:class:`SliceChoice` is a :class:`~hyperdvrp.algorithms.SlicePolicy`: a
selector fitted on per-day labels (the morning's features and every arm's
score over the whole day) applied to the rest of the day at every
``every``-th slice; between decision points the arm is kept.  Trained on
days, it cannot use ``time_left`` and ``committed`` (a morning has 1 and 0);
they are there for a model trained on decision points, ``later``, which
then takes every decision after slice 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core._interface import Snapshot
from ._choice import Selector
from ._features import DEFAULT_N_REFS, day_features
from ._morning import PORTFOLIO_FEATURES

__all__ = ["IN_DAY_FEATURES", "rest_of_day", "SliceChoice"]

#: the features of a decision point: the morning's of the rest of the day, the time left, the committed share
IN_DAY_FEATURES: tuple[str, ...] = (*PORTFOLIO_FEATURES, "time_left", "committed")


def rest_of_day(snapshot: Snapshot, random_state: int = 0, n_refs: int = DEFAULT_N_REFS) -> dict[str, float]:
    """Every name of :data:`IN_DAY_FEATURES` for the rest of ``snapshot``'s day; NaN where undefined."""
    day = snapshot.day
    pending = np.asarray(snapshot.pending, dtype=np.int64)
    out: dict[str, float] = dict(
        day_features(
            day.coords[0],
            day.capacity,
            day.coords[pending],
            day.demand[pending],
            random_state=random_state,
            n_refs=n_refs,
        )
    )
    T, t = float(day.day_length), float(snapshot.time)
    left = max(T - t, 1e-12)
    n = int(pending.size)
    out["n_known"] = float(n)
    out["cutoff"] = max(0.0, snapshot.config.cutoff * T - t) / left
    out["cap_tight"] = out["m_v"] / n if n else math.nan
    trips = 2.0 * day.distances[0, pending] + day.service[pending]
    out["day_tight"] = float(trips.mean() / left) if n else math.nan
    committed = sum(len(v.committed) for v in snapshot.vehicles)
    out["time_left"] = left / T
    out["committed"] = committed / max(committed + n, 1)
    return {name: float(out[name]) for name in IN_DAY_FEATURES}


@dataclass
class SliceChoice:
    """A fitted selector asked at every ``every``-th slice which arm plans the rest of the day.

    ``arms`` are the selector's arms in its column order; ``candidates`` its
    variables (names of :data:`IN_DAY_FEATURES`); ``info`` goes into
    :meth:`params` (what the selector was trained on, for the run's key).
    """

    selector: Selector
    arms: Sequence[str]
    candidates: Sequence[str]
    every: int = 10
    n_refs: int = DEFAULT_N_REFS
    info: dict[str, Any] = field(default_factory=dict)
    later: Selector | None = None
    later_candidates: Sequence[str] = ()
    current: str | None = None

    def __post_init__(self) -> None:
        if self.every < 1:
            raise ValueError(f"every must be a positive number of slices, got {self.every}")
        unknown = sorted((set(self.candidates) | set(self.later_candidates)) - set(IN_DAY_FEATURES))
        if unknown:
            raise ValueError(f"unknown in-day features: {', '.join(unknown)}")

    def __call__(self, snapshot: Snapshot) -> str:
        if snapshot.slice_index == 0:
            self.current = None
        decide = self.current is None or snapshot.slice_index % self.every == 0
        if decide and (snapshot.pending.size or self.current is None):
            feats = rest_of_day(snapshot, n_refs=self.n_refs)
            model, names = self.selector, self.candidates
            if self.later is not None and snapshot.slice_index > 0:
                model, names = self.later, self.later_candidates
            x = np.array([[feats[c] for c in names]], dtype=float)
            self.current = self.arms[int(model.predict(x)[0])]
        assert self.current is not None
        return self.current

    def params(self) -> dict[str, Any]:
        later = {} if self.later is None else {"later": self.later.name}
        return {
            "selector": self.selector.name,
            "arms": list(self.arms),
            "every": self.every,
            "n_refs": self.n_refs,
            **later,
            **self.info,
        }
