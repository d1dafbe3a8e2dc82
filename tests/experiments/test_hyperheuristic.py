"""The hyper-heuristic: training data from a store, ``hh model|loo`` on a store, ``hh solve``."""

from __future__ import annotations

import json
import shutil
from dataclasses import replace

import pytest
from scipy.stats import ttest_ind

from helpers import fill, one_line_error, paper_like_runs, records, run_cli, twin
from hyperdvrp.algorithms import solve
from hyperdvrp.core import HyperdvrpError, known_at_start, paper_table3
from hyperdvrp.core._instance import BENCHMARKS, instance_key, load_instance, shipped_path
from hyperdvrp.experiments import (
    MIN_FIT,
    HyperHeuristic,
    ResultsStore,
    computed_features,
    plan_grid,
    published_spec,
    training_data,
)
from hyperdvrp.selection import compute_features, fit_model, paper_features, paper_results

BUDGET = 2000  # evaluations per run of the tests that solve: a fraction of a second each


def _averages(store_path, budget=10**6):
    with ResultsStore(store_path, create=False) as store:
        return training_data(store, budget).results


@pytest.fixture(scope="module")
def store13(tmp_path_factory):
    """Paper-like runs (3 per algorithm) of the first 13 benchmarks: enough for leave-one-out."""
    return fill(tmp_path_factory.mktemp("store") / "s.sqlite", BENCHMARKS[:13])


# --------------------------------------------------------------------------- training data


def test_published_spec_is_the_experiment_grid_cell():
    for alg in ("memso", "2mpso"):
        grid = plan_grid(["c50"], [alg], 1, seed_start=7, budget=BUDGET)[0]
        spec = published_spec("c50", alg, 7, BUDGET)
        assert (spec.config_hash, spec.config, spec.params, spec.seed) == (
            grid.config_hash,
            grid.config,
            grid.params,
            grid.seed,
        )
    assert published_spec("c50", "memso", 1, BUDGET).config_hash != published_spec("c50", "memso", 1, 10**6).config_hash


def test_training_data_prefers_the_published_configuration(tmp_path):
    path = fill(tmp_path / "s.sqlite", ["c50", "c75"])
    other = published_spec("c50", "memso", 1, 10**6)
    with ResultsStore(path) as store:
        # a second MEMSO configuration at the same budget (other parameters), and a one-sided instance
        for rec in records("c50", "memso", [1.0, 2.0], 10**6):
            store.add(replace(rec, config_hash="f" * 16, params={**other.params, "c1": 9.0}))
        for rec in records("c100", "memso", [900.0], 10**6):
            store.add(rec)
        data = training_data(store, 10**6)
    assert data.configs["memso"].config_hash == other.config_hash
    assert data.configs["memso"].reason == "published settings"
    assert list(data.results) == ["c50", "c75"]  # c100 has MEMSO only
    assert data.one_sided == ("c100",)
    assert data.results["c50"]["memso_runs"] == pytest.approx(paper_like_runs("c50", "memso"))
    assert "1 with one algorithm only" in data.describe()


def test_training_data_takes_the_only_configuration_and_refuses_ambiguity(tmp_path):
    path = tmp_path / "s.sqlite"
    with ResultsStore(path) as store:
        for alg in ("memso", "2mpso"):
            for rec in records("c50", alg, [600.0, 610.0], 10**6):
                store.add(replace(rec, config_hash=alg[0] * 16))
        data = training_data(store, 10**6)
        assert data.configs["memso"].reason == "the only configuration at this budget"
        assert data.results["c50"]["twompso_runs"] == [600.0, 610.0]
        for rec in records("c75", "memso", [900.0], 10**6):
            store.add(replace(rec, config_hash="x" * 16))
        with pytest.raises(HyperdvrpError, match="2 configurations of memso at budget 1000000"):
            training_data(store, 10**6)


def test_shortfall_names_the_count_and_other_budgets(tmp_path):
    path = fill(tmp_path / "s.sqlite", ["c50", "c75"], budget=5000)
    with ResultsStore(path) as store:
        data = training_data(store, 10**6)
    why = data.shortfall(MIN_FIT, "a fit")
    assert "for 0 instances; a fit needs at least 12" in why and "budget 5000" in why
    with ResultsStore(path) as store:
        assert training_data(store, 5000).shortfall(2, "x") is None


# --------------------------------------------------------------------------- hh model / loo on a store


# REGRESSION values: hh model on the 13-instance paper-like store, from a run of our own code
# (features computed from the files, the paper's Table 3 averages as responses); no paper reference.
REGRESSION_HH_MODEL13 = (
    "lm(formula = ratio ~ mu_x + sd_x + skew_x + mu_y + sd_y + mu_s + sd_s + skew_s + nc)",
    "(Intercept)  0.697501   0.247312   2.820   0.0667 .  ",
    "Residual standard error: 0.02879 on 3 degrees of freedom",
)


def test_hh_model_from_store_is_the_fit_on_computed_features(capsys, store13):
    rc, out, err = run_cli(capsys, ["hh", "model", "--store", str(store13), "--convention", "paper"])
    assert rc == 0
    # the responses are the paper's ratios: the paper-like runs average to its Table 3
    results = _averages(store13)
    paper = paper_table3()
    for name, row in results.items():
        for alg in ("memso", "twompso"):
            assert sum(row[f"{alg}_runs"]) / 3 == pytest.approx(paper[name][f"{alg}_avg"], rel=1e-12)
    features, skipped = computed_features(results, convention="paper")
    assert not skipped and sorted(features) == sorted(BENCHMARKS[:13])
    for line in REGRESSION_HH_MODEL13:
        assert line in out
    assert "n = 13." in out  # and 9 variables + intercept leave the 3 residual df above
    assert "published settings" in err and "13 instances with both" in err


def test_hh_loo_from_store_uses_welch_on_the_runs(capsys, store13):
    rc, out, _ = run_cli(capsys, ["hh", "loo", "--store", str(store13), "--json"])
    assert rc == 0
    rows = json.loads(out)["rows"]
    assert [r["instance"] for r in rows] == list(BENCHMARKS[:13])
    results = _averages(store13)
    for r in rows:
        runs = results[r["instance"]]
        p = ttest_ind(runs["memso_runs"], runs["twompso_runs"], equal_var=False).pvalue
        assert r["significant"] == bool(p < 0.05)
    # the paper-like runs differ by 1% of the average: c50 (4% apart) is significant, c100 (0.3%) is not
    by_name = {r["instance"]: r for r in rows}
    assert by_name["c50"]["significant"] and not by_name["c100"]["significant"]


def test_hh_store_errors_are_one_line(capsys, tmp_path, store13):
    rc, _, err = run_cli(capsys, ["hh", "model", "--store", str(tmp_path / "none.sqlite")])
    line = one_line_error(rc, err)
    assert "no results store" in line and "--results paper" in line
    assert not (tmp_path / "none.sqlite").exists()
    small = fill(tmp_path / "small.sqlite", BENCHMARKS[:5])
    rc, _, err = run_cli(capsys, ["hh", "model", "--store", str(small)])
    line = one_line_error(rc, err)
    assert "for 5 instances" in line and "needs at least 12" in line
    rc, _, err = run_cli(capsys, ["hh", "loo", "--store", str(store13), "--budget", "5000"])
    line = one_line_error(rc, err)
    assert "at budget 5000 for 0 instances" in line and "needs at least 13" in line
    notastore = tmp_path / "text.sqlite"
    notastore.write_text("hello\n" * 40)
    rc, _, err = run_cli(capsys, ["hh", "loo", "--store", str(notastore)])
    assert "not a results store" in one_line_error(rc, err)


def test_hh_store_with_paper_features(capsys, store13):
    rc, out, _ = run_cli(capsys, ["hh", "loo", "--store", str(store13), "--features", "paper", "--json"])
    assert rc == 0
    assert len(json.loads(out)["rows"]) == 13


# --------------------------------------------------------------------------- hh solve


def _solve_json_keys(capsys, tmp_path) -> set[str]:
    out = tmp_path / "plain.json"
    rc, _, _ = run_cli(capsys, ["solve", "c50", "-a", "greedy", "--budget", "100", "-o", str(out)])
    assert rc == 0
    return set(json.loads(out.read_text()))


def test_hh_solve_falls_back_to_the_paper_model_on_an_empty_store(capsys, tmp_path):
    store, out = tmp_path / "none.sqlite", tmp_path / "hh.json"
    rc, stdout, err = run_cli(
        capsys,
        [
            "hh",
            "solve",
            "c50",
            "--store",
            str(store),
            "--budget",
            str(BUDGET),
            "-o",
            str(out),
            "--plot",
            str(tmp_path / "hh.png"),
        ],
    )
    assert rc == 0
    assert "no results store" in err and "the paper's Table 3 results and the 21 benchmarks' morning features" in err
    assert not store.exists()  # nothing trained, nothing created
    data = json.loads(out.read_text())
    assert set(data) == _solve_json_keys(capsys, tmp_path) | {"hyper_heuristic"}
    hh = data["hyper_heuristic"]
    assert set(hh) == {"chosen", "prediction", "model_source", "selected", "features"}
    assert hh["model_source"] == "paper"
    paper = fit_model({b: compute_features(b) for b in BENCHMARKS}, paper_results(), convention="morning")
    features = compute_features("c50")
    assert hh["prediction"] == pytest.approx(paper.predict(features))
    assert hh["selected"] == paper.selected
    assert hh["chosen"] == ("memso" if hh["prediction"] < 1 else "2mpso") == data["algorithm"]
    # the plan is the chosen algorithm's run at its published settings and the budget
    again = solve("c50", hh["chosen"], 1, budget=BUDGET)
    assert data["total_distance"] == pytest.approx(again.total_distance)
    assert data["config"]["budget"] == BUDGET
    assert f"chosen          {hh['chosen']} (seed 1)" in stdout
    assert (tmp_path / "hh.png").stat().st_size > 0


def test_hh_solve_train_stores_both_runs(capsys, tmp_path):
    store, out = tmp_path / "s.sqlite", tmp_path / "hh.json"
    argv = ["hh", "solve", "c50", "--store", str(store), "--budget", str(BUDGET), "--seed", "3", "--train"]
    rc, stdout, _ = run_cli(capsys, [*argv, "-o", str(out)])
    assert rc == 0
    data = json.loads(out.read_text())
    with ResultsStore(store, create=False) as db:
        runs = db.runs(schedules=True)
    assert len(runs) == 2
    assert {r.algorithm for r in runs} == {"memso", "2mpso"}
    assert {(r.instance, r.seed, r.budget) for r in runs} == {("c50", 3, BUDGET)}
    for r in runs:  # the experiment grid's configuration: the same cell as 'experiment run'
        assert r.config_hash == plan_grid(["c50"], [r.algorithm], 1, budget=BUDGET)[0].config_hash
        assert r.routes
    chosen = next(r for r in runs if r.algorithm == data["algorithm"])
    assert chosen.total_distance == pytest.approx(data["total_distance"])
    assert "2 new run(s) stored" in stdout
    rc, stdout, _ = run_cli(capsys, argv)  # same seed: the runs are already stored
    assert rc == 0 and "0 new run(s) stored" in stdout
    with ResultsStore(store, create=False) as db:
        assert len(db) == 2


def test_hh_solve_fits_on_the_store_and_learns_from_a_user_file(capsys, tmp_path):
    user = tmp_path / "mine.vrp"
    shutil.copy(shipped_path("c50"), user)
    store = fill(tmp_path / "s.sqlite", BENCHMARKS[1:MIN_FIT], budget=BUDGET)  # 11: one short
    rc, _, err = run_cli(capsys, ["hh", "solve", str(user), "--store", str(store), "--budget", str(BUDGET), "--train"])
    assert rc == 0
    assert "for 11 instances; a fit needs at least 12" in err
    key = instance_key(user)
    assert key == str(user.resolve())
    with ResultsStore(store, create=False) as db:
        assert {r.algorithm for r in db.runs(instance=key)} == {"memso", "2mpso"}
    # the next fit learns from the file's runs: twelve instances now, features read back from the path
    hh = HyperHeuristic(store, budget=BUDGET).fit()
    assert hh.model_source_ == "store" and key in hh.model_.instances
    assert computed_features([key])[0][key] == pytest.approx(compute_features("c50"))
    out = tmp_path / "hh.json"
    rc, _, err = run_cli(capsys, ["hh", "solve", "c75", "--store", str(store), "--budget", str(BUDGET), "-o", str(out)])
    assert rc == 0
    assert "12 instances with both" in err
    data = json.loads(out.read_text())["hyper_heuristic"]
    assert data["model_source"] == "store"
    assert data["prediction"] == pytest.approx(hh.model_.predict(compute_features("c75")))
    # --json prints the same document on stdout, the notes stay on stderr
    rc, stdout, err = run_cli(capsys, ["hh", "solve", "c75", "--store", str(store), "--budget", str(BUDGET), "--json"])
    printed = json.loads(stdout)
    assert rc == 0 and "12 instances with both" in err
    assert (
        printed["hyper_heuristic"] == data
        and printed["total_distance"] == json.loads(out.read_text())["total_distance"]
    )


def test_choose_without_fit_and_train_without_store():
    with pytest.raises(HyperdvrpError, match="not fitted"):
        HyperHeuristic().choose("c50")
    with pytest.raises(HyperdvrpError, match="needs a results store"):
        HyperHeuristic().fit().solve("c50", train=True)


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["hh", "solve", "nosuch"], "nosuch"),
        (["hh", "solve", "c50", "--budget", "-5"], "budget"),
        (["hh", "solve", "c50", "--output", "."], "is a directory"),
    ],
)
def test_hh_solve_user_errors_are_one_line(capsys, tmp_path, argv, needle):
    rc, _, err = run_cli(capsys, [*argv, "--store", str(tmp_path / "s.sqlite")])
    assert needle in one_line_error(rc, err)


def test_hh_solve_train_refuses_a_foreign_store_before_running(capsys, tmp_path):
    foreign = tmp_path / "notes.sqlite"
    foreign.write_text("not a database\n" * 20)
    rc, _, err = run_cli(capsys, ["hh", "solve", "c50", "--store", str(foreign), "--train", "--budget", str(BUDGET)])
    assert "not a results store" in one_line_error(rc, err)
    assert foreign.read_text() == "not a database\n" * 20


def test_the_morning_choice_does_not_read_later_requests():
    """c100 with every request after 0.25 T moved and resized: the morning's prediction is the same.

    In the paper's convention the whole day's frame moves with them, so its
    features change (the issue's c100 prediction flipped from 0.981 to 1.037).
    """
    day = load_instance("c100")
    other = twin(day, 0.25 * day.day_length)
    hh = HyperHeuristic().fit()
    assert hh.choose(other).prediction == hh.choose(day).prediction
    assert compute_features(other, convention="paper") != compute_features(day, convention="paper")


def test_choose_day_equals_the_morning_choice_of_the_same_requests():
    day = load_instance("tai75a")
    known = known_at_start(day, 0.5)
    hh = HyperHeuristic().fit()
    by_day = hh.choose_day(tuple(day.coords[0]), day.capacity, day.coords[known], day.demand[known])
    assert by_day.prediction == pytest.approx(hh.choose(day).prediction)


def test_a_model_is_applied_only_in_its_convention():
    hh = HyperHeuristic(convention="paper").fit()
    day = load_instance("c50")
    known = known_at_start(day, 0.5)
    with pytest.raises(HyperdvrpError, match="fitted on features in the paper convention"):
        hh.choose_day(tuple(day.coords[0]), day.capacity, day.coords[known], day.demand[known])
    assert hh.model_.convention == "paper"
    assert hh.choose("c50").prediction == pytest.approx(
        fit_model(paper_features(), paper_results()).predict(compute_features("c50", convention="paper"))
    )
