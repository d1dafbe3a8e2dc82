"""``hyperdvrp hh`` and ``hyperdvrp features`` through ``hyperdvrp.cli.main``."""

from __future__ import annotations

import csv
import io
import json

import pytest

from helpers import one_line_error, run_cli
from hyperdvrp.cli import main
from hyperdvrp.core import paper_table2, paper_table3
from hyperdvrp.selection import PAPER_MODEL_FEATURES

#: the sources that reproduce the paper (the defaults are the store and computed features)
PAPER = ("--results", "paper", "--features", "paper")



def _write_results(path, rows=None, header="instance,memso_avg,twompso_avg"):
    if rows is None:
        rows = [f"{n},{r['memso_avg']},{r['twompso_avg']}" for n, r in paper_table3().items()]
    path.write_text(header + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return str(path)


def _write_features(path, names=None):
    t = paper_table2()
    names = list(t) if names is None else names
    lines = ["instance," + ",".join(PAPER_MODEL_FEATURES)]
    lines += [n + "," + ",".join(str(t[n][f]) for f in PAPER_MODEL_FEATURES) for n in names]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)



def test_hh_model_prints_r_summary(capsys):
    rc, out, _ = run_cli(capsys, ["hh", "model", *PAPER])
    assert rc == 0
    assert "lm(formula = ratio ~ sd_x + mu_y + sd_y + skew_y + mu_s + sd_s + skew_s)" in out
    assert "on 13 degrees of freedom" in out  # all 21 instances
    rc, out, _ = run_cli(capsys, ["hh", "model", *PAPER, "--exclude", "tai150d"])
    assert rc == 0
    assert "(Intercept)  1.42899" in out and "on 12 degrees of freedom" in out  # Listing 1


def test_hh_loo_json(capsys):
    rc, out, _ = run_cli(capsys, ["hh", "loo", *PAPER, "--json"])
    assert rc == 0
    d = json.loads(out)
    assert set(d) == {"rows", "accuracy", "accuracy_significant"}
    assert len(d["rows"]) == 21
    assert all(
        set(r) == {"instance", "prediction", "chosen", "correct", "significant", "gain"} for r in d["rows"]
    )
    paper = paper_table3()
    assert [r["chosen"] for r in d["rows"]] == [paper[n]["chosen"] for n in paper]
    assert d["accuracy"] == pytest.approx(14 / 21)
    assert d["accuracy_significant"] == pytest.approx(14 / 17)


def test_hh_loo_table_from_files(capsys, tmp_path):
    res = _write_results(tmp_path / "res.csv")
    feat = _write_features(tmp_path / "feat.csv")
    rc, out, _ = run_cli(capsys, ["hh", "loo", "--results", res, "--features", feat])
    assert rc == 0
    assert "c50" in out and "MEMSO" in out
    assert "accuracy: 67% (14 of 21)" in out
    # a results file carries no significance: n/a
    assert "accuracy on significant cases: n/a" in out


def test_round_features(capsys, tmp_path):
    t = paper_table2()
    feat = tmp_path / "feat.csv"
    lines = ["instance," + ",".join(PAPER_MODEL_FEATURES)]
    # the paper's values -/+ 0.004 alternately: the same two-decimal table once rounded,
    # but enough to change four of the leave-one-out choices when not rounded
    lines += [
        n + "," + ",".join(f"{t[n][f] + (0.004 if (i + j) % 2 else -0.004):.3f}"
                           for j, f in enumerate(PAPER_MODEL_FEATURES))
        for i, n in enumerate(t)
    ]
    feat.write_text("\n".join(lines) + "\n")
    paper = paper_table3()
    paper_chosen = [paper[n]["chosen"] for n in paper]
    rc, out, _ = run_cli(capsys, ["hh", "loo", "--results", "paper", "--features", str(feat), "--json"])
    assert rc == 0
    assert sum(a != b for a, b in zip((r["chosen"] for r in json.loads(out)["rows"]), paper_chosen)) == 4
    argv = ["hh", "loo", "--results", "paper", "--features", str(feat), "--round-features", "2", "--json"]
    rc, out, _ = run_cli(capsys, argv)
    assert rc == 0
    assert [r["chosen"] for r in json.loads(out)["rows"]] == paper_chosen


def test_features_csv_reads_back_into_hh(capsys, tmp_path):
    rc, out, _ = run_cli(capsys, ["features", "c50,c75,c50", "--format", "csv", "--refs", "10"])
    assert rc == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert [r["instance"] for r in rows] == ["c50", "c75"]  # duplicates removed
    assert list(rows[0]) == ["instance", "mu_x", "sd_x", "skew_x", "mu_y", "sd_y", "skew_y",
                             "mu_s", "sd_s", "skew_s", "m_v", "k_gap", "nc"]
    assert abs(float(rows[0]["mu_x"]) - 0.53) <= 0.005
    assert rows[0]["m_v"] == "3"
    rc, out, _ = run_cli(capsys, ["features", "c50", "--refs", "10"])
    assert rc == 0
    assert out.splitlines()[0].startswith("| instance | mu_x |")
    assert "| c50 | 0.53 | 0.32 | -0.18 |" in out


def test_features_unknown_instance(capsys):
    rc, _, err = run_cli(capsys, ["features", "c50,nosuch"])
    line = one_line_error(rc, err)
    assert "nosuch" in line


def test_features_help_explains_options(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["features", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for opt in ("--format", "--seed", "--cutoff", "--refs", "--k-max", "all|NAME"):
        assert opt in out


def test_missing_column(capsys, tmp_path):
    res = _write_results(tmp_path / "res.csv", header="instance,memso_avg,twompso")
    rc, _, err = run_cli(capsys, ["hh", "loo", "--results", res])
    line = one_line_error(rc, err)
    assert f"{res}:1:" in line and "twompso_avg" in line


def test_non_numeric_cell(capsys, tmp_path):
    rows = [f"{n},{r['memso_avg']},{r['twompso_avg']}" for n, r in paper_table3().items()]
    rows[1] = "c75,lots,946.85"
    res = _write_results(tmp_path / "res.csv", rows)
    rc, _, err = run_cli(capsys, ["hh", "model", "--results", res])
    line = one_line_error(rc, err)
    # never the file's content
    assert f"{res}:3:" in line and "memso_avg is not a number" in line and "lots" not in line


def test_wrong_cell_count(capsys, tmp_path):
    feat = tmp_path / "feat.csv"
    _write_features(feat)
    text = feat.read_text().splitlines()
    text[4] += ",9"
    feat.write_text("\n".join(text) + "\n")
    rc, _, err = run_cli(capsys, ["hh", "loo", "--results", "paper", "--features", str(feat)])
    line = one_line_error(rc, err)
    assert f"{feat}:5:" in line


def test_instance_in_one_file_only(capsys, tmp_path):
    res = _write_results(tmp_path / "res.csv")
    feat_path = tmp_path / "feat.csv"
    feat = _write_features(feat_path, list(paper_table2())[:-1])  # tai150d left out
    rc, _, err = run_cli(capsys, ["hh", "loo", "--results", res, "--features", feat])
    line = one_line_error(rc, err)
    # tai150d is on line 22 of the results file and missing from the features file
    assert f"{res}:22:" in line and "the instance on this line is not in" in line and feat in line
    # the other way round: an extra instance in the features file, named with its line
    with feat_path.open("a") as fh:
        fh.write("tai150d," + ",".join("0.5" for _ in PAPER_MODEL_FEATURES) + "\n")
        fh.write("extra," + ",".join("0.5" for _ in PAPER_MODEL_FEATURES) + "\n")
    rc, _, err = run_cli(capsys, ["hh", "loo", "--results", res, "--features", feat])
    line = one_line_error(rc, err)
    assert f"{feat}:23:" in line and "extra" not in line and res in line


def test_results_file_instance_unknown_to_paper_features(capsys, tmp_path):
    rows = [f"{n},{r['memso_avg']},{r['twompso_avg']}" for n, r in paper_table3().items()]
    rows.append("mystery,1.0,1.0")
    res = _write_results(tmp_path / "res.csv", rows)
    rc, _, err = run_cli(capsys, ["hh", "model", "--results", res, "--features", "paper"])
    line = one_line_error(rc, err)
    assert f"{res}:23:" in line and "mystery" not in line and "Table 2" in line
    # computed features: the name is neither shipped nor a file, said with the line too
    rc, _, err = run_cli(capsys, ["hh", "model", "--results", res])
    line = one_line_error(rc, err)
    assert f"{res}:23:" in line and "mystery" not in line


def test_missing_file_and_duplicates(capsys, tmp_path):
    rc, _, err = run_cli(capsys, ["hh", "loo", "--results", str(tmp_path / "none.csv")])
    assert "none.csv" in one_line_error(rc, err)
    rows = [f"{n},{r['memso_avg']},{r['twompso_avg']}" for n, r in paper_table3().items()]
    rows.append(rows[0])
    res = _write_results(tmp_path / "dup.csv", rows)
    rc, _, err = run_cli(capsys, ["hh", "loo", "--results", res])
    line = one_line_error(rc, err)
    assert f"{res}:23:" in line and "repeated" in line
