"""A generated 1,000-request day goes through the experiment runner and the hyper-heuristic unchanged."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from helpers import run_cli
from hyperdvrp.algorithms import solve
from hyperdvrp.core import generate_day, write_instance
from hyperdvrp.experiments import ResultsStore, plan_grid, run_experiment

#: evaluations of a run: tiny, the point is that a day of this size goes through
BUDGET = 400


@pytest.fixture(scope="module")
def city(tmp_path_factory) -> Path:
    return write_instance(generate_day(1_000, layout="mixed", seed=11), tmp_path_factory.mktemp("city") / "city.vrp")


@pytest.mark.slow  # two runs in a worker process, and the same two again offline: about 10 s
def test_the_runner_stores_runs_of_a_1000_request_day_as_solve_makes_them(city, tmp_path):
    specs = plan_grid([str(city)], ["greedy", "memso"], 1, budget=BUDGET)
    report = run_experiment(specs, tmp_path / "r.sqlite", workers=1, progress=False)
    assert (report.planned, report.stored, report.failures) == (2, 2, [])
    with ResultsStore(tmp_path / "r.sqlite") as db:
        runs = {r.algorithm: r for r in db.runs(schedules=True)}
    assert set(runs) == {"greedy", "memso"}
    for name, run in runs.items():
        offline = solve(city, name, seed=run.seed, budget=BUDGET)
        assert run.total_distance == offline.total_distance and run.evaluations == offline.evaluations
        assert sum(len(r["stops"]) for r in run.routes) + len(run.rejected or []) == 1_000


@pytest.mark.slow  # the gap statistic of 500 morning requests takes most of its 25 s
def test_the_hyper_heuristic_solves_a_1000_request_day(capsys, city, tmp_path):
    out = tmp_path / "hh.json"
    rc, stdout, _ = run_cli(
        capsys,
        ["hh", "solve", str(city), "--store", str(tmp_path / "none.sqlite"), "--budget", str(BUDGET), "-o", str(out)],
    )
    assert rc == 0
    data = json.loads(out.read_text())
    chosen = data["hyper_heuristic"]["chosen"]
    assert chosen in {"2mpso", "memso"} and data["algorithm"] == chosen
    again = solve(city, chosen, seed=1, budget=BUDGET)
    assert data["total_distance"] == pytest.approx(again.total_distance)
    assert sum(len(r["stops"]) for r in data["routes"]) + len(data["rejected"]) == 1_000
