"""Archives of runs: a store's runs without their routes, written reproducibly, imported whole or not at all."""

from __future__ import annotations

import gzip
import json
from dataclasses import replace

import pytest

from helpers import one_line_error, record, run_cli, snapshot
from hyperdvrp.experiments import (
    ArchiveError,
    ResultsStore,
    execute_run,
    export_runs,
    import_runs,
    plan_grid,
    read_archive,
)
from hyperdvrp.experiments._archive import FIELDS

REJECTED = [{"request": 7, "time": 12.5, "reason": "no vehicle can serve it"}]


def _store(path, records):
    with ResultsStore(path) as db:
        for rec in records:
            db.add(rec)
    return path


@pytest.fixture
def runs():
    (spec,) = plan_grid(["c50"], ["greedy"], 1, seed_start=3)
    real = execute_run(spec)
    assert real.routes  # a real run's routes, left out of the archive
    return [real, record(seed=2, total=612.5), replace(record(seed=1, total=640.0), rejected=REJECTED)]


def test_a_round_trip_keeps_every_value_but_the_routes(tmp_path, runs):
    src = _store(tmp_path / "a.sqlite", runs)
    assert export_runs(src, tmp_path / "runs.jsonl.gz") == (3, 0)
    assert import_runs(tmp_path / "runs.jsonl.gz", tmp_path / "b.sqlite") == (3, 0)
    with ResultsStore(src, create=False) as a, ResultsStore(tmp_path / "b.sqlite", create=False) as b:
        before, after = a.runs(schedules=True), b.runs(schedules=True)
        assert b.keys() == a.keys() and not b.bad_rows
    assert after == [replace(r, routes=None) for r in before]
    assert [r.rejected for r in after] == [[], REJECTED, []]  # key order: greedy, then memso seeds 1 and 2
    assert after[0].total_distance == runs[0].total_distance and after[0].evaluations == runs[0].evaluations


def test_the_same_runs_give_the_same_bytes_in_key_order(tmp_path, runs):
    one = _store(tmp_path / "a.sqlite", runs)
    two = _store(tmp_path / "b.sqlite", runs[::-1])
    export_runs(one, tmp_path / "1.jsonl.gz")
    export_runs(two, tmp_path / "2.jsonl.gz")
    assert (tmp_path / "1.jsonl.gz").read_bytes() == (tmp_path / "2.jsonl.gz").read_bytes()
    lines = gzip.decompress((tmp_path / "1.jsonl.gz").read_bytes()).decode().splitlines()
    assert [json.loads(x)["seed"] for x in lines] == [3, 1, 2]  # greedy before memso, then by seed
    assert all(set(json.loads(x)) == set(FIELDS) and "routes" not in json.loads(x) for x in lines)
    export_runs(one, tmp_path / "plain.jsonl")  # not .gz: plain text, read the same
    assert read_archive(tmp_path / "plain.jsonl") == read_archive(tmp_path / "1.jsonl.gz")


def test_an_import_counts_what_was_there_and_run_resumes_after_it(tmp_path, runs, capsys):
    export_runs(_store(tmp_path / "a.sqlite", runs), tmp_path / "runs.jsonl.gz")
    _store(tmp_path / "b.sqlite", runs[:1])
    assert import_runs(tmp_path / "runs.jsonl.gz", tmp_path / "b.sqlite") == (2, 1)
    with ResultsStore(tmp_path / "b.sqlite", create=False) as b:
        assert next(r for r in b.runs(schedules=True) if r.algorithm == "greedy").routes == runs[0].routes
    rc, out, _ = run_cli(capsys, ["experiment", "import", str(tmp_path / "runs.jsonl.gz"), "--store",
                                  str(tmp_path / "c.sqlite")])
    assert rc == 0 and "imported 3 runs" in out and "0 were there already" in out
    rc, out, _ = run_cli(capsys, ["experiment", "run", "--instances", "c50", "--algorithms", "greedy", "--runs", "1",
                                  "--seed-start", "3", "--store", str(tmp_path / "c.sqlite"), "--no-progress"])
    assert rc == 0 and "0 runs stored, 1 already in the store" in out


def test_the_store_reads_a_run_without_routes_and_add_still_refuses_one(tmp_path):
    with ResultsStore(tmp_path / "s.sqlite") as db:
        assert db.add_without_routes([record(), record()]) == 1
        with pytest.raises(ValueError, match="schedule"):
            db.add(replace(record(seed=2), routes=None))
        (back,) = db.runs(schedules=True)
    assert back.routes is None and back.rejected == [] and back.total_distance == 600.0


def _archive(tmp_path, lines, gz=True):
    path = tmp_path / ("bad.jsonl.gz" if gz else "bad.jsonl")
    data = "".join(line + "\n" for line in lines).encode()
    path.write_bytes(gzip.compress(data) if gz else data)
    return path


def _line(**change):
    d = {k: v for k, v in vars(record()).items() if k != "routes"} | {"rejected": []}
    d.update(change)
    return json.dumps({k: v for k, v in d.items() if v is not ...})


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("[1, 2]", "line 2: not a JSON object"),
        ("{oops", "line 2: not a JSON object"),
        (_line(host=...), "line 2: the field 'host' is missing"),
        (_line(routes=[]), "line 2: 'routes' is not a field of a run"),
        (_line(seed=-1), "line 2: seed is not a non-negative integer"),
        (_line(total_distance=float("nan")), "line 2: total_distance is not a non-negative number"),
        (_line(simulation={"slices": 25}), "line 2: simulation has no budget"),
        (_line(rejected=[{"time": 1.0}]), "line 2: rejected is not a list of requests"),
        (_line(params={"particles": 40}), "line 2: config_hash '"),
        (_line(), "line 2: the same run as line 1 (c50 memso "),
    ],
)
def test_a_bad_line_is_named_and_nothing_is_imported(tmp_path, capsys, line, message):
    store = _store(tmp_path / "s.sqlite", [record(instance="c75")])
    before = snapshot(store)
    path = _archive(tmp_path, [_line(), line])
    rc, _, err = run_cli(capsys, ["experiment", "import", str(path), "--store", str(store)])
    assert message in one_line_error(rc, err) and str(path) in err
    assert snapshot(store) == before


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"", "holds no runs"),
        (gzip.compress(b'{"a": 1}\n')[:-6], "damaged or cut short"),
        (b"\xff\xfe\x00", "not UTF-8"),
    ],
)
def test_a_file_that_is_no_archive_is_one_sentence(tmp_path, data, message):
    path = tmp_path / "x.jsonl.gz"
    path.write_bytes(data)
    with pytest.raises(ArchiveError, match=message):
        read_archive(path)


def test_export_errors_are_one_line_and_leave_the_old_archive(tmp_path, capsys, runs):
    rc, _, err = run_cli(capsys, ["experiment", "export", "--store", str(tmp_path / "none.sqlite"), "--out",
                                  str(tmp_path / "a.jsonl.gz")])
    assert "no such results store" in one_line_error(rc, err)
    store = _store(tmp_path / "s.sqlite", runs)
    rc, _, err = run_cli(capsys, ["experiment", "export", "--store", str(store), "--out",
                                  str(tmp_path / "missing" / "a.jsonl.gz")])
    assert "cannot write the archive" in one_line_error(rc, err)
    rc, out, _ = run_cli(capsys, ["experiment", "export", "--store", str(store), "--out", str(tmp_path / "a.jsonl.gz")])
    assert rc == 0 and "wrote 3 runs" in out
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def _seeds_by_cell(shipped) -> dict[tuple[str, str, str], list[int]]:
    """The seeds an archive holds of each (instance, algorithm, configuration hash), in the archive's order."""
    seeds: dict[tuple[str, str, str], list[int]] = {}
    for r in shipped:
        seeds.setdefault((r.instance, r.algorithm, r.config_hash), []).append(r.seed)
    return seeds


@pytest.mark.parametrize(
    "page, arms",
    [("portfolio_city", 5), ("portfolio_city_observed", 6), ("portfolio_city_memso8", 5), ("portfolio_city_race", 6)],
)
def test_the_city_pages_ship_every_run_they_are_made_from(page, arms):
    # docs/PAGE/runs.jsonl.gz holds the page's three runs of every day and arm; a change of an
    # algorithm's defaults would leave them under a stale configuration, which 'experiment run' would make
    # again instead of finding them
    from pathlib import Path

    from hyperdvrp.experiments import city_corpus, portfolio_cells, read_arms

    root = Path(__file__).parents[2]
    shipped = read_archive(root / "docs" / page / "runs.jsonl.gz")
    cells = portfolio_cells(city_corpus(), read_arms(root / "benchmarks" / f"{page}.toml"))
    assert len(cells) == 345 * arms and len(shipped) == 3 * len(cells)
    seeds = _seeds_by_cell(shipped)
    assert set(seeds) == cells
    assert all(sorted(s) == [1, 2, 3] for s in seeds.values())
    assert all(r.total_distance > 0 and r.routes is None for r in shipped)


def test_the_city_hgs_page_ships_three_runs_of_the_city_arms_and_the_first_of_hgs_750():
    # docs/portfolio_city_hgs/runs.jsonl.gz: the city page's runs of the four arms it keeps, and seed 1 of
    # hgs-750, the arm in place of hgs, on every day
    from pathlib import Path

    from hyperdvrp.experiments import city_corpus, portfolio_cells, read_arms

    root = Path(__file__).parents[2]
    shipped = read_archive(root / "docs" / "portfolio_city_hgs" / "runs.jsonl.gz")
    arms = read_arms(root / "benchmarks" / "portfolio_city_hgs.toml")
    cells = portfolio_cells(city_corpus(), arms)
    hgs = portfolio_cells(city_corpus(), [a for a in arms if a.name == "hgs-750"])
    seeds = _seeds_by_cell(shipped)
    assert len(cells) == 345 * 5 and set(seeds) == cells and len(hgs) == 345
    assert all(sorted(s) == ([1] if cell in hgs else [1, 2, 3]) for cell, s in seeds.items())
    assert len(shipped) == 345 * (4 * 3 + 1)


def test_the_city_screens_ship_the_candidates_runs_on_the_days_under_500_requests():
    # docs/portfolio_city/screens.jsonl.gz: seed 1 of every MEMSO candidate and seeds 1-2 of hgs-1000 on the
    # city corpus's 309 days under 500 requests (room.md); seed 1 of hgs-750 is the city hgs page's
    from pathlib import Path

    from hyperdvrp.experiments import city_corpus, portfolio_cells, read_arms
    from hyperdvrp.experiments._corpus import days_below

    root = Path(__file__).parents[2]
    shipped = read_archive(root / "docs" / "portfolio_city" / "screens.jsonl.gz")
    small = days_below(city_corpus(), 500)
    memso = portfolio_cells(small, read_arms(root / "benchmarks" / "screen_city_memso.toml"))
    hgs = read_arms(root / "benchmarks" / "screen_city_hgs.toml")
    hgs_1000 = portfolio_cells(small, [a for a in hgs if a.name == "hgs-1000"])
    seeds = _seeds_by_cell(shipped)
    assert len(small) == 309 and len(memso) == 4 * 309 and len(hgs_1000) == 309
    assert set(seeds) == memso | hgs_1000
    assert all(sorted(s) == ([1] if cell in memso else [1, 2]) for cell, s in seeds.items())
    assert all(r.total_distance > 0 and r.routes is None for r in shipped)


def test_the_wide_page_ships_the_first_run_of_every_new_cell():
    # docs/portfolio_wide/runs.jsonl.gz holds seed 1 of every arm on the 198 days the wide corpus adds to
    # the city one, whose runs are beside the city page
    from pathlib import Path

    from hyperdvrp.experiments import corpus, portfolio_cells, read_arms

    root = Path(__file__).parents[2]
    shipped = read_archive(root / "docs" / "portfolio_wide" / "runs.jsonl.gz")
    cells = portfolio_cells(corpus("wide")[345:], read_arms(root / "benchmarks" / "portfolio_city.toml"))
    assert len(cells) == 198 * 5 == len(shipped)
    assert {(r.instance, r.algorithm, r.config_hash) for r in shipped} == cells and {r.seed for r in shipped} == {1}


def test_the_large_days_page_ships_every_run_it_is_made_from():
    # docs/portfolio_large_days/runs.jsonl.gz holds three runs of every arm of its arms file on the city
    # corpus's 36 days of 500 and 1,000 requests
    from pathlib import Path

    from hyperdvrp.experiments import city_corpus, portfolio_cells, read_arms
    from hyperdvrp.experiments._corpus import load_day

    root = Path(__file__).parents[2]
    shipped = read_archive(root / "docs" / "portfolio_large_days" / "runs.jsonl.gz")
    large = [d for d in city_corpus() if d.family == "generated" and load_day(d.key).n_requests >= 500]
    cells = portfolio_cells(large, read_arms(root / "benchmarks" / "portfolio_large_days.toml"))
    assert len(large) == 36 and len(cells) == 36 * 9 and len(shipped) == 3 * len(cells)
    seeds = _seeds_by_cell(shipped)
    assert set(seeds) == cells and all(sorted(s) == [1, 2, 3] for s in seeds.values())


def test_the_race_page_ships_its_control():
    # docs/algorithms/race_control.jsonl.gz: seed 1 of 2MPSO at the race's simulation settings on the city
    # corpus's days under 500 requests, the control of docs/algorithms/race.md's first screen
    from pathlib import Path

    from hyperdvrp.experiments import city_corpus, parse_arm, portfolio_cells
    from hyperdvrp.experiments._corpus import days_below

    root = Path(__file__).parents[2]
    shipped = read_archive(root / "docs" / "algorithms" / "race_control.jsonl.gz")
    days = days_below(city_corpus(), 500)
    cells = portfolio_cells(days, [parse_arm("2mpso-race-sim=2mpso:slices=25,advance=0")])
    assert len(days) == 309 and set(_seeds_by_cell(shipped)) == cells
    assert all(r.seed == 1 for r in shipped) and len(shipped) == 309


def test_the_city_race_page_meets_the_goal_from_its_archive(tmp_path, capsys):
    # issue 16's goal, from docs/portfolio_city_race/runs.jsonl.gz alone: the random forest, held out by
    # source, 1% or more below the single best arm by the sum and capturing half of the oracle's gain
    import math
    from pathlib import Path

    from hyperdvrp.experiments import CANDIDATES, read_arms, training
    from hyperdvrp.selection import ForestSelector, grouped_choices

    root = Path(__file__).parents[2]
    store = tmp_path / "race.sqlite"
    rc, _, _ = run_cli(capsys, ["experiment", "import", str(root / "docs/portfolio_city_race/runs.jsonl.gz"),
                                "--store", str(store)])
    arms = read_arms(root / "benchmarks" / "portfolio_city_race.toml")
    names = [a.name for a in arms]
    t = training(store, arms)
    chosen = grouped_choices(t.features, t.means, t.groups, names, names[0], list(CANDIDATES), [ForestSelector()])
    sums = {a: math.fsum(m[a] for m in t.means.values()) for a in names}
    best = min(sums, key=sums.__getitem__)
    oracle = math.fsum(min(m.values()) for m in t.means.values())
    forest = math.fsum(t.means[d][a] for d, a in chosen["random forest"].items())
    assert rc == 0 and len(t.means) == 345 and best == "2mpso-city"
    assert forest <= 0.99 * sums[best] and (sums[best] - forest) >= 0.5 * (sums[best] - oracle)
    page = (root / "docs" / "portfolio_city_race" / "portfolio.md").read_text()
    assert f"| single best arm by the sum, in hindsight (2mpso-city) | {sums[best]:,.1f} |" in page
    assert f"| oracle (every day's best arm) | {oracle:,.1f} |" in page and "is met by random forest" in page
