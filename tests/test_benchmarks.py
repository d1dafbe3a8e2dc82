"""The logic of the scale benchmarks that can be wrong without any timing: fits, tables, resuming."""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from hyperdvrp.core import generate_day, load_instance

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import _days  # noqa: E402
import _docs  # noqa: E402
import arm_screen  # noqa: E402
import arms_by_dynamism as by_dynamism  # noqa: E402
import bound  # noqa: E402
import portfolio_learning_curve as lc  # noqa: E402
import portfolio_limits as limits  # noqa: E402
import portfolio_more_sources as more  # noqa: E402
import portfolio_whatif as whatif  # noqa: E402
import scale  # noqa: E402
import speed  # noqa: E402


def test_the_exponent_fit_recovers_a_power_law_and_needs_two_sizes():
    ns = [100, 250, 500, 1000, 2000]
    assert speed.fit_exponent(ns, [3.0 * n**1.5 for n in ns]) == pytest.approx(1.5)
    # least squares, not the end points: a bump in the middle moves the slope only a little
    bumped = [3.0 * n**1.2 * (1.5 if n == 500 else 1.0) for n in ns]
    assert 1.2 < speed.fit_exponent(ns, bumped) < 1.3
    assert speed.fit_exponent([100, 100], [1.0, 2.0]) is None
    assert speed.fit_exponent([100], [1.0]) is None


def test_markdown_table_aligns_columns_and_refuses_ragged_rows():
    text = _docs.markdown_table(["a", "b"], [["x", 1]])
    assert text == "| a | b |\n| :--- | ---: |\n| x | 1 |\n"
    with pytest.raises(ValueError):
        _docs.markdown_table(["a", "b"], [["x"]])


def test_a_section_is_replaced_in_place_and_the_prose_kept(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("# Title\n\nprose before\n")
    _docs.replace_section(page, "t", "one")
    assert page.read_text() == "# Title\n\nprose before\n\n<!-- begin t -->\none\n<!-- end t -->\n"
    page.write_text(page.read_text() + "\nprose after\n")
    _docs.replace_section(page, "t", "two\n")
    assert page.read_text() == "# Title\n\nprose before\n\n<!-- begin t -->\ntwo\n<!-- end t -->\n\nprose after\n"
    page.write_text("<!-- begin t -->\nno end\n")
    with pytest.raises(SystemExit, match="only one of its two markers"):
        _docs.replace_section(page, "t", "three")


def test_the_digest_names_the_data_not_the_file():
    c50 = load_instance("c50")
    assert bound.digest(replace(c50, name="other")) == bound.digest(c50)
    demand = np.array(c50.demand)
    demand[3] += 1
    assert bound.digest(replace(c50, demand=demand)) != bound.digest(c50)
    assert bound.digest(load_instance("c75")) != bound.digest(c50)


def test_a_stored_bound_replaces_the_same_day_time_and_seed_only(tmp_path):
    path = tmp_path / "bounds.csv"
    row = dict.fromkeys(bound.FIELDS, "")
    bound.store_bound(path, {**row, "instance": "d", "digest": "x", "seconds": "60", "seed": 1, "distance": "10"})
    bound.store_bound(path, {**row, "instance": "d", "digest": "x", "seconds": "60", "seed": 1, "distance": "9"})
    bound.store_bound(path, {**row, "instance": "d", "digest": "x", "seconds": "60", "seed": 2, "distance": "11"})
    assert len(bound.read_bounds(path)) == 2
    assert bound.best_bound(path, "x") == 9.0
    assert bound.best_bound(path, "y") is None


def test_a_stored_run_is_found_again_by_day_algorithm_budget_and_seed(tmp_path):
    path = tmp_path / "runs.csv"
    row = dict.fromkeys(scale.FIELDS, "")
    scale.append_run(path, {**row, "digest": "x", "algorithm": "2mpso", "budget": 100, "seed": 1, "distance": "5"})
    scale.append_run(path, {**row, "digest": "x", "algorithm": "memso", "budget": 100, "seed": 1, "distance": "6"})
    runs = scale.read_runs(path)
    assert scale.find_run(runs, "x", "memso", 100, 1)["distance"] == "6"
    assert scale.find_run(runs, "x", "2mpso", 1000, 1) is None
    assert scale.find_run(runs, "y", "2mpso", 100, 1) is None


def test_a_run_at_another_cutoff_is_another_run_and_old_rows_are_at_the_published_one(tmp_path):
    path = tmp_path / "runs.csv"
    old = [f for f in scale.FIELDS if f != "cutoff"]  # a CSV written before the column existed
    values = {"digest": "x", "algorithm": "2mpso", "budget": "100", "seed": "1", "distance": "7"}
    path.write_text(",".join(old) + "\n" + ",".join(values.get(f, "") for f in old) + "\n")
    assert scale.find_run(scale.read_runs(path), "x", "2mpso", 100, 1)["distance"] == "7"
    assert scale.find_run(scale.read_runs(path), "x", "2mpso", 100, 1, cutoff=0.0) is None
    fresh = tmp_path / "fresh.csv"
    row = dict.fromkeys(scale.FIELDS, "")
    scale.append_run(fresh, {**row, "digest": "x", "algorithm": "2mpso", "budget": 100, "seed": 1, "distance": "5"})
    scale.append_run(
        fresh, {**row, "digest": "x", "algorithm": "2mpso", "budget": 100, "seed": 1, "distance": "4", "cutoff": "0"}
    )
    runs = scale.read_runs(fresh)
    assert scale.find_run(runs, "x", "2mpso", 100, 1)["distance"] == "5"
    assert scale.find_run(runs, "x", "2mpso", 100, 1, cutoff=0.0)["distance"] == "4"
    assert scale.find_run(runs, "x", "2mpso", 100, 1, cutoff=0.5) is None


def test_a_run_of_another_arm_is_another_run_and_the_published_arms_keep_their_old_rows(tmp_path):
    from hyperdvrp.experiments import parse_arm

    city = parse_arm("2mpso-city=2mpso:anticipation=1,slices=25")
    assert scale.spec(scale.DEFAULT_ARMS[0]) == "" and scale.spec(parse_arm("2mpso=2mpso")) == ""
    assert scale.spec(city) == "2mpso (slices=25, anticipation=1.0)"
    assert scale.spec(parse_arm("2mpso=2mpso:slices=25")) != ""  # the published name with other settings
    path = tmp_path / "runs.csv"
    row = dict.fromkeys(scale.FIELDS, "")
    scale.append_run(path, {**row, "digest": "x", "algorithm": "2mpso", "budget": 100, "seed": 1, "distance": "5"})
    scale.append_run(
        path,
        {**row, "digest": "x", "algorithm": "2mpso-city", "budget": 100, "seed": 1, "distance": "4",
         "arm": scale.spec(city)},
    )  # fmt: skip
    runs = scale.read_runs(path)
    assert scale.find_run(runs, "x", "2mpso", 100, 1)["distance"] == "5"
    assert scale.find_run(runs, "x", "2mpso-city", 100, 1, arm=scale.spec(city))["distance"] == "4"
    assert scale.find_run(runs, "x", "2mpso-city", 100, 1) is None  # same name, other settings: not that run
    text = scale.render([("d1", 100.0)], {("d1", "2mpso-city"): _run(104)}, ("2mpso-city", "memso"))
    assert "| d1 | 100.00 | 2mpso-city | 104.00 | +4.0% | 1.0 | 0.5 | 100 | 0 |" in text.splitlines()


def _run(distance: float, wall: float = 1.0, evaluations: int = 100, rejected: int = 0) -> dict[str, str]:
    return {
        "distance": str(distance),
        "wall_s": str(wall),
        "cpu_s": str(wall / 2),
        "evaluations": str(evaluations),
        "rejected": str(rejected),
    }


def test_the_quality_table_gives_percentages_above_the_bound_and_means_over_the_days_run():
    days = [("d1", 100.0), ("d2", 200.0)]
    runs = {
        ("d1", "2mpso"): _run(110, rejected=1),
        ("d2", "2mpso"): _run(220, rejected=2),
        ("d1", "memso"): _run(105),
        ("d1", "hgs"): _run(130),
        ("d2", "hgs"): _run(200),
    }
    text = scale.render(days, runs)
    lines = text.splitlines()
    assert "| d1 | 100.00 | 2MPSO | 110.00 | +10.0% | 1.0 | 0.5 | 100 | 1 |" in lines
    assert "| d2 | 200.00 | MEMSO | — | — | — | — | — | — |" in lines
    assert "| 2MPSO | 2 | 165.00 | +10.0% | 1.0 | 0.5 | 100 | 3 |" in lines
    # MEMSO ran one day: its mean is over that day only, and says so
    assert "| MEMSO | 1 | 105.00 | +5.0% | 1.0 | 0.5 | 100 | 0 |" in lines
    # the mean percentage is the mean of the days' percentages (30% and 0%), not of the distances
    assert "| HGS | 2 | 165.00 | +15.0% | 1.0 | 0.5 | 100 | 0 |" in lines


def test_a_generated_day_is_named_by_its_recipe_and_other_names_are_instances():
    day = _days.load_day(_days.day_name("mixed", 30, 2))
    assert day.name == "mixed-n30-s2"
    assert bound.digest(day) == bound.digest(generate_day(30, layout="mixed", seed=2))
    assert bound.digest(day) != bound.digest(generate_day(30, layout="mixed", seed=3))
    assert _days.load_day("c50").n_requests == 50


def test_the_bounds_section_puts_benchmarks_in_the_papers_order_next_to_their_best_known():
    row = dict.fromkeys(bound.FIELDS, "1")
    rows = [
        {**row, "instance": "tai75a", "static_bks": "100", "above_bks_percent": "0.5"},
        {**row, "instance": "c50", "static_bks": "100", "above_bks_percent": "-0.001"},
        {**row, "instance": "uniform-n1000-s1", "static_bks": "", "above_bks_percent": ""},
    ]
    lines = bound.bounds_section(rows).splitlines()
    assert lines[2].startswith("| c50 |") and lines[2].endswith("| -0.00% |")
    assert lines[3].startswith("| tai75a |") and lines[3].endswith("| +0.50% |")
    assert lines[-1] == "| uniform-n1000-s1 | 1 | 1 | 1 | 1 |"


def test_the_benchmark_runs_are_set_against_their_smallest_bound_and_averaged_over_the_benchmarks():
    row = dict.fromkeys(bound.FIELDS, "")
    bounds = [
        {**row, "instance": "c75", "n": "75", "distance": "1000"},
        {**row, "instance": "c50", "n": "50", "distance": "600"},
        {**row, "instance": "c50", "n": "50", "distance": "500"},
        {**row, "instance": "uniform-n1000-s1", "n": "1000", "distance": "7"},  # no runs: left out
    ]
    runs = {
        ("c50", "2mpso"): [550.0, 600.0],
        ("c50", "memso"): [500.0],
        ("c75", "2mpso"): [1000.0],
        ("c75", "memso"): [1200.0, 1300.0],
    }
    lines = bound.benchmark_gaps_section(bounds, runs).splitlines()
    paper = bound.paper_table3()
    c50_paper = 100 * (paper["c50"]["twompso_avg"] / 500 - 1)
    assert lines[2] == f"| c50 | 50 | 500.00 | {c50_paper:+.1f}% | +15.0% | +10.0% | " + (
        f"{100 * (paper['c50']['memso_avg'] / 500 - 1):+.1f}% | +0.0% |"
    )
    c75 = lines[3].split(" | ")
    assert c75[:3] == ["| c75", "75", "1000.00"] and c75[4:6] == ["+0.0%", "+0.0%"] and c75[7] == "+25.0% |"
    assert lines[4].startswith("| mean of 2 |  |  |")
    assert lines[4].split(" | ")[4] == "**+7.5%**"  # 2MPSO ours mean: (15 + 0) / 2
    assert lines[4].split(" | ")[7].rstrip(" |") == "**+12.5%**"  # MEMSO ours mean: (0 + 25) / 2
    assert "1 or 2 runs per benchmark" in lines[-1]


def test_a_shrunk_fold_never_trains_on_the_held_out_source():
    groups = np.array(["a"] * 13 + ["b"] * 12 + ["c"] * 4 + ["d"] * 1)
    rng = np.random.default_rng(0)
    rows = lc._training_rows(groups, "a", 0.5, "days", rng)
    kept = {str(s): int(np.sum(groups[rows] == s)) for s in set(groups[rows])}
    assert kept == {"b": 6, "c": 2, "d": 1}  # every other source, half its days, at least one
    assert len(set(rows)) == len(rows) and list(rows) == sorted(rows)
    rows = lc._training_rows(groups, "a", 0.34, "sources", rng)
    assert {str(s) for s in groups[rows]} < {"b", "c", "d"} and len(set(groups[rows])) == 1
    assert all(np.sum(groups[rows] == s) == np.sum(groups == s) for s in set(groups[rows]))  # whole sources
    assert list(lc._training_rows(groups, "a", 1.0, "days", rng)) == list(range(13, 30))


def test_the_whole_training_side_gives_the_reports_held_out_choices():
    from hyperdvrp.experiments._portfolio_report import CANDIDATES, Training
    from hyperdvrp.selection import ForestSelector, grouped_choices

    rng = np.random.default_rng(3)
    days = [f"d{i}" for i in range(20)]
    features = {d: dict(zip(CANDIDATES, rng.normal(size=len(CANDIDATES)), strict=True)) for d in days}
    means = {d: {"x": 100.0, "y": 100.0 + 10 * features[d]["nc"] + rng.normal(), "z": 103.0} for d in days}
    groups = {d: "abcd"[i % 4] for i, d in enumerate(days)}
    t = Training([], features, means, groups)
    names = ["x", "y", "z"]
    report = grouped_choices(features, means, groups, names, "x", CANDIDATES, [ForestSelector(n_estimators=300)])
    shrunk, size = lc.choices(t, names, "forest", 1.0, "days", rng, draw=0)
    assert shrunk == report["random forest"]
    assert size == 15
    assert set(shrunk.values()) > {"x"}  # the choice follows the feature, not one arm everywhere


def test_more_sources_fits_on_the_allowed_days_of_the_other_sources_only():
    from hyperdvrp.experiments._portfolio_report import CANDIDATES, Training
    from hyperdvrp.selection import ForestSelector, grouped_choices

    rng = np.random.default_rng(4)
    days = [f"d{i}" for i in range(24)]
    features = {d: dict(zip(CANDIDATES, rng.normal(size=len(CANDIDATES)), strict=True)) for d in days}
    # on the first 12 days y is always worse than x; on the others always better
    means = {d: {"x": 100.0, "y": 110.0 if i < 12 else 90.0} for i, d in enumerate(days)}
    groups = {d: "abcd"[i % 4] for i, d in enumerate(days)}
    t = Training([], features, means, groups)
    names = ["x", "y"]
    every = more.held_out(t, names, "forest", set(days), draw=0)
    report = grouped_choices(features, means, groups, names, "x", CANDIDATES, [ForestSelector(n_estimators=300)])
    assert every == report["random forest"] and set(every.values()) == {"x", "y"}
    # fitted on the first 12 days alone, no fold has seen y win: x everywhere, the later days too
    assert set(more.held_out(t, names, "forest", set(days[:12]), draw=0).values()) == {"x"}


def test_arms_by_dynamism_sets_each_arm_against_the_reference_per_column():
    from hyperdvrp.experiments._corpus import parse_day
    from hyperdvrp.experiments._portfolio import DayScores

    def day(key, x, y):
        return DayScores(parse_day(key), {"x": (x, x + 2.0), "y": (y,)}, {"x": 1.0, "y": 1.0})

    days = [
        day("day:gen:uniform:n=20:seed=1:dynamism=0.9:capacity=20", 99.0, 110.0),  # x's mean 100
        day("day:gen:uniform:n=20:seed=2:dynamism=0.3:capacity=20", 299.0, 270.0),  # x's mean 300
        day("day:gen:uniform:n=30:seed=3:dynamism=0.3:capacity=20", 99.0, 100.0),
    ]
    cols = by_dynamism.columns(days)
    assert list(cols) == ["dynamism < 0.35", "dynamism >= 0.75", "20 requests", "30 requests", "all"]
    assert [len(v) for v in cols.values()] == [2, 1, 2, 1, 3]
    assert by_dynamism.cell(cols["dynamism < 0.35"], "y", "x") == "-7.50 (1 of 2)"  # 370 against 400
    assert by_dynamism.cell(cols["all"], "y", "x") == "-4.00 (1 of 3)"  # 480 against 500; a tie is not below
    assert by_dynamism.cell(cols["all"], "x", "x") == "+0.00 (0 of 3)"


def _limits_training(n_days: int = 24, sources: str = "abcd"):
    from hyperdvrp.experiments._corpus import parse_day
    from hyperdvrp.experiments._portfolio import DayScores
    from hyperdvrp.experiments._portfolio_report import CANDIDATES, Training

    rng = np.random.default_rng(5)
    keys = [f"day:gen:uniform:n=20:seed={i}:dynamism=0.5:capacity=20" for i in range(n_days)]
    features = {k: dict(zip(CANDIDATES, rng.normal(size=len(CANDIDATES)), strict=True)) for k in keys}
    # y beats x where nc > 0, by 10 on the mean of the three runs; the first run alone says the opposite
    scores = []
    for k in keys:
        y = 90.0 if features[k]["nc"] > 0 else 110.0
        runs = (200.0 - y, 2 * y - 100.0, 2 * y - 100.0)
        scores.append(DayScores(parse_day(k), {"x": (100.0, 100.0, 100.0), "y": runs}, {}))
    for d in scores:  # the three runs of y have the mean y
        assert abs(np.mean(d.scores["y"]) - (90.0 if features[d.day.key]["nc"] > 0 else 110.0)) < 1e-9
    means = {d.day.key: {a: float(np.mean(s)) for a, s in d.scores.items()} for d in scores}
    groups = {k: sources[i % len(sources)] for i, k in enumerate(keys)}
    return Training(scores, features, means, groups)


def test_limits_labels_are_the_mean_of_the_first_runs_only():
    t = _limits_training()
    k = t.scores[0].day.key
    y = t.scores[0].scores["y"]
    assert limits.labels(t, 1)[k] == {"x": 100.0, "y": y[0]}
    assert limits.labels(t, 2)[k]["y"] == pytest.approx((y[0] + y[1]) / 2)
    three = limits.labels(t, 3)
    assert three.keys() == t.means.keys() and all(three[k] == pytest.approx(t.means[k]) for k in three)


def test_limits_deals_every_day_into_as_many_folds_as_sources_and_a_draw_is_a_deal():
    t = _limits_training()
    folds = limits.day_folds(t, 0)
    assert set(folds) == set(t.groups) and len(set(folds.values())) == 4
    assert sorted(list(folds.values()).count(f) for f in set(folds.values())) == [6, 6, 6, 6]
    assert folds == limits.day_folds(t, 0) and folds != limits.day_folds(t, 1)
    assert folds != t.groups and any(  # a fold mixes sources: a held-out day's source is trained on
        len({t.groups[k] for k, f in folds.items() if f == fold}) > 1 for fold in set(folds.values())
    )


def test_limits_on_the_reports_folds_and_all_runs_is_the_reports_choice_and_one_run_misleads_it():
    from hyperdvrp.experiments._portfolio_report import CANDIDATES
    from hyperdvrp.selection import ForestSelector, grouped_choices

    t = _limits_training()
    names = ["x", "y"]
    report = grouped_choices(t.features, t.means, t.groups, names, "x", CANDIDATES, [ForestSelector()])
    every = limits.held_out(t, names, "forest", limits.labels(t, 3), t.groups, draw=0)
    assert every == report["random forest"]
    right = sum(every[k] == min(names, key=t.means[k].get) for k in every)
    assert right >= 20  # the mean of three runs teaches the rule
    first = limits.held_out(t, names, "forest", limits.labels(t, 1), t.groups, draw=0)
    assert sum(first[k] == min(names, key=t.means[k].get) for k in first) <= 4  # the first run teaches its opposite


def test_limits_rows_extrapolate_the_labels_runs_and_deal_days_last():
    from hyperdvrp.experiments._arms import parse_arm
    from hyperdvrp.experiments._portfolio_report import PortfolioReport

    t = _limits_training()
    arms = (parse_arm("x=greedy"), parse_arm("y=greedy"))
    report = PortfolioReport(arms, "x", t.scores, t.features, {}, None, "store")
    table = limits.rows(report, t, "forest", repeats=1)
    assert [r[0] for r in table] == [
        "infinitely many runs (G + c / j through j = 2, 3)",
        "mean of 3 runs",
        "mean of 2 runs",
        "mean of 1 run",
        "mean of 3 runs",
    ]
    assert [r[1].startswith("of days") for r in table] == [False, False, False, False, True]
    v2, v3 = float(table[2][2]), float(table[1][2])
    assert float(table[0][2]) == pytest.approx(3 * v3 - 2 * v2, abs=0.03)
    assert float(table[1][2]) < -1.0 and float(table[3][2]) > 1.0  # three runs teach the rule; the first its opposite


def test_whatif_makes_one_arm_better_on_the_given_days_only():
    t = _limits_training()
    keys = [d.day.key for d in t.scores]
    better = whatif.improved(t, "y", 0.5, set(keys[:2]))
    assert better.scores[0].scores["y"] == tuple(0.5 * v for v in t.scores[0].scores["y"])
    assert better.scores[0].scores["x"] == t.scores[0].scores["x"]
    assert better.scores[2] is t.scores[2]  # a day not named is the stored one
    assert better.means[keys[1]]["y"] == pytest.approx(0.5 * t.means[keys[1]]["y"])
    assert better.means[keys[5]] == t.means[keys[5]] and better.features is t.features
    assert t.means[keys[0]]["y"] != better.means[keys[0]]["y"]  # the stored training is left as it was


def test_whatif_rows_score_the_changed_days_against_their_own_single_best_and_oracle():
    from hyperdvrp.experiments._arms import parse_arm
    from hyperdvrp.experiments._portfolio_report import PortfolioReport

    t = _limits_training()
    arms = (parse_arm("x=greedy"), parse_arm("y=greedy"))
    report = PortfolioReport(arms, "x", t.scores, t.features, {}, None, "store")
    stored = whatif.row(report, t, ["forest"], repeats=1)
    sums = {a: sum(m[a] for m in t.means.values()) for a in ("x", "y")}
    oracle = sum(min(m.values()) for m in t.means.values())
    assert stored[0] == f"x, oracle {100 * (oracle / sums['x'] - 1):+.2f}" and sums["x"] < sums["y"]
    assert float(stored[1]) < 0.5 * (100 * (oracle / sums["x"] - 1)) and float(stored[2]) > 50  # it learns the rule
    # y 20% better where it lost (110 -> 88): it wins every day, so there is nothing left to choose
    losing = {k for k, m in t.means.items() if m["y"] > m["x"]}
    row = whatif.row(report, whatif.improved(t, "y", 0.8, losing), ["forest"], repeats=1)
    assert row[0] == "y, oracle +0.00" and float(row[1]) == pytest.approx(0.0)
    assert report.days is t.scores and report.choices == {}  # the report a row is made from is not changed


def test_a_screen_compares_the_candidates_runs_with_the_arms_day_by_day(monkeypatch):
    from hyperdvrp.experiments._arms import parse_arm
    from hyperdvrp.experiments._corpus import parse_day
    from hyperdvrp.experiments._portfolio import DayScores

    def day(seed, a, c):
        key = f"day:gen:uniform:n=20:seed={seed}:dynamism=0.5:capacity=20"
        return DayScores(parse_day(key), {"a": a, "c": c}, {"a": 1.0, "c": 1.0})

    days = [day(1, (100.0,), (90.0,)), day(2, (300.0,), (330.0,)), day(3, (50.0, 60.0), ())]
    monkeypatch.setattr(arm_screen, "portfolio_scores", lambda *args, **kwargs: days)
    row = arm_screen.screen("store", [], parse_arm("a=greedy"), parse_arm("c=greedy"), None, runs=1)
    # day 3 lacks a run of c: two days, the sum 420 against 400, the ratios -10% and +10%
    assert row == ["c: greedy (published settings)", "2", "+5.00", "+0.00 (10.00)", "1 of 2"]
    assert arm_screen.screen("store", [], parse_arm("a=greedy"), parse_arm("c=greedy"), None, runs=2) is None
