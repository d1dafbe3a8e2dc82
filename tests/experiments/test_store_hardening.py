"""The store never loses a finished run, and damage is one line, never a traceback."""

from __future__ import annotations

import json
import sqlite3
import threading
from pathlib import Path

import pytest

from helpers import one_line_error, record, run_cli
from hyperdvrp.experiments import (
    ExperimentInterrupted,
    ResultsStore,
    StoreError,
    StoreWriteError,
    append_side_file,
    plan_grid,
    read_side_file,
    run_experiment,
    side_file_path,
)

GREEDY = ["--algorithms", "greedy", "--budget", "0", "--workers", "1", "--no-progress"]


def _store_with(path: Path, *records) -> None:
    with ResultsStore(path) as db:
        for r in records:
            db.add(r)


def test_a_store_in_a_missing_folder_is_refused_like_solve_output(capsys, tmp_path):
    store = tmp_path / "nope" / "r.sqlite"
    line = one_line_error(
        *run_cli(capsys, ["experiment", "run", "--instances", "c50", "--runs", "1", *GREEDY, "--store", str(store)])[
            ::2
        ]
    )
    assert "does not exist" in line
    assert not (tmp_path / "nope").exists()
    with pytest.raises(StoreError, match="does not exist"):
        ResultsStore(store)


def test_a_damaged_store_with_a_valid_header_is_one_line_and_untouched(capsys, tmp_path):
    store = tmp_path / "r.sqlite"
    _store_with(store, record(seed=1), record(seed=2))
    data = bytearray(store.read_bytes())
    page = 4096
    data[page + 100 : 2 * page] = b"\xa5" * (page - 100)  # garble the runs table's page, keep the header
    store.write_bytes(bytes(data))
    before = store.read_bytes()
    for argv in (
        ["experiment", "summary", "--store", str(store)],
        ["experiment", "run", "--instances", "c50", "--runs", "1", *GREEDY, "--store", str(store)],
    ):
        line = one_line_error(*run_cli(capsys, argv)[::2])
        assert str(store) in line and "damaged" in line
    assert store.read_bytes() == before


def test_bad_rows_are_reported_with_their_ids_and_skipped(capsys, tmp_path):
    store = tmp_path / "r.sqlite"
    _store_with(store, record(seed=1, total=600.0), record(seed=2, total=610.0), record(seed=3, total=620.0))
    conn = sqlite3.connect(store)
    conn.execute("UPDATE runs SET config = '{not json' WHERE seed = 2")
    conn.execute("UPDATE runs SET total_distance = 'far' WHERE seed = 3")
    conn.commit()
    ids = dict(conn.execute("SELECT seed, id FROM runs").fetchall())
    conn.close()
    with ResultsStore(store, create=False) as db:
        runs = db.runs()
        assert [r.seed for r in runs] == [1]
        assert db.bad_rows == [(ids[2], "config is not JSON"), (ids[3], "total_distance is not a finite number")]
        assert db.totals() == {("c50", "memso"): [600.0, 610.0]}
        assert db.bad_rows == [(ids[3], "total_distance is not a finite number")]
    rc, out, err = run_cli(capsys, ["experiment", "summary", "--store", str(store)])
    assert rc == 0 and "| c50" in out
    assert f"2 damaged rows of {store} are left out" in err
    assert f"{ids[2]} (config is not JSON)" in err and f"{ids[3]} (total_distance is not a finite number)" in err


def test_side_file_round_trip_skips_a_torn_last_line(tmp_path):
    store = tmp_path / "r.sqlite"
    side = append_side_file(store, record(seed=1))
    append_side_file(store, record(seed=2))
    assert side == side_file_path(store) == tmp_path / "r.sqlite.unsaved.jsonl"
    with side.open("a") as fh:
        fh.write('{"instance": "c5')  # killed while writing
    assert [r.seed for r in read_side_file(side)] == [1, 2]
    with ResultsStore(store) as db:
        assert db.import_side_file() == (2, 0)
        assert len(db) == 2
    assert not side.exists()


def test_an_unwritable_store_keeps_every_finished_run_and_the_next_run_imports_them(capsys, tmp_path, monkeypatch):
    import hyperdvrp.experiments._runner as ex

    store = tmp_path / "r.sqlite"
    monkeypatch.setattr(ex, "_RETRY_PAUSE", 0.0)
    calls = []

    def locked(self, rec):
        calls.append(rec.key)
        raise StoreWriteError(f"{self.path}: cannot store the run (database is locked)")

    monkeypatch.setattr(ResultsStore, "add", locked)
    rc, out, err = run_cli(
        capsys, ["experiment", "run", "--instances", "c50,c75", "--runs", "2", *GREEDY, "--store", str(store)]
    )
    side = side_file_path(store)
    assert rc == 1
    assert f"0 runs stored, 0 already in the store, 4 kept in {side}" in out
    assert f"they are kept in {side}, which the next 'experiment run' on this store imports" in err
    assert len(read_side_file(side)) == 4
    assert len(calls) == 2 + 1  # the first run tried twice, then the store is retried once at the end
    monkeypatch.undo()
    rc, out, _ = run_cli(
        capsys, ["experiment", "run", "--instances", "c50,c75", "--runs", "2", *GREEDY, "--store", str(store)]
    )
    assert rc == 0
    assert "0 runs stored, 4 already in the store, 0 failed, of 4 planned" in out
    assert "4 runs of an earlier side file imported first" in out
    assert not side.exists()


def test_a_store_locked_for_longer_than_the_busy_timeout(capsys, tmp_path, monkeypatch):
    """A real lock held by another connection: the runs go to the side file, then into the store."""
    import hyperdvrp.experiments._runner as ex

    store = tmp_path / "r.sqlite"
    ResultsStore(store).close()
    monkeypatch.setattr(ResultsStore, "BUSY_TIMEOUT", 0.2)
    monkeypatch.setattr(ex, "_RETRY_PAUSE", 0.0)
    holder = sqlite3.connect(store, isolation_level=None)
    holder.execute("BEGIN IMMEDIATE")  # the write lock, held
    released = threading.Event()

    real_retry = ex._retry_side_file

    def release_then_retry(db, report):
        holder.execute("COMMIT")
        released.set()
        real_retry(db, report)

    monkeypatch.setattr(ex, "_retry_side_file", release_then_retry)
    specs = plan_grid(["c50"], ["greedy"], 3, budget=0)
    report = run_experiment(specs, store, workers=1, progress=False)
    assert released.is_set()
    assert (report.stored, report.unsaved, report.side_file) == (3, 0, None)
    assert not side_file_path(store).exists()
    holder.close()


def test_racing_writers_counts_add_up(tmp_path):
    store = tmp_path / "r.sqlite"
    specs = plan_grid(["c50"], ["greedy"], 3, budget=0)
    # another process stored run 1 after this one read the keys: simulate by storing it during the run
    import hyperdvrp.experiments._runner as ex
    from hyperdvrp.experiments import execute_run

    original = ex._keep
    stolen = execute_run(specs[1])

    def keep(db, rec, report, bar):
        if rec.key == stolen.key:
            with ResultsStore(store) as other:
                other.add(stolen)
        original(db, rec, report, bar)

    ex._keep = keep
    try:
        report = run_experiment(specs, store, workers=1, progress=False)
    finally:
        ex._keep = original
    assert (report.stored, report.skipped, report.duplicates, len(report.failures)) == (2, 0, 1, 0)
    assert "computed here but already stored by another process: 1" in report.summary(store)
    assert report.stored + report.skipped + report.duplicates == report.planned


def test_ctrl_c_says_how_many_runs_are_stored_and_how_to_resume(capsys, tmp_path, monkeypatch):
    import hyperdvrp.experiments._runner as ex

    original = ex._keep
    seen = []

    def keep_then_interrupt(db, rec, report, bar):
        original(db, rec, report, bar)
        seen.append(rec.key)
        if len(seen) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(ex, "_keep", keep_then_interrupt)
    store = tmp_path / "r.sqlite"
    rc, _, err = run_cli(
        capsys, ["experiment", "run", "--instances", "c50", "--runs", "5", *GREEDY, "--store", str(store)]
    )
    assert rc == 130
    assert (
        f"interrupted: 2 runs stored by this command, 2 of 5 planned now in {store}; run the same command "
        "again to resume" in err
    )
    seen.clear()
    with pytest.raises(ExperimentInterrupted) as stop:
        run_experiment(plan_grid(["c50"], ["greedy"], 6, budget=0), store, workers=1, progress=False)
    assert stop.value.report.stored == 2 and stop.value.report.skipped == 2
    assert isinstance(stop.value, KeyboardInterrupt)


def test_a_foreign_json_file_as_side_file_is_ignored(tmp_path):
    side = side_file_path(tmp_path / "r.sqlite")
    side.write_text(json.dumps({"something": "else"}) + "\n")
    assert read_side_file(side) == []


def test_summary_escapes_control_characters_in_stored_names(capsys, tmp_path):
    store = tmp_path / "r.sqlite"
    _store_with(store, record(instance="/data/\x1b[31mred.vrp", seed=1))
    rc, out, _ = run_cli(capsys, ["experiment", "summary", "--store", str(store)])
    assert rc == 0 and "\x1b" not in out and "\\x1b[31mred.vrp" in out
