"""The portfolio commands: hh loo/solve --arms and experiment portfolio, on stores of made-up runs."""

import json
from pathlib import Path

from helpers import fill, one_line_error, record, run_cli
from hyperdvrp.core import BENCHMARKS
from hyperdvrp.experiments import ResultsStore, read_archive

PAIR = '[arms.2mpso]\nalgorithm = "2mpso"\n\n[arms.memso]\nalgorithm = "memso"\n'


def test_the_default_pair_reproduces_hh_loo(tmp_path, capsys):
    """The paper's pair as a portfolio file, the paper's ten candidates: the same choice on every benchmark."""
    store = fill(tmp_path / "s.sqlite", BENCHMARKS)
    arms = tmp_path / "pair.toml"
    arms.write_text(PAIR)
    rc, out, _ = run_cli(capsys, ["hh", "loo", "--store", str(store), "--json"])
    assert rc == 0
    old = {r["instance"]: r["chosen"].lower() for r in json.loads(out)["rows"]}
    rc, out, _ = run_cli(capsys, ["hh", "loo", "--store", str(store), "--arms", str(arms), "--candidates", "table2",
                                  "--json"])
    assert rc == 0
    data = json.loads(out)
    new = {r["day"]: r["step-AIC OLS"] for r in data["rows"]}
    assert new == old
    assert set(new.values()) == {"2mpso", "memso"}
    assert data["single_best"] == "2mpso"  # the paper's 2MPSO has the lower sum of averages


def test_portfolio_report_and_solve(tmp_path, capsys):
    store = fill(tmp_path / "s.sqlite", BENCHMARKS)
    arms = tmp_path / "pair.toml"
    arms.write_text(PAIR)
    out = tmp_path / "docs"
    rc, text, _ = run_cli(capsys, ["experiment", "portfolio", "--store", str(store), "--arms", str(arms),
                                   "--out", str(out)])
    assert rc == 0 and "21 days; single best 2mpso" in text
    md = (out / "portfolio.md").read_text()
    assert "| 2mpso |" in md and "oracle (every day's best arm)" in md and "random forest" in md
    for by in ("size", "dynamism", "layout"):
        assert (out / f"portfolio_wins_{by}.png").read_bytes()[:4] == b"\x89PNG"
    rc, text, err = run_cli(capsys, ["hh", "solve", "c50", "--arms", str(arms), "--store", str(store), "--budget",
                                     "2000", "--json"])
    # the store's runs are at 10^6: at 2000 no day has runs of every arm
    line = one_line_error(rc, err)
    assert "0 days have runs of every arm" in line


def test_the_runs_beside_a_page_make_the_same_page(tmp_path, capsys, monkeypatch):
    """runs.jsonl.gz holds the page's runs and no other; imported into an empty store it writes the same page."""
    store = fill(tmp_path / "s.sqlite", BENCHMARKS)
    with ResultsStore(store) as db:
        db.add(record(algorithm="greedy"))  # not an arm: left out of the page and of its runs
    arms = tmp_path / "pair.toml"
    arms.write_text(PAIR)
    argv = ["experiment", "portfolio", "--arms", str(arms), "--reference", "memso", "--out", "docs"]
    for where in ("a", "b"):
        (tmp_path / where).mkdir()
    monkeypatch.chdir(tmp_path / "a")
    assert run_cli(capsys, [*argv, "--store", str(store)])[0] == 0
    assert len(read_archive("docs/runs.jsonl.gz")) == 21 * 2 * 3
    assert "experiment import docs/runs.jsonl.gz" in Path("docs/portfolio.md").read_text()
    monkeypatch.chdir(tmp_path / "b")
    assert run_cli(capsys, ["experiment", "import", "../a/docs/runs.jsonl.gz", "--store", "again.sqlite"])[0] == 0
    assert run_cli(capsys, [*argv, "--store", "again.sqlite"])[0] == 0
    for name in ("portfolio.md", "runs.jsonl.gz"):
        assert (tmp_path / "b" / "docs" / name).read_bytes() == (tmp_path / "a" / "docs" / name).read_bytes(), name


def test_hh_solve_runs_the_chosen_arm(tmp_path, capsys):
    store = fill(tmp_path / "s.sqlite", BENCHMARKS, budget=1000)
    arms = tmp_path / "pair.toml"
    arms.write_text(PAIR)
    rc, text, err = run_cli(capsys, ["hh", "solve", "c50", "--arms", str(arms), "--store", str(store), "--budget",
                                     "1000", "--json"])
    assert rc == 0
    data = json.loads(text)
    assert data["portfolio"]["arm"] in ("2mpso", "memso") and data["algorithm"] == data["portfolio"]["arm"]
    assert data["config"]["budget"] == 1000
    assert data["portfolio"]["ratios"]["2mpso"] == 1.0
    assert data["portfolio"]["selector"] == "random forest"
    assert "random forest fitted on 21 stored days" in err
    ratios = data["portfolio"]["ratios"]
    assert data["portfolio"]["arm"] == min(ratios, key=ratios.__getitem__)
    rc, text, err = run_cli(capsys, ["hh", "solve", "c50", "--arms", str(arms), "--store", str(store), "--budget",
                                     "1000", "--selector", "ols", "--json"])
    assert rc == 0
    ols = json.loads(text)["portfolio"]
    assert ols["selector"] == "step-AIC OLS" and set(ols["selected"]) == {"2mpso", "memso"}
    assert ols["ratios"]["memso"] != ratios["memso"]  # another model, another prediction
    rc, text, err = run_cli(capsys, ["hh", "solve", "c50", "--arms", str(arms), "--store", str(store), "--budget",
                                     "1000", "--selector", "pairwise", "--json"])
    assert rc == 0
    pairwise = json.loads(text)["portfolio"]
    assert pairwise["selector"] == "pairwise forests, cost-sensitive" and "ratios" not in pairwise
    assert sorted(pairwise["votes"].values()) == [0, 1]  # one pair, one vote
    assert pairwise["arm"] == max(pairwise["votes"], key=pairwise["votes"].__getitem__)
    assert "predicted votes: 2mpso" in err
    rc, _, err = run_cli(capsys, ["hh", "solve", "c50", "--store", str(store), "--selector", "ols"])
    assert "--selector chooses among the arms of --arms" in one_line_error(rc, err)


def test_portfolio_errors_are_one_line(tmp_path, capsys):
    arms = tmp_path / "pair.toml"
    arms.write_text(PAIR)
    rc, _, err = run_cli(capsys, ["experiment", "portfolio", "--store", str(tmp_path / "none.sqlite"),
                                  "--arms", str(arms), "--out", str(tmp_path)])
    assert "no such results store" in one_line_error(rc, err)
    store = fill(tmp_path / "s.sqlite", ["c50", "c75"])
    rc, _, err = run_cli(capsys, ["hh", "loo", "--store", str(store), "--arms", str(arms)])
    assert "at least 3 sources are needed" in one_line_error(rc, err)
    rc, _, err = run_cli(capsys, ["hh", "loo", "--store", str(store), "--arms", str(tmp_path / "missing.toml")])
    assert "no such arms file" in one_line_error(rc, err)


def test_the_choice_during_the_day_runs_resumes_and_is_reported(tmp_path, capsys):
    store = fill(tmp_path / "s.sqlite", BENCHMARKS, budget=1000)
    arms = tmp_path / "pair.toml"
    arms.write_text(PAIR)
    argv = ["experiment", "inday", "--store", str(store), "--arms", str(arms), "--members", "2mpso,memso",
            "--budget", "1000", "--step", "9"]
    rc, out, _ = run_cli(capsys, argv)
    assert rc == 0 and "3 in-day runs stored, 0 already there" in out  # 21 days, every 9th
    rc, out, _ = run_cli(capsys, argv)
    assert rc == 0 and "0 in-day runs stored, 3 already there" in out
    docs = tmp_path / "docs"
    rc, out, _ = run_cli(capsys, ["experiment", "portfolio", "--store", str(store), "--arms", str(arms),
                                  "--budget", "1000", "--members", "2mpso,memso", "--out", str(docs)])
    assert rc == 0
    md = (docs / "portfolio.md").read_text()
    assert "## The choice during the day" in md and "On the 3 held-out days with an in-day run" in md
    assert "| in-day: the forest on the rest of the day every 10 slices | 2mpso, memso |" in md
    # the page says how it was written, with the arms file and folder as given, the in-day options included
    assert f"experiment portfolio --arms {arms} --members 2mpso,memso --budget 1000 --store STORE " \
        f"--out {docs} --every 10\n" in md
    run = next(line for line in md.splitlines() if line.startswith(f"hyperdvrp experiment run --arms {arms} "))
    days = run.split(" --instances ")[1].split(" --budget 1000 ")[0]  # the 21 benchmarks, a part of a corpus
    assert sorted(days.split(",")) == sorted(BENCHMARKS)
    assert (docs / "portfolio_in_day.png").read_bytes()[:4] == b"\x89PNG"
    # the stored run is an ordinary run: its schedule valid, its slices' arms kept
    from hyperdvrp.experiments._store import ResultsStore

    with ResultsStore(store, create=False) as db:
        runs = db.runs(algorithm="switch", schedules=True)
    assert len(runs) == 3 and all(len(r.params["slice_arms"]) == 40 for r in runs)
    assert {r.params["policy"]["held_out"] for r in runs} == {r.instance for r in runs}


def test_in_day_errors_are_one_line(tmp_path, capsys):
    store = fill(tmp_path / "s.sqlite", BENCHMARKS, budget=1000)
    arms = tmp_path / "pair.toml"
    arms.write_text(PAIR)
    base = ["--store", str(store), "--arms", str(arms), "--budget", "1000"]
    rc, _, err = run_cli(capsys, ["experiment", "inday", *base, "--members", "2mpso,hgs"])
    assert "--members: 'hgs' is not an arm of the portfolio (2mpso, memso)" in one_line_error(rc, err)
    rc, _, err = run_cli(capsys, ["experiment", "inday", *base, "--members", "2mpso,2mpso"])
    assert "needs at least two different arms" in one_line_error(rc, err)
    rc, _, err = run_cli(capsys, ["experiment", "inday", *base, "--every", "0"])
    assert "--every" in one_line_error(rc, err)
    rc, _, err = run_cli(capsys, ["experiment", "inday", "--store", str(tmp_path / "no.sqlite")])
    assert "no such results store" in one_line_error(rc, err)
    rc, _, err = run_cli(capsys, ["experiment", "portfolio", *base, "--members", "2mpso,memso",
                                  "--out", str(tmp_path / "d")])
    assert "no in-day runs of 2mpso,memso every 10 slices" in one_line_error(rc, err)
    rc, _, err = run_cli(capsys, ["experiment", "portfolio", *base, "--controls", "x"])
    assert "--controls" in one_line_error(rc, err)


def test_branching_labels_decisions_and_trains_the_later_model(tmp_path, capsys):
    from hyperdvrp.experiments._arms import read_arms
    from hyperdvrp.experiments._branching import branch_rows
    from hyperdvrp.experiments._corpus import parse_day
    from hyperdvrp.experiments._inday import InDay

    store = fill(tmp_path / "s.sqlite", BENCHMARKS, budget=1000)
    arms = tmp_path / "pair.toml"
    arms.write_text(PAIR)
    base = ["--store", str(store), "--arms", str(arms), "--budget", "1000", "--members", "2mpso,memso", "--step", "9"]
    rc, _, err = run_cli(capsys, ["experiment", "inday", *base, "--later"])
    assert "run 'experiment branch' first" in one_line_error(rc, err)
    rc, out, _ = run_cli(capsys, ["experiment", "branch", *base])
    assert rc == 0 and "9 branches stored, 0 already there" in out  # 3 days, 3 decision points, 1 other member
    rc, out, _ = run_cli(capsys, ["experiment", "branch", *base])
    assert "0 branches stored, 9 already there" in out
    rows = branch_rows(store, [parse_day(k) for k in BENCHMARKS], InDay(read_arms(arms), budget=1000))
    assert sorted({r.at for r in rows}) == [10, 20, 30] and len(rows) == 9
    for r in rows:
        assert r.ratios["2mpso"] == 1.0 and r.ratios["memso"] > 0
        assert r.features["time_left"] == 1 - r.at / 40 and 0 <= r.features["committed"] < 1
        assert r.at < 30 or r.features["committed"] > 0  # late dispatch: the vehicles leave late, but by 3/4 of the day
    for extra in (["--later"], []):
        rc, out, _ = run_cli(capsys, ["experiment", "inday", *base, *extra])
        assert rc == 0 and "3 in-day runs stored" in out
    docs = tmp_path / "docs"
    rc, _, _ = run_cli(capsys, ["experiment", "portfolio", *base[:-2], "--later", "--out", str(docs)])
    assert rc == 0
    md = (docs / "portfolio.md").read_text()
    assert "| in-day: later decisions (every 10 slices) by the forest on branching labels | 2mpso, memso |" in md
    assert f"--out {docs} --every 10 --later\n" in md
