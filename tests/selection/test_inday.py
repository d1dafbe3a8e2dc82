"""The rest of the day's features and the slice policy over them."""

from __future__ import annotations

import numpy as np
import pytest

from hyperdvrp.algorithms import default_config
from hyperdvrp.algorithms._routing import extend_plan
from hyperdvrp.core import load_instance, simulate
from hyperdvrp.core._interface import Algorithm, Plan
from hyperdvrp.selection import PORTFOLIO_FEATURES, SliceChoice, morning_features, rest_of_day


class Recorder(Algorithm):
    name = "recorder"

    def start(self, day, config, rng) -> None:
        super().start(day, config, rng)
        self.snapshots = []

    def optimize(self, snapshot):
        self.snapshots.append(snapshot)
        routes = extend_plan(snapshot, [list(r) for r in snapshot.previous], len(snapshot.vehicles))
        return Plan(routes=routes)


@pytest.fixture(scope="module")
def snapshots():
    inst = load_instance("tai75a")
    algo = Recorder()
    simulate(inst, algo, default_config("2mpso", budget=0), seed=1)
    return inst, algo.snapshots


def test_at_slice_0_the_rest_of_the_day_is_the_morning(snapshots):
    inst, snaps = snapshots
    rest = rest_of_day(snaps[0], n_refs=10)
    morning = morning_features(inst, 0.5, n_refs=10)
    assert {k: rest[k] for k in PORTFOLIO_FEATURES} == pytest.approx(morning, nan_ok=True)
    assert rest["time_left"] == 1.0 and rest["committed"] == 0.0


def test_later_the_features_describe_what_is_left(snapshots):
    inst, snaps = snapshots
    s = snaps[30]
    rest = rest_of_day(s, n_refs=10)
    T = inst.day_length
    assert rest["n_known"] == s.pending.size > 0
    assert rest["time_left"] == pytest.approx(1 - s.time / T)
    assert rest["cutoff"] == 0.0  # past the cut-off: nothing more will come
    assert 0 < rest["committed"] < 1
    trips = 2 * s.day.distances[0, s.pending] + s.day.service[s.pending]
    assert rest["day_tight"] == pytest.approx(np.mean(trips) / (T - s.time))
    mid = rest_of_day(snaps[10], n_refs=10)
    assert mid["cutoff"] == pytest.approx((0.5 * T - snaps[10].time) / (T - snaps[10].time))


class Threshold:
    """A selector: arm 1 when fewer than ``n`` requests are pending."""

    name = "threshold"

    def __init__(self, n: int) -> None:
        self.n = n

    def predict(self, X):
        return (X[:, 0] < self.n).astype(int)


def test_the_policy_decides_every_k_slices_and_keeps_its_arm_in_between(snapshots):
    _, snaps = snapshots
    pending = [s.pending.size for s in snaps]
    n = sorted(pending)[len(pending) // 2]
    policy = SliceChoice(Threshold(n), ["a", "b"], ["n_known"], every=10, n_refs=5)
    chosen = [policy(s) for s in snaps]
    expected = []
    for s, size in enumerate(pending):
        if s % 10 == 0:
            arm = "b" if size < n else "a"
        expected.append(arm)
    assert chosen == expected and len(set(chosen)) == 2
    assert policy.params() == {"selector": "threshold", "arms": ["a", "b"], "every": 10, "n_refs": 5}


def test_bad_policies_are_refused():
    with pytest.raises(ValueError, match="every must be a positive"):
        SliceChoice(Threshold(1), ["a"], ["n_known"], every=0)
    with pytest.raises(ValueError, match="unknown in-day features: nope"):
        SliceChoice(Threshold(1), ["a"], ["nope"])
