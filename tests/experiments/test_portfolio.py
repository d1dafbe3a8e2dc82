"""A portfolio's runs: planned day by day, found again in the store, scored with what they rejected."""

from dataclasses import replace

import numpy as np
import pytest

from helpers import record
from hyperdvrp.experiments import ResultsStore
from hyperdvrp.experiments._arms import Arm
from hyperdvrp.experiments._corpus import load_day, parse_day
from hyperdvrp.experiments._portfolio import plan_portfolio, portfolio_scores

ARMS = (Arm("g", "greedy"), Arm("ge", "greedy", {}, {"dispatch": "early"}))
DAYS = [parse_day("c50"), parse_day("day:variant:c50:seed=1:cutoff=0.9:capacity=1")]


def test_runs_are_planned_day_by_day_and_round_by_round():
    specs = plan_portfolio(DAYS, ARMS, 2, budget=100)
    assert [(s.instance == DAYS[1].key, s.config.dispatch, s.seed) for s in specs] == [
        (False, "late", 1), (False, "early", 1), (True, "late", 1), (True, "early", 1),
        (False, "late", 2), (False, "early", 2), (True, "late", 2), (True, "early", 2),
    ]
    assert {s.config.cutoff for s in specs if s.instance == DAYS[1].key} == {0.9}


def _store(tmp_path, rejected=None, runs=1, total=lambda spec: 100.0 if spec.config.dispatch == "late" else 90.0):
    path = tmp_path / "s.sqlite"
    with ResultsStore(path) as db:
        for spec in plan_portfolio(DAYS, ARMS, runs):
            rec = record(spec.instance, spec.algorithm, spec.seed, total=total(spec))
            rec = replace(rec, config_hash=spec.config_hash, simulation=spec.config.to_dict(), params=spec.params,
                          routes=[], rejected=rejected if spec.instance == DAYS[1].key else [])
            db.add(rec)
    return path


def test_scores_are_found_by_planning_the_same_runs(tmp_path):
    scores = portfolio_scores(_store(tmp_path), DAYS, ARMS)
    assert [s.day.key for s in scores] == [d.key for d in DAYS]
    assert scores[0].scores == {"g": (100.0,), "ge": (90.0,)}
    # another budget is another configuration: nothing is found
    assert portfolio_scores(tmp_path / "s.sqlite", DAYS, ARMS, budget=5) == []


def test_a_rejected_request_costs_a_round_trip(tmp_path):
    scores = portfolio_scores(_store(tmp_path, rejected=[{"request": 3, "time": 1.0, "reason": "late"}]), DAYS, ARMS)
    x, y = load_day(DAYS[1].key).coords[[0, 3]].T
    trip = 2 * float(np.hypot(x[1] - x[0], y[1] - y[0]))
    assert scores[1].scores["g"][0] == pytest.approx(100.0 + trip)
    assert scores[0].scores["g"][0] == 100.0


def test_training_on_the_first_runs_leaves_the_later_seeds_out(tmp_path):
    from hyperdvrp.experiments._portfolio_report import training

    path = _store(tmp_path, runs=2, total=lambda spec: 100.0 * spec.seed)
    first = training(path, ARMS, days=DAYS, min_sources=0, runs=1)
    every = training(path, ARMS, days=DAYS, min_sources=0)
    assert first.means[DAYS[0].key] == {"g": 100.0, "ge": 100.0}
    assert every.means[DAYS[0].key] == {"g": 150.0, "ge": 150.0}
    assert first.features == every.features
