"""The hyper-heuristic in operation: choose MEMSO or 2MPSO in the morning, run it, learn at night.

The paper (Section 4, Fig. 1) runs one algorithm per working day: the
features of the requests known at the start of the day
(:func:`hyperdvrp.selection._features.compute_features`) go into the step-AIC OLS model
of ``avg(MEMSO) / avg(2MPSO)`` (:mod:`hyperdvrp.selection`), the algorithm
predicted to be better produces the plan, and the other one may run too (at
night) so that the model, refitted on every stored result, learns from the
day.  :class:`HyperHeuristic` is that loop, scikit-learn style::

    hh = HyperHeuristic("hyperdvrp.sqlite").fit()
    hh.choose("c50")                    # Choice: algorithm, prediction, ...
    hh.solve("c50", seed=1, train=True)  # Solution: the plan; both runs stored

Where the training data comes from
----------------------------------
The results store (:mod:`hyperdvrp.experiments._store`) holds one row per run.  A model
compares like with like, so :func:`training_data` takes one configuration per
algorithm at one budget: the published settings (what ``experiment run`` and
``hh solve --train`` use) when the store has them, otherwise the only
configuration it holds; anything else is ambiguous and an error.  Per
instance, the two per-run lists give the averages (the model's response) and
Welch's t-test (the significance of the difference); instances with runs of
only one algorithm are left out.

Features are computed in one of two conventions
(:data:`hyperdvrp.selection._features.CONVENTIONS`): ``"morning"`` uses only what is
known at ``t = 0`` (or a declared service area) and is the default, since a
choice for a day that is not over must not read the rest of it;
``"paper"`` scales by the whole day's locations, as the paper's Table 2, and
is kept for reproducing the paper.  A model remembers the convention it was
fitted in and is applied to features of that convention only.

The store keys runs by instance *name*; the model needs the instance's
features, so the name must lead back to the requests.  A shipped benchmark
is stored under its name (``"c50"``); any other file under its absolute path
(:func:`hyperdvrp.core._instance.instance_key`), which :func:`hyperdvrp.core._instance.load_instance` reads
back.  The features of training instances and of the instance to solve are
computed by the same function with the same settings, as they must be for
the model to apply.

When the store has fewer instances than the model needs (its ten candidate
variables need twelve), :meth:`HyperHeuristic.fit` falls back to a model
fitted on the paper's Table 3 results and says why in :attr:`notes_`: against
the paper's own Table 2 in the paper convention, against the 21 benchmarks'
morning features in the morning convention.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from ..algorithms._registry import column, label, make_algorithm
from ..algorithms._solve import default_config
from ..core._errors import HyperdvrpError
from ..core._instance import BENCHMARKS, Instance, instance_key, load_instance
from ..core._schedule import Schedule
from ..core._simulation import Result, SimulationConfig
from ..selection import (
    CHOICES,
    PAPER_MODEL_FEATURES,
    FittedModel,
    fit_model,
    paper_features,
    paper_results,
)
from ..selection._features import CONVENTIONS, DEFAULT_N_REFS, compute_features, day_features
from ._runner import RunSpec, execute_run
from ._store import ResultsStore, RunKey, RunRecord, StoreNotFoundError, check_store, config_hash

__all__ = [
    "PAPER_BUDGET",
    "MIN_FIT",
    "MIN_LOO",
    "LABELS",
    "NotEnoughInstancesError",
    "ConfigChoice",
    "TrainingData",
    "Choice",
    "Solution",
    "HyperHeuristic",
    "published_spec",
    "training_data",
    "computed_features",
]

#: the paper's budget: "the order of the total fitness function evaluations ... equal to 10^6"
PAPER_BUDGET = 1_000_000

#: registry name -> the label :mod:`hyperdvrp.selection` and the paper's tables use
LABELS: dict[str, str] = {a: label(a) for a in CHOICES}

#: instances a fit needs: the full model's coefficients (10 variables + intercept) plus one residual df
MIN_FIT = len(PAPER_MODEL_FEATURES) + 2
#: instances leave-one-out needs: every fold fits on all but one
MIN_LOO = MIN_FIT + 1


class NotEnoughInstancesError(HyperdvrpError):
    """The store holds too few instances with runs of both algorithms for what was asked."""


def published_spec(key: str, algorithm: str, seed: int, budget: int) -> RunSpec:
    """The run of ``algorithm`` at its published settings and ``budget``, as ``experiment run`` plans it.

    The same cell :func:`hyperdvrp.experiments._runner.plan_grid` builds (default
    parameters, default simulation settings with the budget replaced), so a
    run trained by the hyper-heuristic and a run of the experiment grid share
    one configuration hash and are samples of one distribution.  Unlike
    ``plan_grid`` it accepts a file path as the instance.
    """
    config, params, digest = _published_cell(algorithm, budget)
    return RunSpec(key, algorithm, seed, config, params, digest)


def _published_cell(algorithm: str, budget: int) -> tuple[SimulationConfig, dict, str]:
    """The published settings at ``budget``, the default parameters, and their configuration hash."""
    config = default_config(algorithm, budget=budget)
    params = make_algorithm(algorithm).params()
    return config, params, config_hash(config.to_dict(), params)


# --------------------------------------------------------------------------- training data


@dataclass(frozen=True)
class ConfigChoice:
    """The configuration of one algorithm the training data uses, and why that one."""

    algorithm: str
    config_hash: str
    reason: str  # "published settings" or "the only configuration at this budget"

    def __str__(self) -> str:
        return f"{self.algorithm} {self.config_hash} ({self.reason})"


@dataclass(frozen=True)
class TrainingData:
    """The results table a store gives at one budget.

    Attributes
    ----------
    source
        Where it came from (for messages).
    budget
        The budget of every run used.
    configs
        Per algorithm, the configuration used; ``None`` when the store has no
        run of that algorithm at this budget.
    results
        ``{instance: {"memso_runs": [...], "twompso_runs": [...]}}``, the
        shape :func:`hyperdvrp.selection.results_from_mapping` takes, for the
        instances with runs of both algorithms: the shipped benchmarks in the
        paper's order, then files by path.
    one_sided
        Instances with runs of one algorithm only (left out).
    budgets
        Every budget the store holds runs of MEMSO or 2MPSO at, for the
        message when this one has too few.
    """

    source: str
    budget: int
    configs: dict[str, ConfigChoice | None]
    results: dict[str, dict[str, list[float]]]
    one_sided: tuple[str, ...] = ()
    budgets: tuple[int, ...] = ()

    def describe(self) -> str:
        """One line: the store, the budget, the configurations and how many instances."""
        used = ", ".join(str(c) if c else f"{alg}: none" for alg, c in self.configs.items())
        n = len(self.results)
        text = (
            f"results from {self.source} at budget {self.budget}: {used}; {n} instance{'s' if n != 1 else ''} with both"
        )
        if self.one_sided:
            text += f" ({len(self.one_sided)} with one algorithm only, left out)"
        return text

    def shortfall(self, needed: int, purpose: str) -> str | None:
        """Why this data cannot serve ``purpose``, or ``None`` if it has ``needed`` instances."""
        n = len(self.results)
        if n >= needed:
            return None
        text = (
            f"{self.source} holds runs of both MEMSO and 2MPSO at budget {self.budget} for {n} "
            f"instance{'s' if n != 1 else ''}; {purpose} needs at least {needed}"
        )
        others = [b for b in self.budgets if b != self.budget]
        if others:
            text += f" (the store also holds runs at budget {', '.join(map(str, others))})"
        return text


def _choose_config(store: ResultsStore, algorithm: str, budget: int) -> ConfigChoice | None:
    hashes = sorted({r.config_hash for r in store.runs(algorithm=algorithm, budget=budget)})
    if not hashes:
        return None
    published = _published_cell(algorithm, budget)[2]
    if published in hashes:
        return ConfigChoice(algorithm, published, "published settings")
    if len(hashes) == 1:
        return ConfigChoice(algorithm, hashes[0], "the only configuration at this budget")
    raise HyperdvrpError(
        f"{store.path} holds {len(hashes)} configurations of {algorithm} at budget {budget} "
        f"({', '.join(hashes)}) and none is the published one: cannot tell which to train on; "
        "keep one configuration per algorithm in a store ('experiment summary' lists them)"
    )


def _table_order(key: str) -> tuple[int, str]:
    return (BENCHMARKS.index(key) if key in BENCHMARKS else len(BENCHMARKS), key)


def training_data(store: ResultsStore, budget: int = PAPER_BUDGET) -> TrainingData:
    """MEMSO's and 2MPSO's runs per instance, one configuration each, at ``budget``.

    Raises
    ------
    HyperdvrpError
        When an algorithm has several configurations at ``budget`` and none
        is the published one.
    """
    configs = {alg: _choose_config(store, alg, budget) for alg in LABELS}
    per_alg: dict[str, dict[str, list[float]]] = {}
    for alg, choice in configs.items():
        totals = store.totals(algorithm=alg, config_hash=choice.config_hash, budget=budget) if choice else {}
        per_alg[alg] = {inst: runs for (inst, _), runs in totals.items()}
    memso, twompso = per_alg["memso"], per_alg["2mpso"]
    # the paper's table order, then other files by path
    both = sorted((inst for inst in memso if inst in twompso), key=_table_order)
    results = {
        inst: {f"{column('memso')}_runs": memso[inst], f"{column('2mpso')}_runs": twompso[inst]} for inst in both
    }
    one_sided = tuple(sorted(set(memso) ^ set(twompso)))
    budgets = tuple(sorted({r.budget for alg in LABELS for r in store.runs(algorithm=alg)}))
    return TrainingData(f"the store {Path(store.path).name}", budget, configs, results, one_sided, budgets)


# --------------------------------------------------------------------------- features


@lru_cache(maxsize=256)
def _shipped_features(name: str, random_state: int, n_refs: int, convention: str) -> tuple[tuple[str, float], ...]:
    """Features of a shipped benchmark, computed once per process (the files never change)."""
    return tuple(compute_features(name, random_state=random_state, n_refs=n_refs, convention=convention).items())


def _features_of(
    instance: Instance | str | Path, random_state: int, n_refs: int, convention: str = "morning"
) -> dict[str, float]:
    if isinstance(instance, str) and instance in BENCHMARKS:
        return dict(_shipped_features(instance, random_state, n_refs, convention))
    return compute_features(load_instance(instance), random_state=random_state, n_refs=n_refs, convention=convention)


def computed_features(
    keys: Iterable[str], *, random_state: int = 0, n_refs: int = DEFAULT_N_REFS, convention: str = "morning"
) -> tuple[dict[str, dict[str, float]], dict[str, str]]:
    """Features of stored instances, keyed as the store keys them.

    Unlike :func:`hyperdvrp.selection._features.feature_table` (keyed by the instance's
    own name), a key here may be a file path.  A key whose file cannot be
    read any more, or whose features are undefined (fewer than two requests
    known in the morning), cannot be a training point: it is returned among
    the skipped ones with the reason, so that one stale row does not stop
    the hyper-heuristic.

    Returns
    -------
    table, skipped
        ``{key: features}`` and ``{key: why it was skipped}``.
    """
    table: dict[str, dict[str, float]] = {}
    skipped: dict[str, str] = {}
    for key in keys:
        try:
            row = _features_of(key, random_state, n_refs, convention)
        except HyperdvrpError as exc:
            skipped[key] = str(exc)
            continue
        bad = [f for f in PAPER_MODEL_FEATURES if not math.isfinite(row[f])]
        if bad:
            skipped[key] = f"undefined features {', '.join(bad)} (fewer than two requests known in the morning)"
            continue
        table[key] = row
    return table, skipped


# --------------------------------------------------------------------------- the hyper-heuristic


@dataclass(frozen=True)
class Choice:
    """What the model chose for one instance, and from what.

    ``algorithm`` is the registry name (``"memso"`` or ``"2mpso"``, what
    ``hyperdvrp solve -a`` takes); ``prediction`` the predicted
    ``avg(MEMSO)/avg(2MPSO)``; ``model_source`` ``"store"`` or ``"paper"``.
    """

    instance: str
    algorithm: str
    prediction: float
    model_source: str
    selected: tuple[str, ...]
    features: dict[str, float]

    @property
    def other(self) -> str:
        """The registry name of the algorithm not chosen (``--train`` runs it too)."""
        return CHOICES[1] if self.algorithm == CHOICES[0] else CHOICES[0]

    def to_dict(self) -> dict[str, object]:
        """The ``"hyper_heuristic"`` part of ``hh solve``'s JSON (undefined features as ``null``)."""
        return {
            "chosen": self.algorithm,
            "prediction": self.prediction,
            "model_source": self.model_source,
            "selected": list(self.selected),
            "features": {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in self.features.items()},
        }


@dataclass(frozen=True)
class Solution:
    """A solved day: the choice, the chosen algorithm's result, and what training stored.

    ``stored`` holds the keys this call added to the store (both runs with
    ``train=True``, unless they were stored already; empty otherwise);
    ``other`` is the other algorithm's run when it was trained.
    """

    choice: Choice
    result: Result
    stored: tuple[RunKey, ...] = ()
    other: RunRecord | None = None


def _as_result(record: RunRecord, name: str) -> Result:
    """The :class:`Result` a record was made from (``solve``'s return value, validated there)."""
    return Result(
        instance=name,
        algorithm=record.algorithm,
        seed=record.seed,
        config=SimulationConfig(**record.simulation),
        schedule=Schedule.from_list(record.routes or [], record.rejected or []),  # execute_run's records carry it
        evaluations=record.evaluations,
        wall_time_s=record.wall_time_s,
        params=record.params,
    )


@dataclass
class HyperHeuristic:
    """Choose MEMSO or 2MPSO per instance with a model fitted on a results store.

    Parameters
    ----------
    store
        The results store to train on (and to store trained runs in); with
        ``None`` the model is the paper's.
    budget
        Evaluations per run: the budget of the training runs used and of
        the runs :meth:`solve` makes.  The ratio the model predicts depends
        on it, so the two are the same.
    random_state, n_refs
        The gap statistic's seed and reference sets, used for the features
        of the training instances and of every instance chosen for alike.
    direction
        Step-AIC search, see :func:`hyperdvrp.selection.step_aic`.
    convention
        How the features are computed: ``"morning"`` (only what is known at
        ``t = 0``; the default) or ``"paper"`` (the paper's whole-day frame,
        for reproducing it).  The model is fitted and applied in it.

    Attributes
    ----------
    model_ : FittedModel
        After :meth:`fit`.
    model_source_ : str
        ``"store"`` or ``"paper"`` (the fallback).
    training_ : TrainingData or None
        What the store gave (``None`` without a store or when it is missing).
    notes_ : list of str
        Why the fallback was taken, which instances were skipped; for the user.
    """

    store: str | Path | None = None
    budget: int = PAPER_BUDGET
    random_state: int = 0
    n_refs: int = DEFAULT_N_REFS
    direction: str = "backward"
    convention: str = "morning"
    model_: FittedModel | None = field(default=None, init=False, repr=False)
    model_source_: str | None = field(default=None, init=False)
    training_: TrainingData | None = field(default=None, init=False, repr=False)
    notes_: list[str] = field(default_factory=list, init=False, repr=False)

    def fit(self) -> HyperHeuristic:
        """Fit the model on the store, or on the paper's tables when the store has too few instances."""
        if self.convention not in CONVENTIONS:
            raise HyperdvrpError(f"convention must be one of {', '.join(CONVENTIONS)}, got {self.convention!r}")
        self.notes_ = []
        self.training_ = None
        if self.store is not None:
            try:
                with ResultsStore(self.store, create=False) as db:
                    self.training_ = training_data(db, self.budget)
            except StoreNotFoundError:
                self.notes_.append(f"no results store at {self.store}")
        if self.training_ is not None:
            why = self.training_.shortfall(MIN_FIT, "a fit")
            if why is None:
                results = dict(self.training_.results)
                features, skipped = computed_features(
                    results, random_state=self.random_state, n_refs=self.n_refs, convention=self.convention
                )
                for key, reason in skipped.items():
                    self.notes_.append(f"left out {key}: {reason}")
                    del results[key]
                if len(results) >= MIN_FIT:
                    self.model_ = fit_model(features, results, direction=self.direction, convention=self.convention)
                    self.model_source_ = "store"
                    return self
                why = f"{len(results)} stored instances have computable features; a fit needs at least {MIN_FIT}"
            self.notes_.append(why)
        if self.convention == "paper":
            self.notes_.append("using the model fitted on the paper's Tables 2 and 3 (21 benchmarks)")
            features = paper_features()
        else:
            self.notes_.append(
                "using the model fitted on the paper's Table 3 results and the 21 benchmarks' morning features"
            )
            features = {b: _features_of(b, self.random_state, self.n_refs, "morning") for b in BENCHMARKS}
        self.model_ = fit_model(features, paper_results(), direction=self.direction, convention=self.convention)
        self.model_source_ = "paper"
        return self

    def _fitted(self) -> FittedModel:
        if self.model_ is None:
            raise HyperdvrpError("the hyper-heuristic is not fitted: call fit() first")
        return self.model_

    def features(self, instance: Instance | str | Path, area: tuple[float, ...] | None = None) -> dict[str, float]:
        """The features of ``instance``'s morning requests, computed as for the training instances.

        ``area`` declares the day's service area (morning convention only).
        """
        if area is None:
            return _features_of(instance, self.random_state, self.n_refs, self.convention)
        inst = instance if isinstance(instance, Instance) else load_instance(instance)
        return compute_features(
            inst, random_state=self.random_state, n_refs=self.n_refs, convention=self.convention, area=area
        )

    def choose(self, instance: Instance | str | Path, area: tuple[float, ...] | None = None) -> Choice:
        """Predict the MEMSO/2MPSO ratio of ``instance`` and pick the algorithm.

        Raises
        ------
        HyperdvrpError
            If a feature the model uses is undefined for ``instance`` (fewer
            than two requests known in the morning).
        """
        inst = instance if isinstance(instance, Instance) else load_instance(instance)
        row = self.features(instance if isinstance(instance, str) else inst, area)  # a name hits the cache
        return self._choice(inst.name, row, self.convention)

    def choose_day(
        self,
        depot: tuple[float, float],
        capacity: float,
        coords,
        demand,
        *,
        area: tuple[float, float, float, float] | None = None,
        name: str = "",
    ) -> Choice:
        """Choose for a day that has just begun, from the depot and the requests known now.

        The features are the morning convention's (:func:`hyperdvrp.selection._features.day_features`),
        in the frame of ``area`` if the day declares one; the model must have
        been fitted in the morning convention.
        """
        row = day_features(
            depot, capacity, coords, demand, area=area, random_state=self.random_state, n_refs=self.n_refs
        )
        return self._choice(name, row, "morning")

    def _choice(self, name: str, row: dict[str, float], convention: str) -> Choice:
        model = self._fitted()
        if model.convention != convention:
            raise HyperdvrpError(
                f"the model was fitted on features in the {model.convention} convention; "
                f"it cannot be applied to features in the {convention} convention"
            )
        bad = [f for f in model.selected if not math.isfinite(row[f])]
        if bad:
            raise HyperdvrpError(
                f"{name}: the model uses {', '.join(bad)}, undefined for this day "
                "(fewer than two requests known in the morning)"
            )
        prediction = float(model.predict(row))
        algorithm = CHOICES[0] if prediction < 1.0 else CHOICES[1]
        return Choice(name, algorithm, prediction, str(self.model_source_), tuple(model.selected), row)

    def solve(
        self, instance: str | Path, seed: int = 1, *, train: bool = False, area: tuple[float, ...] | None = None
    ) -> Solution:
        """Choose, run the chosen algorithm, and with ``train`` run the other too and store both.

        The runs are the experiment runner's (:func:`hyperdvrp.experiments._runner.execute_run`
        on :func:`published_spec` at :attr:`budget`), so trained runs are
        ordinary store records: ``experiment summary`` and the next
        :meth:`fit` see them like any other.  The model is not refitted here;
        call :meth:`fit` again to learn from them.

        Parameters
        ----------
        instance
            A shipped name or a file path (what the store can key).
        seed
            Seed of both runs.
        train
            Also run the other algorithm and store both runs (the store is
            created if missing).
        area
            The day's service area, for the morning features.
        """
        store = self.store
        if train and store is None:
            raise HyperdvrpError("training needs a results store to write the runs to")
        if train and store is not None:
            check_store(store)  # a foreign file is refused before the runs, not after
        choice = self.choose(instance, area)
        key = instance_key(instance)
        chosen = execute_run(published_spec(key, choice.algorithm, seed, self.budget))
        result = _as_result(chosen, choice.instance)
        if not train:
            return Solution(choice, result)
        other_alg = choice.other
        other = execute_run(published_spec(key, other_alg, seed, self.budget))
        assert store is not None  # refused above when training
        with ResultsStore(store) as db:
            stored = tuple(rec.key for rec in (chosen, other) if db.add(rec))
        return Solution(choice, result, stored, other)
