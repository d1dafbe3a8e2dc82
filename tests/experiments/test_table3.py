"""``experiment table3`` and the Conclusions' improvements (:mod:`hyperdvrp.experiments._table3`)."""

from __future__ import annotations

import json
import math

import pytest
from scipy.stats import ttest_ind

from helpers import fill, one_line_error, paper_like_runs, run_cli
from hyperdvrp.core import BENCHMARKS, paper_table3
from hyperdvrp.experiments import (
    FILES,
    PAPER_CONCLUSIONS,
    ResultsStore,
    build,
    improvement,
    improvements,
)

BUDGET = 2000


def _md_rows(text: str) -> dict[str, list[str]]:
    """A Markdown table's data rows by their first cell."""
    rows = [line.strip("|").split("|") for line in text.splitlines() if line.startswith("| ")]
    return {cells[0].strip(): [c.strip() for c in cells] for cells in rows[1:]}


# --------------------------------------------------------------------------- the Conclusions


def test_improvement_is_relative_to_the_better_value():
    assert improvement([110.0, 100.0], [100.0, 100.0]) == pytest.approx(5.0)
    with pytest.raises(ValueError):
        improvement([1.0], [])


def test_the_convention_reproduces_section_4s_2_22_percent():
    t = paper_table3().values()
    # "2MPSO outperforms MEMSO by 2.22% on average": relative to 2MPSO, the better one
    assert round(improvement([r["memso_avg"] for r in t], [r["twompso_avg"] for r in t]), 2) == 2.22


def test_conclusions_from_the_papers_table3():
    got = improvements(paper_table3().values()).as_dict()
    assert got == pytest.approx(
        {
            "vs_twompso_avg": 0.680,
            "vs_twompso_avg_all_right": 1.505,
            "vs_memso_avg": 2.873,
            "vs_twompso_best": 0.193,
            "vs_memso_best": 2.969,
        },
        abs=5e-4,
    )
    # the three on averages are the paper's text, which truncates to one decimal ...
    for key in ("vs_twompso_avg", "vs_twompso_avg_all_right", "vs_memso_avg"):
        assert math.floor(got[key] * 10) / 10 == PAPER_CONCLUSIONS[key]
    # ... the two on bests are within 0.2 points of it (no formula reproduces them exactly)
    for key in ("vs_twompso_best", "vs_memso_best"):
        assert abs(got[key] - PAPER_CONCLUSIONS[key]) < 0.2


def test_improvements_when_every_choice_is_right():
    rows = [
        {"twompso_min": 90, "twompso_avg": 100, "memso_min": 95, "memso_avg": 110, "chosen": "2MPSO"},
        {"twompso_min": 200, "twompso_avg": 220, "memso_min": 180, "memso_avg": 200, "chosen": "MEMSO"},
    ]
    got = improvements(rows)
    assert got.vs_twompso_avg == got.vs_twompso_avg_all_right == pytest.approx(100 * (0 + 0.1) / 2)
    assert got.vs_memso_avg == pytest.approx(100 * (0.1 + 0) / 2)
    assert got.vs_twompso_best == pytest.approx(100 * (0 + 20 / 180) / 2)
    assert got.vs_memso_best == pytest.approx(100 * (5 / 90 + 0) / 2)


# --------------------------------------------------------------------------- table3 from a store


@pytest.fixture(scope="module")
def store21(tmp_path_factory):
    return fill(tmp_path_factory.mktemp("store") / "s.sqlite", BENCHMARKS)


def test_table3_no_run_writes_every_file(capsys, tmp_path, store21):
    out = tmp_path / "docs"
    rc, stdout, _ = run_cli(capsys, ["experiment", "table3", "--store", str(store21), "--no-run", "--out", str(out)])
    assert rc == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES)
    assert all((out / name).stat().st_size > 0 for name in FILES)
    t3 = _md_rows((out / "table3.md").read_text())
    assert list(t3) == list(BENCHMARKS)  # 21 rows in the paper's order
    c50 = t3["c50"]
    # runs, 2MPSO min (ours, paper), 2MPSO avg (ours, paper): the synthetic means are the paper's
    assert c50[1:6] == ["3/3", f"{min(paper_like_runs('c50', '2mpso')):.2f}", "583.09", "618.59", "618.59"]
    p = ttest_ind(paper_like_runs("c50", "memso"), paper_like_runs("c50", "2mpso"), equal_var=False).pvalue
    assert c50[10] == format(p, ".3g")
    # the choices are hh loo's on the same store, with the paper's features
    rc, loo_json, _ = run_cli(capsys, ["hh", "loo", "--store", str(store21), "--json", "--convention", "paper"])
    loo = json.loads(loo_json)
    assert [t3[r["instance"]][15] for r in loo["rows"]] == [r["chosen"] for r in loo["rows"]]
    summary = (out / "hyperheuristic.md").read_text()
    right = sum(r["correct"] for r in loo["rows"])
    assert f"| accuracy | {loo['accuracy']:.0%} ({right} of 21) | 67% (14 of 21) |" in summary
    assert "| averages vs MEMSO |" in summary and "| 2.873 | 2.8 |" in summary
    # and the same leave-one-out with the morning's features, as hh loo computes them by default
    rc, morning_json, _ = run_cli(capsys, ["hh", "loo", "--store", str(store21), "--json"])
    morning = json.loads(morning_json)
    m_right = sum(r["correct"] for r in morning["rows"])
    assert (
        f"| morning: min-max over the depot and the requests known at t = 0 (what a dispatcher knows) | "
        f"{morning['accuracy']:.0%} ({m_right} of 21) |" in summary
    )
    assert f"leave-one-out accuracy {loo['accuracy']:.0%} ({right} of 21)" in stdout
    # the full model, as hh model prints it, and Listing 1's variables in every fold of the paper's tables
    rc, model_text, _ = run_cli(capsys, ["hh", "model", "--store", str(store21), "--convention", "paper"])
    assert rc == 0 and model_text.strip() in summary
    assert "selects sd_x, mu_y, sd_y, skew_y, mu_s, sd_s, skew_s" in summary
    assert "| sd_x |" in summary and "| 21 of 21 | yes |" in summary
    t2 = _md_rows((out / "table2.md").read_text())
    assert t2["c50"][1:3] == ["0.53", "0.53"]  # mu_x, ours and the paper's
    tex = (out / "hyperheuristic.tex").read_text()
    assert tex.count(r"\begin{tabular}") == 2 and "accuracy on significant cases" in tex and "82\\% (14 of 17)" in tex
    for name in ("table2.tex", "table3.tex"):
        text = (out / name).read_text()
        assert text.startswith("% Table") and r"\begin{tabular}" in text and r"c100b" in text


def test_build_on_paper_like_runs_gives_the_papers_averages_and_gains(store21):
    """The synthetic runs are 0.99, 1 and 1.01 times the paper's averages, so each row's average
    is the paper's, its best 0.99 of it, and the gains follow from the paper's Table 3 by hand."""
    t3 = build(store21)
    assert t3.loo is not None and len(t3.rows) == 21
    paper = paper_table3()
    for r in t3.rows:
        for alg in ("memso", "twompso"):
            assert r[f"{alg}_avg"] == pytest.approx(paper[r["instance"]][f"{alg}_avg"], rel=1e-12)
            assert r[f"{alg}_min"] == pytest.approx(0.99 * paper[r["instance"]][f"{alg}_avg"], rel=1e-12)
    # every choice right does not depend on the model: 1.505% from the paper's Table 3 (its text: 1.5%)
    assert t3.improvements.vs_twompso_avg_all_right == pytest.approx(1.505, abs=5e-4)
    chosen = [paper[r["instance"]]["memso_avg" if r["chosen"] == "MEMSO" else "twompso_avg"] for r in t3.rows]
    by_hand = {
        alg: 100 * sum((paper[r["instance"]][f"{alg}_avg"] - c) / c for r, c in zip(t3.rows, chosen)) / 21
        for alg in ("memso", "twompso")
    }
    assert t3.improvements.vs_memso_avg == pytest.approx(by_hand["memso"])
    assert t3.improvements.vs_twompso_avg == pytest.approx(by_hand["twompso"])
    # the bests are all 0.99 times the averages: the same relative gains
    assert t3.improvements.vs_memso_best == pytest.approx(by_hand["memso"])
    assert t3.improvements.vs_twompso_best == pytest.approx(by_hand["twompso"])


def test_table3_tiny_grid_runs_and_says_leave_one_out_needs_13(capsys, tmp_path):
    store, out = tmp_path / "s.sqlite", tmp_path / "docs"
    argv = [
        "experiment",
        "table3",
        "--store",
        str(store),
        "--instances",
        "c50,c75",
        "--runs",
        "memso=2,2mpso=2",
        "--budget",
        str(BUDGET),
        "--workers",
        "1",
        "--no-progress",
        "--out",
        str(out),
    ]
    rc, stdout, err = run_cli(capsys, argv)
    assert rc == 0
    assert "8 runs stored, 0 already in the store" in stdout
    assert "leave-one-out needs at least 13 instances" in err and "2 here" in err
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES[:6])  # no figures without leave-one-out
    with ResultsStore(store, create=False) as db:
        totals = db.totals(budget=BUDGET)
    assert {k: len(v) for k, v in totals.items()} == {
        ("c50", "2mpso"): 2,
        ("c50", "memso"): 2,
        ("c75", "2mpso"): 2,
        ("c75", "memso"): 2,
    }
    t3 = _md_rows((out / "table3.md").read_text())
    assert t3["c50"][4] == f"{sum(totals['c50', '2mpso']) / 2:.2f}"
    assert t3["c50"][15] == "-"  # no choice
    summary = (out / "hyperheuristic.md").read_text()
    assert "| accuracy | n/a | 67% (14 of 21) |" in summary and "## The model" not in summary  # 2 < 12 instances
    rc, stdout, _ = run_cli(capsys, argv)  # everything is stored: nothing runs again
    assert rc == 0 and "0 runs stored, 8 already in the store" in stdout


@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--instances", "c50,nosuch"], "nosuch"),
        (["--no-run", "--store", "MISSING"], "no results store"),
        (["--no-run", "--store", "EMPTY"], "for 0 instances"),
        (["--out", "FILE"], "not a directory"),
        (["--no-run", "--store", "FILE"], "not a results store"),
    ],
)
def test_table3_user_errors_are_one_line(capsys, tmp_path, extra, needle):
    (tmp_path / "file.txt").write_text("x" * 200)
    with ResultsStore(tmp_path / "empty.sqlite"):
        pass
    paths = {"MISSING": tmp_path / "none.sqlite", "EMPTY": tmp_path / "empty.sqlite", "FILE": tmp_path / "file.txt"}
    extra = [str(paths.get(a, a)) for a in extra]
    rc, _, err = run_cli(capsys, ["experiment", "table3", "--out", str(tmp_path / "docs"), *extra])
    assert needle in one_line_error(rc, err)
    assert not (tmp_path / "none.sqlite").exists() and not (tmp_path / "docs").exists()
