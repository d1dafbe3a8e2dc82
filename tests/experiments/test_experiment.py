"""Experiment grids: planning, local and Dask execution, kill-and-resume, errors, summary, tables."""

from __future__ import annotations

import csv
import io
import os
import signal
import socket
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest

from helpers import record, snapshot
from hyperdvrp.algorithms import UnknownAlgorithmError
from hyperdvrp.cli import main
from hyperdvrp.core import paper_table3, static_bks
from hyperdvrp.core._instance import BENCHMARKS, UnknownInstanceError, shipped_path
from hyperdvrp.experiments import (
    Column,
    ExperimentError,
    ResultsStore,
    RunKey,
    StoreNotFoundError,
    execute_run,
    plan_grid,
    render_table,
    run_experiment,
    summary_rows,
)

GREEDY = ["--algorithms", "greedy", "--no-progress"]


# --- planning ---------------------------------------------------------------------------------


def test_grid_is_planned_round_by_round_with_consecutive_seeds():
    specs = plan_grid(["c50", "c75", "c50"], ["greedy"], 3, seed_start=10)
    assert [(s.instance, s.seed) for s in specs] == [
        ("c50", 10),
        ("c75", 10),
        ("c50", 11),
        ("c75", 11),
        ("c50", 12),
        ("c75", 12),
    ]
    assert len({s.config_hash for s in specs}) == 1


def test_runs_per_algorithm_and_overrides():
    specs = plan_grid(["c50"], ["greedy"], {"greedy": 2}, budget=500, slices=30)
    assert [s.seed for s in specs] == [1, 2]
    assert specs[0].config.budget == 500 and specs[0].config.slices == 30
    assert specs[0].config_hash != plan_grid(["c50"], ["greedy"], 1)[0].config_hash


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"instances": ["c51"]}, UnknownInstanceError, "unknown instance 'c51'"),
        ({"algorithms": ["pso9"]}, UnknownAlgorithmError, "unknown algorithm 'pso9'"),
        ({"runs": 0}, ExperimentError, "positive integer"),
        ({"runs": {"memso": 3}}, ExperimentError, "no number of runs given for algorithm 'greedy'"),
        ({"instances": []}, ExperimentError, "empty"),
        ({"params": {"memso": {}}}, ExperimentError, "not in the grid: memso"),
    ],
)
def test_planning_errors(kwargs, error, match):
    args = {"instances": ["c50"], "algorithms": ["greedy"], "runs": 1, **kwargs}
    with pytest.raises(error, match=match):
        plan_grid(**args)


# --- running ----------------------------------------------------------------------------------


def test_local_workers_store_every_run_and_a_rerun_skips_them(tmp_path):
    store = tmp_path / "r.sqlite"
    specs = plan_grid(["c50", "c75"], ["greedy"], 2)
    report = run_experiment(specs, store, workers=2, progress=False)
    assert (report.planned, report.skipped, report.stored, report.failures) == (4, 0, 4, [])
    with ResultsStore(store) as db:
        assert db.keys() == {s.key for s in specs}
        (run,) = db.runs(instance="c75", algorithm="greedy", config_hash=specs[0].config_hash)[:1]
        assert run.host == socket.gethostname() and run.started_at <= run.finished_at
    again = run_experiment(specs, store, workers=2, progress=False)
    assert (again.skipped, again.stored) == (4, 0)


def test_an_instance_file_is_run_and_stored_under_its_absolute_path(tmp_path, monkeypatch, capsys):
    day = tmp_path / "monday.vrp"
    day.write_text(shipped_path("c50").read_text())
    monkeypatch.chdir(tmp_path)
    store = tmp_path / "r.sqlite"
    argv = [
        "experiment",
        "run",
        "--instances",
        "monday.vrp,c50",
        "--runs",
        "1",
        "--workers",
        "1",
        *GREEDY,
        "--store",
        str(store),
    ]
    assert main(argv) == 0 and "2 runs stored" in capsys.readouterr().out
    with ResultsStore(store) as db:
        runs = {r.instance: r for r in db.runs()}
    assert set(runs) == {str(day.resolve()), "c50"}
    # the same requests give the same day, whatever the file is called
    assert runs[str(day.resolve())].total_distance == runs["c50"].total_distance

    monkeypatch.chdir(tmp_path.parent)  # another directory: the absolute path still finds the run
    assert plan_grid([str(day)], ["greedy"], 1)[0].key in {r.key for r in runs.values()}

    bad = tmp_path / "tuesday.vrp"
    bad.write_text(shipped_path("c50").read_text().replace("CAPACITIES: 160", "CAPACITIES: -1"))
    assert main([*argv[:3], str(bad), *argv[4:-1], str(tmp_path / "other.sqlite")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"hyperdvrp: error: {bad}:") and err.count("\n") == 1
    assert not (tmp_path / "other.sqlite").exists()


def test_a_failing_run_is_reported_not_stored(tmp_path):
    good, other = plan_grid(["c50", "c75"], ["greedy"], 1)
    bad = replace(other, config_hash="0" * 16)  # the worker finds the run's real hash differs
    report = run_experiment([good, bad], tmp_path / "r.sqlite", workers=1, progress=False)
    assert report.stored == 1
    ((spec, why),) = report.failures
    assert spec == bad and why.startswith("RuntimeError:") and "planned 0000000000000000" in why
    with ResultsStore(tmp_path / "r.sqlite") as db:
        assert db.keys() == {good.key}


def test_dask_cluster_with_two_workers(tmp_path):
    from distributed import LocalCluster

    specs = plan_grid(["c50", "c75", "c100"], ["greedy"], 2)
    # TCP, not inproc: the command line (which refuses inproc://) drives the same cluster
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None, protocol="tcp://", host="127.0.0.1"
    ) as cluster:
        assert len(cluster.workers) == 2
        report = run_experiment(specs, tmp_path / "r.sqlite", scheduler=cluster.scheduler_address, progress=False)
        # the command line drives the same cluster; everything is stored already
        rc = main(
            [
                "experiment",
                "run",
                "--instances",
                "c50,c75,c100",
                "--runs",
                "2",
                *GREEDY,
                "--scheduler",
                cluster.scheduler_address,
                "--store",
                str(tmp_path / "r.sqlite"),
            ]
        )
    assert (report.stored, report.failures, rc) == (6, [], 0)
    with ResultsStore(tmp_path / "r.sqlite") as db:
        assert db.keys() == {s.key for s in specs}


def _outcomes(path: Path) -> dict[RunKey, tuple]:
    """What the store holds of each run that a seed decides: total, evaluations, the routes driven."""
    with ResultsStore(path, create=False) as db:
        return {r.key: (r.total_distance, r.evaluations, r.routes) for r in db.runs(schedules=True)}


def test_seeds_decide_the_stored_result_locally_and_on_dask(tmp_path):
    """2MPSO and MEMSO at 2,000 evaluations use their seed: the same seed stores the same result
    whichever runner ran it (2 local processes, 2 Dask workers), another seed another result."""
    from distributed import LocalCluster

    specs = plan_grid(["c50", "c75"], ["2mpso", "memso"], 2, budget=2000)
    assert sorted({s.seed for s in specs}) == [1, 2]
    local = run_experiment(specs, tmp_path / "local.sqlite", workers=2, progress=False)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        dask = run_experiment(specs, tmp_path / "dask.sqlite", scheduler=cluster.scheduler_address, progress=False)
    assert (local.stored, local.failures, dask.stored, dask.failures) == (8, [], 8, [])
    here, there = _outcomes(tmp_path / "local.sqlite"), _outcomes(tmp_path / "dask.sqlite")
    assert set(here) == {s.key for s in specs}
    assert here == there
    for s in specs:
        if s.seed == 1:
            other = RunKey(s.instance, s.algorithm, s.config_hash, 2)
            assert here[s.key][0] != here[other][0] and here[s.key][2] != here[other][2], s


def _count(path: Path) -> int:
    try:
        with ResultsStore(path, create=False) as db:
            return len(db)
    except StoreNotFoundError:
        return 0


#: the command line, with Python's own Ctrl-C handler and the default SIGTERM put back first: a
#: test runner that ignores SIGINT (pytest started in the background) hands that on, and a Python
#: started with SIGINT ignored never raises KeyboardInterrupt, so the SIGINT below would be lost
_CLI = (
    "import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
    "signal.signal(signal.SIGTERM, signal.SIG_DFL); "
    "from hyperdvrp.cli import main; sys.exit(main(sys.argv[1:]))"
)
#: a seed-sensitive grid: 2MPSO at 2,000 evaluations on every benchmark
RESUME_GRID = ["--instances", "all", "--algorithms", "2mpso", "--budget", "2000", "--no-progress"]


def _start(store: Path, runs: int, workers: int = 1) -> subprocess.Popen:
    """The command line in its own process, one worker by default so that it is slow enough to catch."""
    cmd = [
        sys.executable,
        "-c",
        _CLI,
        "experiment",
        "run",
        *RESUME_GRID,
        "--runs",
        str(runs),
        "--workers",
        str(workers),
        "--store",
        str(store),
    ]
    return subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=store.parent, start_new_session=True
    )


def _wait_for_more_than(proc: subprocess.Popen, store: Path, n: int, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while _count(store) <= n:
        assert proc.poll() is None, f"the experiment ended before it could be killed: {proc.communicate()}"
        assert time.monotonic() < deadline, "no run was stored in time"
        time.sleep(0.02)


def test_interrupted_and_killed_experiments_resume_with_every_run_once(tmp_path):
    """Ctrl-C, SIGTERM to the process group, then SIGKILL, then a resume on 2 workers: every run
    stored once, and the runs of each session are the ones their seed gives (the first and last
    stored, rerun here)."""
    store = tmp_path / "r.sqlite"
    runs = 2
    total = len(BENCHMARKS) * runs

    proc = _start(store, runs)  # Ctrl-C
    _wait_for_more_than(proc, store, 0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and "interrupted" in err
    after_interrupt = _count(store)
    assert 1 <= after_interrupt < total

    proc = _start(store, runs, workers=2)  # a service manager's stop: SIGTERM to every process
    _wait_for_more_than(proc, store, after_interrupt)
    os.killpg(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143, err
    assert "interrupted" in err and "run the same command again to resume" in err and "died" not in err
    after_term = _count(store)
    assert after_interrupt < after_term < total

    proc = _start(store, runs)  # SIGKILL: no chance to clean up
    _wait_for_more_than(proc, store, after_term)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    after_kill = _count(store)
    assert after_term < after_kill < total

    proc = _start(store, runs, workers=2)  # resume to the end
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert f"{total - after_kill} runs stored, {after_kill} already in the store, 0 failed" in out
    specs = plan_grid(BENCHMARKS, ["2mpso"], runs, budget=2000)
    with ResultsStore(store) as db:
        rows = db.runs(schedules=True)
    keys = [RunKey(r.instance, r.algorithm, r.config_hash, r.seed) for r in rows]
    assert len(keys) == total and set(keys) == {s.key for s in specs}
    by_key = {s.key: s for s in specs}
    order = sorted(rows, key=lambda r: r.finished_at)
    for row in (order[0], order[-1]):  # stored before the interrupt, and by the resume
        again = execute_run(by_key[row.key])
        assert (again.total_distance, again.evaluations, again.routes) == (
            row.total_distance,
            row.evaluations,
            row.routes,
        )


# --- errors: one line, status 2, nothing written ----------------------------------------------


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--instances", "c50,c51"], "unknown instance 'c51'"),
        (["--algorithms", "greedy,pso9"], "unknown algorithm 'pso9'"),
        (["--cutoff", "1.5"], "cutoff must be in [0, 1)"),
        (["--scheduler", "localhost"], "bad scheduler address 'localhost'"),
        (
            ["--scheduler", f"tcp://127.0.0.1:{_free_port()}", "--connect-timeout", "0.5"],
            "cannot reach the Dask scheduler",
        ),
    ],
    ids=["instance", "algorithm", "setting", "address", "unreachable"],
)
def test_bad_requests_fail_in_one_line_and_create_no_store(tmp_path, capsys, args, message):
    store = tmp_path / "r.sqlite"
    base = ["experiment", "run", "--instances", "c50", "--algorithms", "greedy", "--runs", "1", "--no-progress"]
    assert main([*base, *args, "--store", str(store)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hyperdvrp: error: ") and message in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_a_store_that_is_not_a_results_database_is_left_alone(tmp_path, capsys):
    import sqlite3

    text = tmp_path / "notes.txt"
    text.write_text("not a database\n" * 20)
    other = tmp_path / "other.sqlite"
    sqlite3.connect(other).execute("CREATE TABLE t (x)").connection.commit()
    for path in (text, other):
        before = snapshot(path)
        assert main(["experiment", "run", "--instances", "c50", "--runs", "1", *GREEDY, "--store", str(path)]) == 2
        assert main(["experiment", "summary", "--store", str(path)]) == 2
        assert snapshot(path) == before
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 4 and all(line.startswith("hyperdvrp: error: ") for line in err)
    assert "not an SQLite database" in err[0] and "not a hyperdvrp results store" in err[2]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt", "other.sqlite"]


def test_summary_of_a_missing_or_empty_store(tmp_path, capsys):
    missing = tmp_path / "none.sqlite"
    assert main(["experiment", "summary", "--store", str(missing)]) == 2
    assert not missing.exists()
    ResultsStore(tmp_path / "empty.sqlite").close()
    assert main(["experiment", "summary", "--store", str(tmp_path / "empty.sqlite")]) == 2
    err = capsys.readouterr().err
    assert "no results store" in err and "holds no runs" in err


# --- summary and tables -----------------------------------------------------------------------


def test_summary_rows_next_to_the_paper():
    runs = [record(total=t, seed=i) for i, t in enumerate([620.0, 600.0, 610.0])]
    runs += [record(algorithm="greedy", total=800.0), record(algorithm="2mpso", instance="tai75a", total=1900.0)]
    rows = summary_rows(runs)
    assert [(r["instance"], r["algorithm"]) for r in rows] == [("c50", "greedy"), ("c50", "memso"), ("tai75a", "2mpso")]
    greedy, memso, twompso = rows
    bks = static_bks()["c50"]
    assert memso["runs"] == 3 and (memso["min"], memso["mean"], memso["median"]) == (600.0, 610.0, 610.0)
    assert memso["std"] == pytest.approx(10.0)
    assert memso["paper_min"] == paper_table3()["c50"]["memso_min"]
    assert memso["paper_avg"] == paper_table3()["c50"]["memso_avg"]
    assert memso["gap_mean_percent"] == pytest.approx(100 * (610 - bks) / bks)
    assert twompso["paper_avg"] == paper_table3()["tai75a"]["twompso_avg"]
    assert greedy["std"] is None and greedy["paper_min"] is None and greedy["static_bks"] == bks


def test_summary_command_formats_and_plot(tmp_path, capsys):
    store = tmp_path / "r.sqlite"
    assert (
        main(
            [
                "experiment",
                "run",
                "--instances",
                "c50,c75",
                "--runs",
                "2",
                "--workers",
                "1",
                *GREEDY,
                "--store",
                str(store),
            ]
        )
        == 0
    )
    capsys.readouterr()
    plot = tmp_path / "gaps.png"
    assert main(["experiment", "summary", "--store", str(store), "--plot", str(plot)]) == 0
    md = capsys.readouterr().out.splitlines()
    assert md[0].startswith("| instance | algorithm | config | settings | budget | runs | min |")
    assert len(md) == 4 and md[2].startswith("| c50 | greedy |") and md[3].startswith("| c75 | greedy |")
    assert md[2].split(" | ")[3] == "defaults"
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    assert main(["experiment", "summary", "--store", str(store), "--format", "csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    with ResultsStore(store) as db:
        totals = db.totals()
    assert [(r["instance"], int(r["runs"]), float(r["mean"])) for r in rows] == [
        ("c50", 2, totals["c50", "greedy"][0]),
        ("c75", 2, totals["c75", "greedy"][0]),
    ]
    assert rows[0]["paper_min"] == "" and float(rows[0]["static_bks"]) == static_bks()["c50"]

    assert main(["experiment", "summary", "--store", str(store), "--format", "latex"]) == 0
    tex = capsys.readouterr().out
    assert tex.startswith(r"\begin{tabular}{llllrrrrrrrrrrr}") and r"gap mean [\%]" in tex
    assert main(["experiment", "summary", "--store", str(store), "--plot", str(tmp_path / "gaps.xyz")]) == 2
    assert "--plot" in capsys.readouterr().err


def test_render_table_formats():
    columns = [Column("name", "name"), Column("value", "value [%]", ".1f", "r")]
    rows = [{"name": "a_b|c", "value": 12.345}, {"name": "d", "value": None}]
    assert render_table(rows, columns, "md") == ("| name | value [%] |\n|---|---:|\n| a_b\\|c | 12.3 |\n| d | - |\n")
    assert render_table(rows, columns, "csv") == "name,value\na_b|c,12.345\nd,\n"
    assert render_table(rows, columns, "latex") == (
        "\\begin{tabular}{lr}\n\\toprule\nname & value [\\%] \\\\\n\\midrule\n"
        "a\\_b|c & 12.3 \\\\\nd & - \\\\\n\\bottomrule\n\\end{tabular}\n"
    )
    with pytest.raises(ValueError, match="unknown table format"):
        render_table(rows, columns, "html")


def test_summary_filters_instances_algorithms_and_budget(tmp_path, capsys):
    store = tmp_path / "r.sqlite"
    run = [
        "experiment",
        "run",
        "--instances",
        "c50,f71",
        "--algorithms",
        "greedy,memso",
        "--runs",
        "1",
        "--workers",
        "1",
        "--no-progress",
        "--store",
        str(store),
    ]
    assert main([*run, "--budget", "2000"]) == 0 and main([*run, "--budget", "3000"]) == 0
    capsys.readouterr()

    def cells(*options):
        assert main(["experiment", "summary", "--store", str(store), "--format", "csv", *options]) == 0
        return [
            (r["instance"], r["algorithm"], r["budget"]) for r in csv.DictReader(io.StringIO(capsys.readouterr().out))
        ]

    assert len(cells()) == 8
    assert cells("--instances", "f71", "--algorithms", "MEMSO", "--budget", "3000") == [("f71", "memso", "3000")]
    assert cells("--algorithms", "greedy", "--budget", "2000") == [("c50", "greedy", "2000"), ("f71", "greedy", "2000")]
    for options, message in (
        (["--instances", "c75"], "holds no runs of c75; it holds c50, f71"),
        (["--algorithms", "2mpso"], "holds no runs of 2mpso; it holds greedy, memso"),
        (["--budget", "5"], "holds no runs yet at budget 5"),
    ):
        assert main(["experiment", "summary", "--store", str(store), *options]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1
