"""Choosing among N arms per day: the paper's ratio model generalised, a random forest beside it, grouped hold-out.

The paper fits one OLS model of ``avg(MEMSO) / avg(2MPSO)`` and picks MEMSO
when the prediction is below 1.  With N arms, :class:`RatioSelector` fits
one such model per arm (its score over a *reference* arm's, variables by the
same step-AIC, :func:`hyperdvrp.selection._stepwise.step_aic`), gives the
reference the ratio 1, and picks the smallest prediction; with the pair
(MEMSO, reference 2MPSO) it is the paper's model exactly.
:class:`ForestSelector` puts scikit-learn's random forest (one multi-output
regressor of the same ratios) beside it, and :class:`PairwiseSelector` the
cost-sensitive pairwise forests of SATzilla 2012 (Xu, Hutter, Hoos &
Leyton-Brown): for each pair of arms a classifier of which is better, each
day weighing by what the wrong one costs, and the arm with the most votes.

:func:`grouped_choices` evaluates selectors on the same folds, each fold
holding out every day of some *sources* (a benchmark and all its variants,
or a generator's layout) so that no variant of a held-out day is trained on;
sources given one per day make it the paper's leave-one-out.  Features a
training set lacks (NaN: a morning with fewer than two known requests has no
gap statistic) take the training median.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import ClassVar, Protocol

import numpy as np

from ..core._errors import HyperdvrpError
from ._stepwise import _design, step_aic

__all__ = [
    "Selector",
    "RatioSelector",
    "ForestSelector",
    "PairwiseSelector",
    "grouped_choices",
    "ratio_arrays",
    "SELECTORS",
]


class Selector(Protocol):
    """What :func:`grouped_choices` needs: fit on ratios, then choose an arm per row."""

    name: str

    def fit(
        self,
        X: np.ndarray,
        ratios: np.ndarray,
        arms: Sequence[str],
        features: Sequence[str],
        weights: np.ndarray | None = None,
    ) -> Selector: ...

    def predict(self, X: np.ndarray) -> np.ndarray: ...


def _check(X: np.ndarray, ratios: np.ndarray, arms: Sequence[str]) -> None:
    if X.ndim != 2 or ratios.shape != (X.shape[0], len(arms)):
        raise HyperdvrpError(f"{X.shape[0]} rows of features need a ratio per arm, got shape {ratios.shape}")
    if X.shape[0] < 3:
        raise HyperdvrpError(f"a selector needs at least 3 training days, got {X.shape[0]}")


def _medians(X: np.ndarray) -> np.ndarray:
    with np.errstate(all="ignore"):
        med = np.nanmedian(np.where(np.isfinite(X), X, np.nan), axis=0) if X.size else np.zeros(X.shape[1])
    return np.where(np.isfinite(med), med, 0.0)


def _fill(X: np.ndarray, med: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(X), X, med)


@dataclass
class RatioSelector:
    """Per arm, step-AIC OLS of its ratio to the reference arm; the smallest prediction wins.

    The reference arm is the one whose ratios are all 1 (the caller divides
    by it); its model is the constant 1.  ``selected_`` holds each arm's
    variables, ``coef_`` their coefficients (intercept first).
    """

    direction: str = "backward"
    name: str = "step-AIC OLS"
    selected_: dict[str, list[str]] = field(default_factory=dict)
    coef_: dict[str, np.ndarray] = field(default_factory=dict)

    def fit(
        self,
        X: np.ndarray,
        ratios: np.ndarray,
        arms: Sequence[str],
        features: Sequence[str],
        weights: np.ndarray | None = None,
    ) -> RatioSelector:
        """Fit every arm's model; ``weights`` are ignored (the paper's OLS weighs every day alike)."""
        _check(X, ratios, arms)
        self.arms_, self.features_ = list(arms), list(features)
        self.median_ = _medians(X)
        Xf = _fill(X, self.median_)
        self.selected_, self.coef_ = {}, {}
        for j, arm in enumerate(arms):
            y = ratios[:, j]
            if np.allclose(y, 1.0):  # the reference
                self.selected_[arm], self.coef_[arm] = [], np.array([1.0])
                continue
            selected, _ = step_aic(Xf, y, self.features_, direction=self.direction)
            cols = [self.features_.index(s) for s in selected]
            beta, *_ = np.linalg.lstsq(_design(Xf, cols), y, rcond=None)
            self.selected_[arm], self.coef_[arm] = selected, beta
        return self

    def ratios(self, X: np.ndarray) -> np.ndarray:
        """Predicted ratio of every arm (columns in arm order) for every row of ``X``."""
        Xf = _fill(np.asarray(X, dtype=float).reshape(-1, len(self.features_)), self.median_)
        cols = []
        for arm in self.arms_:
            idx = [self.features_.index(s) for s in self.selected_[arm]]
            cols.append(_design(Xf, idx) @ self.coef_[arm])
        return np.column_stack(cols)

    def predict(self, X: np.ndarray) -> np.ndarray:
        """The index of the chosen arm per row (the first of equal predictions)."""
        return np.argmin(self.ratios(X), axis=1)


@dataclass
class _Forests:
    """What the forest selectors share: the forests' settings, and a name that says whether days are weighted."""

    n_estimators: int = 300
    min_samples_leaf: int = 3
    random_state: int = 0
    weighted: bool = False
    name: str = ""

    #: the name, unweighted and weighted
    names: ClassVar[tuple[str, str]] = ("", "")

    def __post_init__(self) -> None:
        self.name = self.name or self.names[self.weighted]

    def _forest(self) -> dict:
        """The keyword arguments of every scikit-learn forest this selector fits."""
        return {
            "n_estimators": self.n_estimators,
            "min_samples_leaf": self.min_samples_leaf,
            "random_state": self.random_state,
            "n_jobs": 1,
        }


@dataclass
class ForestSelector(_Forests):
    """scikit-learn's random forest regressing every arm's ratio at once; the smallest prediction wins.

    With ``weighted``, each day weighs by the weight :func:`grouped_choices`
    passes (the reference arm's score): a sum of scores is decided by the
    days with large scores, and the forest then fits those best.
    """

    names: ClassVar[tuple[str, str]] = ("random forest", "random forest, days weighted by score")

    def fit(
        self,
        X: np.ndarray,
        ratios: np.ndarray,
        arms: Sequence[str],
        features: Sequence[str],
        weights: np.ndarray | None = None,
    ) -> ForestSelector:
        from sklearn.ensemble import RandomForestRegressor

        _check(X, ratios, arms)
        self.median_ = _medians(X)
        self.model_ = RandomForestRegressor(**self._forest()).fit(
            _fill(X, self.median_), ratios, sample_weight=weights if self.weighted else None
        )
        return self

    def ratios(self, X: np.ndarray) -> np.ndarray:
        pred = self.model_.predict(_fill(np.asarray(X, dtype=float), self.median_))
        return pred.reshape(len(X), -1)

    def predict(self, X: np.ndarray) -> np.ndarray:
        return np.argmin(self.ratios(X), axis=1)


@dataclass
class PairwiseSelector(_Forests):
    """For every pair of arms a random forest classifying which is better; the arm with the most votes wins.

    A day's weight in the pair's classifier is what choosing the worse of the
    two costs on it: the difference of their ratios, times the weight
    :func:`grouped_choices` passes (the reference arm's score) with
    ``weighted``, which makes it the difference of the two scores, what a
    sum of scores loses.  So the days where the pair barely differs (and
    the better one is mostly noise) hardly count.  Equal votes go to the arm
    with the larger summed probability of winning its pairs.
    """

    names: ClassVar[tuple[str, str]] = ("pairwise forests, cost-sensitive", "pairwise forests, cost = score difference")

    def fit(
        self,
        X: np.ndarray,
        ratios: np.ndarray,
        arms: Sequence[str],
        features: Sequence[str],
        weights: np.ndarray | None = None,
    ) -> PairwiseSelector:
        from sklearn.ensemble import RandomForestClassifier

        _check(X, ratios, arms)
        self.median_ = _medians(X)
        Xf = _fill(X, self.median_)
        scale = weights if self.weighted and weights is not None else np.ones(len(X))
        self.n_arms_ = len(arms)
        self.pairs_: dict[tuple[int, int], object] = {}
        for i in range(len(arms)):
            for j in range(i + 1, len(arms)):
                cost = np.abs(ratios[:, i] - ratios[:, j]) * scale
                first = ratios[:, i] < ratios[:, j]
                won = math.fsum(cost[first])
                if won == 0.0 or won == math.fsum(cost):  # one arm never loses where it matters: no model
                    self.pairs_[i, j] = float(won > 0.0)
                    continue
                self.pairs_[i, j] = RandomForestClassifier(**self._forest()).fit(Xf, first, sample_weight=cost)
        return self

    def wins(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each arm's votes (pairs it wins) and summed probability of winning its pairs, columns in arm order."""
        Xf = _fill(np.asarray(X, dtype=float), self.median_)
        votes = np.zeros((len(Xf), self.n_arms_), dtype=np.int64)
        prob = np.zeros(votes.shape)
        for (i, j), model in self.pairs_.items():
            if isinstance(model, float):
                p = np.full(len(Xf), model)
            else:
                classes = list(model.classes_)  # type: ignore[attr-defined]
                p = model.predict_proba(Xf)[:, classes.index(True)]  # type: ignore[attr-defined]
            votes[:, i] += p > 0.5
            votes[:, j] += p <= 0.5
            prob[:, i] += p
            prob[:, j] += 1.0 - p
        return votes, prob

    def predict(self, X: np.ndarray) -> np.ndarray:
        votes, prob = self.wins(X)
        return np.argmax(votes + 1e-3 * prob / max(1, self.n_arms_), axis=1)


#: the selectors a portfolio report compares, by name
SELECTORS = {"ols": RatioSelector, "forest": ForestSelector, "pairwise": PairwiseSelector}


def ratio_arrays(
    features: Mapping[str, Mapping[str, float]],
    scores: Mapping[str, Mapping[str, float]],
    groups: Mapping[str, str],
    arms: Sequence[str],
    reference: str,
    candidates: Sequence[str],
) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What a grouped hold-out fits on: the days with features and a source, and their arrays.

    Returns the days, their features (one row each, ``candidates`` in order),
    every arm's score over ``reference``'s, their sources, and the
    reference's score (the weight of a day).

    Raises
    ------
    HyperdvrpError
        When ``reference`` is not an arm, the days come from fewer than two
        sources, or a ratio is not finite.
    """
    if reference not in arms:
        raise HyperdvrpError(f"the reference arm {reference!r} is not one of the arms ({', '.join(arms)})")
    days = [d for d in scores if d in features and d in groups]
    if len({groups[d] for d in days}) < 2:
        raise HyperdvrpError("a grouped hold-out needs days of at least two sources")
    X = np.array([[float(features[d][c]) for c in candidates] for d in days], dtype=float)
    Y = np.array([[scores[d][a] / scores[d][reference] for a in arms] for d in days], dtype=float)
    if not np.isfinite(Y).all():
        raise HyperdvrpError("every score must be a finite positive number")
    g = np.array([groups[d] for d in days])
    w = np.array([scores[d][reference] for d in days], dtype=float)
    return days, X, Y, g, w


def grouped_choices(
    features: Mapping[str, Mapping[str, float]],
    scores: Mapping[str, Mapping[str, float]],
    groups: Mapping[str, str],
    arms: Sequence[str],
    reference: str,
    candidates: Sequence[str],
    selectors: Sequence[Selector],
) -> dict[str, dict[str, str]]:
    """Each selector's held-out choice for every day: ``{selector name: {day: arm}}``.

    One fold per source (:class:`sklearn.model_selection.LeaveOneGroupOut`):
    every day of the source is chosen by selectors fitted on the days of all
    other sources.  ``scores`` is ``{day: {arm: mean score}}`` (lower is
    better); the response is each arm's score over ``reference``'s, and
    each day's weight (for selectors that use one) the reference's score.
    """
    from sklearn.model_selection import LeaveOneGroupOut

    days, X, Y, g, w = ratio_arrays(features, scores, groups, arms, reference, candidates)
    out: dict[str, dict[str, str]] = {s.name: {} for s in selectors}
    for train, test in LeaveOneGroupOut().split(X, Y, g):
        for sel in selectors:
            chosen = sel.fit(X[train], Y[train], arms, candidates, weights=w[train]).predict(X[test])
            for i, j in zip(test, chosen, strict=True):
                out[sel.name][days[i]] = arms[int(j)]
    return out
