"""Selection among N arms: the paper's model as a special case, a clear region per arm, folds that never leak."""

import numpy as np
import pytest

from hyperdvrp.core import load_instance
from hyperdvrp.selection import PAPER_MODEL_FEATURES, leave_one_out, paper_features, paper_results
from hyperdvrp.selection._choice import ForestSelector, PairwiseSelector, RatioSelector, grouped_choices
from hyperdvrp.selection._morning import PORTFOLIO_FEATURES, morning_features


def test_pair_with_one_day_per_source_is_the_papers_leave_one_out():
    """(MEMSO, reference 2MPSO), each benchmark its own source: the same choices as leave_one_out."""
    feats, res = paper_features(), paper_results()
    scores = {d: {"memso": e["memso_avg"], "2mpso": e["twompso_avg"]} for d, e in res.items()}
    groups = {d: d for d in scores}
    chosen = grouped_choices(feats, scores, groups, ["2mpso", "memso"], "2mpso", PAPER_MODEL_FEATURES,
                             [RatioSelector()])["step-AIC OLS"]
    paper = leave_one_out(feats, res, PAPER_MODEL_FEATURES)
    expected = {r.instance: ("memso" if r.chosen == "MEMSO" else "2mpso") for r in paper.rows}
    assert chosen == expected
    assert sum(v == "memso" for v in expected.values()) not in (0, len(expected))  # both arms are chosen


def _synthetic(n_per_source=12, sources=8, seed=0):
    """Three arms: 'a' best when x < 0.3, 'b' best when x > 0.7, the reference 'r' in between; y is noise."""
    rng = np.random.default_rng(seed)
    feats, scores, groups = {}, {}, {}
    for s in range(sources):
        for k in range(n_per_source):
            day = f"s{s}-{k}"
            x, y = rng.uniform(), rng.uniform()
            feats[day] = {"x": x, "y": y}
            r = 100.0
            scores[day] = {"r": r, "a": r * (1.0 + 0.2 * (x - 0.3)), "b": r * (1.0 - 0.2 * (x - 0.7))}
            scores[day] = {k2: v * (1 + rng.normal(0, 0.002)) for k2, v in scores[day].items()}
            groups[day] = f"s{s}"
    return feats, scores, groups


@pytest.mark.parametrize(
    "selector", [RatioSelector(), ForestSelector(n_estimators=50), PairwiseSelector(n_estimators=50)]
)
def test_selector_picks_the_arm_best_in_its_region(selector):
    feats, scores, groups = _synthetic()
    chosen = grouped_choices(feats, scores, groups, ["r", "a", "b"], "r", ["x", "y"], [selector])[selector.name]
    clear = [d for d in chosen if abs(feats[d]["x"] - 0.3) > 0.1 and abs(feats[d]["x"] - 0.7) > 0.1]
    best = {d: min(scores[d], key=scores[d].get) for d in clear}
    right = sum(chosen[d] == best[d] for d in clear)
    assert right >= 0.95 * len(clear)
    assert {best[d] for d in clear} == {"r", "a", "b"}


def test_pairwise_selector_weighs_days_by_what_the_wrong_arm_costs():
    """Days the features cannot tell apart: 'a' is better on 40 by a hair, 'b' on 20 by far."""
    X = np.zeros((60, 1))
    b_wins = np.arange(60) % 3 == 0
    Y = np.column_stack([np.ones(60), np.where(b_wins, 0.8, 1.001)])  # ratios of (a, b) to a
    arms = ["a", "b"]
    assert (PairwiseSelector(n_estimators=50).fit(X, Y, arms, ["x"]).predict(X) == 1).all()  # costs, not counts
    # weighted by the days' scores, the hair-thin days can still decide if they are the long ones
    heavy = PairwiseSelector(n_estimators=50, weighted=True)
    assert heavy.name == "pairwise forests, cost = score difference"
    assert (heavy.fit(X, Y, arms, ["x"], weights=np.where(b_wins, 1.0, 1000.0)).predict(X) == 0).all()
    # an arm never better fits no model and is never chosen
    never = PairwiseSelector().fit(X, np.column_stack([np.ones(60), np.full(60, 1.1)]), arms, ["x"])
    assert never.pairs_[0, 1] == 1.0 and (never.predict(X) == 0).all()


def test_ratio_selector_finds_the_variable_of_each_arm():
    feats, scores, groups = _synthetic(sources=10)
    days = list(scores)
    X = np.array([[feats[d]["x"], feats[d]["y"]] for d in days])
    Y = np.array([[scores[d][a] / scores[d]["r"] for a in ("r", "a", "b")] for d in days])
    sel = RatioSelector().fit(X, Y, ["r", "a", "b"], ["x", "y"])
    assert sel.selected_["r"] == [] and "x" in sel.selected_["a"] and "x" in sel.selected_["b"]
    assert sel.ratios(np.array([[0.0, 0.5]]))[0, 0] == 1.0  # the reference's model is the constant 1
    assert sel.coef_["a"][1] == pytest.approx(0.2, abs=0.01) and sel.coef_["b"][1] == pytest.approx(-0.2, abs=0.01)


class _Spy:
    """A selector that records which sources it was trained on and chooses arm 0."""

    name = "spy"

    def __init__(self, groups, days):
        self.groups, self.days, self.seen = groups, days, []

    def fit(self, X, ratios, arms, features, weights=None):
        self.train_rows = X[:, 0].astype(int).tolist()
        self.seen.append({self.groups[self.days[i]] for i in self.train_rows})
        return self

    def predict(self, X):
        held = {self.groups[self.days[int(i)]] for i in X[:, 0]}
        assert held.isdisjoint(self.seen[-1])  # no source of a held-out day was trained on
        assert len(held) == 1
        return np.zeros(len(X), dtype=int)


def test_grouped_folds_never_leak_a_source():
    feats, scores, groups = _synthetic(sources=5)
    days = list(scores)
    feats = {d: {"row": float(i)} for i, d in enumerate(days)}
    spy = _Spy(groups, days)
    out = grouped_choices(feats, scores, groups, ["r", "a", "b"], "r", ["row"], [spy])
    assert set(out["spy"]) == set(days)
    assert len(spy.seen) == 5 and all(len(s) == 4 for s in spy.seen)


def test_morning_features_read_only_the_morning():
    inst = load_instance("c100")
    f = morning_features(inst, cutoff=0.5, n_refs=5)
    assert list(f) == list(PORTFOLIO_FEATURES)
    known = int(((inst.available[1:] == 0) | (inst.available[1:] > 0.5 * inst.day_length)).sum())
    assert f["n_known"] == known and f["cutoff"] == 0.5
    assert 0 < f["cap_tight"] < 1 and 0 < f["day_tight"] < 1
    # moving a request the morning does not know changes nothing
    late = int(np.flatnonzero((inst.available > 0) & (inst.available <= 0.5 * inst.day_length))[0])
    coords = inst.coords.copy()
    coords[late] = [1e3, 1e3]
    from dataclasses import replace

    moved = replace(inst, coords=coords)
    assert morning_features(moved, cutoff=0.5, n_refs=5) == f
