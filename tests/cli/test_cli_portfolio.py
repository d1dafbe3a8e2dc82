"""The portfolio commands: hh loo/solve --arms and experiment portfolio, on stores of made-up runs."""

import json

from helpers import fill, one_line_error, run_cli
from hyperdvrp.core import BENCHMARKS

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
    assert "fitted on 21 stored days" in err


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
