"""The contract every registered algorithm keeps, checked from outside over the whole registry.

- **No algorithm sees the future**: a day and its twin, in which every request
  revealed after ``t`` is moved far away and resized, give the same decisions
  up to ``t`` with the same seed.
- **Budgets**: evaluations are counted outside the algorithm (instrumented
  fitness functions, or PyVRP's own iteration count) and must equal what the
  algorithm reports, slice by slice, and stay within each slice's budget.
- **Seeds**: the same seed gives the same result.
- **Validity**: the executed schedule passes the independent validator.
- **Memory**: no algorithm keeps a slice's distance matrix past its slice, so
  the simulator, which drops its own before it makes the next, holds one at a time.

Each test runs over :data:`CASES`: every registered algorithm with its
defaults, and the options that change what an algorithm reads of the day.
An algorithm added to the registry without a probe below fails
:func:`test_every_registered_algorithm_has_a_probe`.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import pytest

from helpers import twin
from hyperdvrp.algorithms import ALGORITHMS, default_config, make_algorithm
from hyperdvrp.core import Instance, Result, load_instance, simulate, validate

#: evaluations a day of the contract may spend: enough for every swarm to run in the morning
BUDGET = 12_000
#: algorithms that draw nothing from the generator: another seed gives the same day
SEEDLESS = {"greedy"}
#: the twin changes every request revealed after this share of the day
MORNING = 0.25


class Counter:
    """Evaluations counted by instruments outside the algorithm, since the last reset."""

    def __init__(self) -> None:
        self.count = 0


def _wrap(monkeypatch, module, name: str, counter: Counter, rows: Callable) -> None:
    inner = getattr(module, name)

    def counted(*args, **kwargs):
        out = inner(*args, **kwargs)
        counter.count += rows(args, out)
        return out

    monkeypatch.setattr(module, name, counted)


def _probe_none(monkeypatch, counter: Counter) -> None:
    """greedy spends no evaluation: nothing to count."""


def _probe_2mpso(monkeypatch, counter: Counter) -> None:
    from hyperdvrp.algorithms.twompso import _twompso as twompso

    _wrap(monkeypatch, twompso, "_evaluate_centres", counter, lambda a, out: a[0].shape[0])
    _wrap(monkeypatch, twompso, "_evaluate_ranks", counter, lambda a, out: a[0].shape[0])
    _wrap(monkeypatch, twompso, "_plan_length", counter, lambda a, out: 1)


def _probe_memso(monkeypatch, counter: Counter) -> None:
    from hyperdvrp.algorithms import _memso as memso

    _wrap(monkeypatch, memso, "evaluate_swarm", counter, lambda a, out: a[-1].shape[0])


def _probe_hgs(monkeypatch, counter: Counter) -> None:
    import pyvrp

    _wrap(monkeypatch, pyvrp, "solve", counter, lambda a, out: out.num_iterations)


def _probe_race(monkeypatch, counter: Counter) -> None:
    """A race's evaluations are its members': the default race's, 2MPSO's and MEMSO's."""
    _probe_2mpso(monkeypatch, counter)
    _probe_memso(monkeypatch, counter)


#: name -> installs counters on the functions whose calls are the algorithm's evaluations
PROBES: dict[str, Callable] = {
    "greedy": _probe_none,
    "2mpso": _probe_2mpso,
    "memso": _probe_memso,
    "hgs": _probe_hgs,
    "race": _probe_race,
}
#: case -> (algorithm, parameters): the registry at its defaults, and 2MPSO and HGS with sampled future requests
#: (2MPSO also at the rate of the day's own arrivals, read from the known requests' reveal times)
CASES: dict[str, tuple[str, dict]] = {name: (name, {}) for name in sorted(ALGORITHMS)} | {
    "2mpso-anticipation": ("2mpso", {"anticipation": 1.0}),
    "hgs-anticipation": ("hgs", {"anticipation": 1.0}),
    "2mpso-observed-rate": ("2mpso", {"anticipation": 1.0, "morning_weight": 0.0}),
}


def _make(case: str):
    name, params = CASES[case]
    return make_algorithm(name, **params)


def _config(case: str, **overrides):
    return default_config(CASES[case][0], **overrides)


def morning_plans(instance: Instance, case: str, t: float, seed: int = 3) -> list[tuple[float, list[list[int]], int]]:
    """Every plan the algorithm returned at a slice starting at or before ``t``, with its evaluations.

    Those plans were made on what was known at their slice, which is the same
    in a day and its twin; so are the known indices they are written in.
    """
    algo = _make(case)
    optimize = algo.optimize
    plans = []

    def watched(snapshot):
        plan = optimize(snapshot)
        if snapshot.time <= t:
            plans.append((snapshot.time, [list(map(int, r)) for r in plan.routes], plan.evaluations))
        return plan

    algo.optimize = watched
    simulate(instance, algo, _config(case, budget=BUDGET), seed=seed)
    return plans


@contextmanager
def audited(monkeypatch, case: str) -> Iterator[tuple[object, list[tuple[int, int, int]]]]:
    """An algorithm whose every slice is recorded as ``(counted, reported, budget)``."""
    counter = Counter()
    PROBES[CASES[case][0]](monkeypatch, counter)
    algo = _make(case)
    optimize = algo.optimize
    slices: list[tuple[int, int, int]] = []

    def watched(snapshot):
        counter.count = 0
        plan = optimize(snapshot)
        slices.append((counter.count, plan.evaluations, snapshot.budget))
        return plan

    algo.optimize = watched
    yield algo, slices


def run(instance: Instance, case: str, seed: int = 3) -> Result:
    return simulate(instance, _make(case), _config(case, budget=BUDGET), seed=seed)


def test_every_registered_algorithm_has_a_probe():
    assert set(PROBES) == set(ALGORITHMS)


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("instance", ["c100", "tai75a"])
def test_no_decision_depends_on_a_later_request(case, instance):
    day = load_instance(instance)
    t = MORNING * day.day_length
    a, b = morning_plans(day, case, t), morning_plans(twin(day, t), case, t)
    assert len(a) >= 5 and sum(len(r) for _, routes, _ in a for r in routes) >= 20  # a morning with work in it
    assert a == b


@pytest.mark.parametrize("case", list(CASES))
def test_evaluations_are_counted_and_within_each_slice_budget(monkeypatch, case):
    inst = load_instance("c50")
    cfg = _config(case, budget=BUDGET)
    with audited(monkeypatch, case) as (algo, slices):
        result = simulate(inst, algo, cfg, seed=2)
    assert [c for c, _, _ in slices] == [r for _, r, _ in slices]
    assert all(r <= b for _, r, b in slices)
    assert result.evaluations == sum(r for _, r, _ in slices)
    if case != "greedy":
        assert result.evaluations > 0.5 * BUDGET  # the counters saw real work


@pytest.mark.parametrize("case", list(CASES))
def test_same_seed_same_result_and_valid(case):
    inst = load_instance("tai75a")
    cfg = _config(case, budget=BUDGET)
    a, b = run(inst, case, seed=5), run(inst, case, seed=5)
    assert a.to_dict() | {"wall_time_s": 0} == b.to_dict() | {"wall_time_s": 0}
    assert validate(inst, a.schedule, cfg) == []


@pytest.mark.parametrize("case", list(CASES))
def test_a_late_cutoff_completes_with_a_valid_schedule(case):
    """At cut-off 0.9 requests arrive too late for any vehicle: they are rejected, the day goes on."""
    inst = load_instance("tai75a")
    cfg = _config(case, budget=BUDGET, cutoff=0.9)
    result = simulate(inst, _make(case), cfg, seed=1)
    assert result.rejected
    assert validate(inst, result.schedule, cfg) == []


@pytest.mark.parametrize("case", list(CASES))
def test_another_seed_gives_another_day_unless_the_algorithm_draws_nothing(case):
    inst = load_instance("c75")
    a, c = run(inst, case, seed=5), run(inst, case, seed=6)
    assert (a.schedule == c.schedule) == (case in SEEDLESS)


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("budget", [0, 1, 39, 41, 1_001])
def test_tiny_budgets_stay_valid_and_within_every_slice(monkeypatch, case, budget):
    """Slices below any population size, budgets that are no multiple of anything, none at all."""
    inst = load_instance("tai75a")
    cfg = _config(case, budget=budget)
    with audited(monkeypatch, case) as (algo, slices):
        result = simulate(inst, algo, cfg, seed=1)
    assert all(c == r <= b for c, r, b in slices)
    assert result.evaluations <= budget
    assert validate(inst, result.schedule, cfg) == []


@pytest.mark.parametrize("case", list(CASES))
def test_no_algorithm_keeps_a_distance_matrix_past_its_slice(case):
    """When a slice's matrix is replaced, the previous one is gone: two are never alive together."""
    algo = _make(case)
    optimize = algo.optimize
    matrices: list[tuple[int, weakref.ref]] = []
    kept: list[int] = []

    def watched(snapshot):
        current = snapshot.day.distances
        kept.extend(s for s, ref in matrices if ref() is not None and ref() is not current)
        matrices.append((snapshot.slice_index, weakref.ref(current)))
        del current
        return optimize(snapshot)

    algo.optimize = watched
    simulate(load_instance("c50"), algo, _config(case, budget=BUDGET), seed=1)
    assert len({id(ref) for _, ref in matrices}) >= 10  # a new matrix at every slice with a reveal
    assert kept == []
