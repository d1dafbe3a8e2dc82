"""The results store: round trip, resume keys, totals, and refusing files that are not stores."""

from __future__ import annotations

import sqlite3
from dataclasses import replace

import pytest

from helpers import record, snapshot
from hyperdvrp.core import Schedule
from hyperdvrp.experiments import (
    APPLICATION_ID,
    SCHEMA_VERSION,
    NotAResultsStoreError,
    ResultsStore,
    RunKey,
    StoreNotFoundError,
    config_hash,
    execute_run,
    plan_grid,
)


def test_round_trip_of_a_real_run(tmp_path):
    (spec,) = plan_grid(["c50"], ["greedy"], 1, seed_start=7)
    rec = execute_run(spec)
    path = tmp_path / "r.sqlite"
    with ResultsStore(path) as store:
        assert store.add(rec) is True
        assert store.add(rec) is False  # same key: kept once
        assert len(store) == 1
    with ResultsStore(path, create=False) as store:  # committed: visible after reopening
        (back,) = store.runs(schedules=True)
        (light,) = store.runs()
        (scored,) = store.runs(rejections=True)  # what scores need: the rejections, not the routes
        assert store.keys() == {RunKey("c50", "greedy", spec.config_hash, 7)}
    assert back == rec
    assert light.routes is None and replace(light, routes=rec.routes, rejected=rec.rejected) == rec
    assert scored.routes is None and scored.rejected == rec.rejected and replace(scored, routes=rec.routes) == rec
    assert Schedule.from_list(back.routes).total_distance == pytest.approx(rec.total_distance)
    assert back.budget == spec.config.budget


def test_file_format_is_recognizable(tmp_path):
    path = tmp_path / "r.sqlite"
    with ResultsStore(path) as store:
        store.add(record())
    conn = sqlite3.connect(path)
    assert conn.execute("PRAGMA application_id").fetchone()[0] == APPLICATION_ID
    assert conn.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    conn.close()
    assert not list(tmp_path.glob(".*.new")), "the temporary file of the creation is gone"


def test_totals_filters_and_configs(tmp_path):
    with ResultsStore(tmp_path / "r.sqlite") as store:
        for seed, total in [(2, 620.0), (1, 600.0)]:
            store.add(record(seed=seed, total=total))
        store.add(record(seed=1, total=700.0, budget=10))
        store.add(record(algorithm="2mpso", seed=1, total=590.0))
        store.add(record(instance="c75", seed=1, total=900.0))
        big = config_hash(record().simulation, {})
        small = record(budget=10).config_hash
        assert store.totals(algorithm="memso", config_hash=big) == {
            ("c50", "memso"): [600.0, 620.0],  # seed order
            ("c75", "memso"): [900.0],
        }
        assert store.totals(instance="c50", budget=10) == {("c50", "memso"): [700.0]}
        assert store.totals(instance="c50", algorithm="memso") == {("c50", "memso"): [600.0, 620.0, 700.0]}
        assert set(store.configs()) == {big, small}
        assert store.configs()[small]["simulation"]["budget"] == 10
        assert [r.seed for r in store.runs(instance="c50", algorithm="memso", config_hash=big)] == [1, 2]


def test_config_hash_covers_settings_and_parameters():
    sim = {"slices": 25, "budget": 1000}
    assert config_hash(sim, {"w": 0.63, "c1": 2.2}) == config_hash(dict(reversed(sim.items())), {"c1": 2.2, "w": 0.63})
    assert config_hash(sim, {"w": 0.63}) != config_hash(sim, {"w": 0.64})
    assert config_hash(sim, {}) != config_hash({**sim, "budget": 1001}, {})
    assert len(config_hash(sim, {})) == 16


def test_a_record_without_schedule_is_refused(tmp_path):
    with ResultsStore(tmp_path / "r.sqlite") as store:
        with pytest.raises(ValueError, match="schedule"):
            store.add(replace(record(), routes=None))


def test_missing_store_is_not_created_when_reading(tmp_path):
    path = tmp_path / "none.sqlite"
    with pytest.raises(StoreNotFoundError, match="no results store"):
        ResultsStore(path, create=False)
    assert not path.exists()


@pytest.mark.parametrize("content", [b"instance,total\nc50,600\n" * 10, b""], ids=["text", "empty"])
def test_a_file_that_is_not_sqlite_is_refused_untouched(tmp_path, content):
    path = tmp_path / "notes.txt"
    path.write_bytes(content)
    before = snapshot(path)
    with pytest.raises(NotAResultsStoreError, match="not an SQLite database"):
        ResultsStore(path)
    assert snapshot(path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_another_sqlite_database_is_refused_untouched(tmp_path):
    path = tmp_path / "other.sqlite"
    conn = sqlite3.connect(path)
    conn.execute("CREATE TABLE runs (x)")
    conn.commit()
    conn.close()
    before = snapshot(path)
    with pytest.raises(NotAResultsStoreError, match="not a hyperdvrp results store"):
        ResultsStore(path)
    assert snapshot(path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.sqlite"]


def test_a_newer_schema_is_refused(tmp_path):
    path = tmp_path / "r.sqlite"
    ResultsStore(path).close()
    conn = sqlite3.connect(path)
    conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    conn.commit()
    conn.close()
    with pytest.raises(NotAResultsStoreError, match=f"schema version {SCHEMA_VERSION + 1}"):
        ResultsStore(path)


def test_a_directory_is_refused(tmp_path):
    with pytest.raises(NotAResultsStoreError, match="directory"):
        ResultsStore(tmp_path)
