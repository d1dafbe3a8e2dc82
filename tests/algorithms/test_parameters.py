"""Algorithm parameters from the command line: listing, parsing, and their effect on runs and stores."""

import csv
import io
import json
from dataclasses import fields

import pytest

from helpers import one_line_error, run_cli
from hyperdvrp.algorithms import (
    ALGORITHMS,
    ParameterError,
    algorithm_class,
    make_algorithm,
    parameter_specs,
    parse_params,
)
from hyperdvrp.cli.experiment import grid_params
from hyperdvrp.experiments import ResultsStore, plan_grid


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_every_parameter_is_listed_with_its_default_and_a_description(name):
    cls = algorithm_class(name).parameters_class
    specs = parameter_specs(name)
    expected = [] if cls is None else [(f.name, f.default) for f in fields(cls)]
    assert [(s.name, s.default) for s in specs] == expected
    for spec in specs:
        assert spec.description and "``" not in spec.description, spec.name


def test_values_take_the_field_types():
    got = parse_params("2mpso", ["particles=40", "capacity_aware=false", "inertia=0.5", "OR_OPT=yes"])
    assert got == {"particles": 40, "capacity_aware": False, "inertia": 0.5, "or_opt": True}
    assert parse_params("2mpso", ["2mpso.particles=40"]) == {"particles": 40}
    assert type(got["particles"]) is int and type(got["inertia"]) is float
    assert make_algorithm("2mpso", **got).params()["particles"] == 40
    assert parse_params("memso", []) == {} and parse_params("greedy", []) == {}


@pytest.mark.parametrize(
    "name, items, message",
    [
        ("2mpso", ["spin=1"], "2mpso has no parameter 'spin'; its parameters are particles, clusters"),
        ("2mpso", ["particles=forty"], "--param particles=forty: expected integer, got 'forty'"),
        ("2mpso", ["particles=2.5"], "expected integer, got '2.5'"),
        ("2mpso", ["capacity_aware=maybe"], "expected true or false, got 'maybe'"),
        ("memso", ["c1=inf"], "expected a finite number, got 'inf'"),
        ("memso", ["swarms"], "expected NAME=VALUE"),
        ("memso", ["swarms=2", "swarms=3"], "swarms is given twice"),
        ("memso", ["swarms=0"], "memso: swarms must be at least 1, got 0"),
        ("hgs", ["iterations=0"], "hgs: iterations must be at least 1, got 0"),
        ("greedy", ["particles=3"], "greedy takes no parameters"),
        ("2mpso", ["memso.swarms=2"], "--param memso.swarms=2: a parameter of memso, not of 2mpso"),
    ],
)
def test_bad_parameters_are_named(name, items, message):
    with pytest.raises(ParameterError) as exc:
        parse_params(name, items)
    assert message in str(exc.value)


def test_solve_runs_with_the_given_parameters(capsys):
    base = ["solve", "c50", "-a", "memso", "--budget", "4000", "--json"]
    rc, out, _ = run_cli(capsys, base)
    default = json.loads(out)
    rc2, out2, _ = run_cli(capsys, [*base, "--param", "swarms=2", "-p", "particles=5"])
    tuned = json.loads(out2)
    assert rc == rc2 == 0
    assert default["params"]["swarms"] == 4 and tuned["params"]["swarms"] == 2 and tuned["params"]["particles"] == 5
    assert tuned["evaluations"] <= 4000
    rc, _, err = run_cli(capsys, [*base, "-p", "swarms=none"])
    assert "--param swarms=none: expected integer" in one_line_error(rc, err)


def test_grid_parameters_need_the_algorithm_when_the_grid_has_several():
    assert grid_params(["particles=5"], ["memso"]) == {"memso": {"particles": 5}}
    assert grid_params(["2mpso.particles=20", "memso.swarms=2"], ["2mpso", "memso"]) == {
        "2mpso": {"particles": 20}, "memso": {"swarms": 2}}
    with pytest.raises(ParameterError, match="name the algorithm, like 2mpso.particles=5"):
        grid_params(["particles=5"], ["2mpso", "memso"])
    with pytest.raises(ParameterError, match="hgs is not in the grid"):
        grid_params(["hgs.iterations=5"], ["2mpso", "memso"])


def test_experiment_stores_a_parameter_sweep_as_separate_configurations(tmp_path, capsys):
    store = tmp_path / "r.sqlite"
    base = ["experiment", "run", "--instances", "f71", "--algorithms", "memso", "--runs", "1",
            "--budget", "2000", "--workers", "1", "--no-progress", "--store", str(store)]
    assert run_cli(capsys, base)[0] == 0
    assert run_cli(capsys, [*base, "--param", "swarms=2"])[0] == 0
    rc, out, _ = run_cli(capsys, [*base, "--param", "memso.swarms=2"])
    assert rc == 0 and "0 runs stored, 1 already in the store" in out
    with ResultsStore(store) as db:
        runs = db.runs()
    assert sorted(r.params["swarms"] for r in runs) == [2, 4]
    assert len({r.config_hash for r in runs}) == 2
    planned = plan_grid(["f71"], ["memso"], 1, params={"memso": {"swarms": 2}}, budget=2000)
    assert planned[0].config_hash in {r.config_hash for r in runs}

    rc, out, _ = run_cli(capsys, ["experiment", "summary", "--store", str(store), "--format", "csv"])
    assert rc == 0 and sorted(row["settings"] for row in csv.DictReader(io.StringIO(out))) == ["defaults", "swarms=2"]
    plot = tmp_path / "sweep.png"
    assert run_cli(capsys, ["experiment", "summary", "--store", str(store), "--plot", str(plot)])[0] == 0
    assert plot.read_bytes()[:4] == b"\x89PNG"

    rc, _, err = run_cli(capsys, [*base, "--param", "memso.spin=1"])
    assert "--param memso.spin=1: memso has no parameter 'spin'" in one_line_error(rc, err)


def test_algorithms_command_lists_defaults_and_parameters(capsys):
    rc, out, _ = run_cli(capsys, ["algorithms", "--json"])
    data = {a["name"]: a for a in json.loads(out)}
    assert rc == 0 and set(data) == set(ALGORITHMS)
    assert data["2mpso"]["simulation"]["slices"] == 40 and data["memso"]["simulation"]["slices"] == 25
    assert {p["name"]: p["default"] for p in data["memso"]["parameters"]}["swarms"] == 4
    assert data["greedy"]["parameters"] == []
    rc, out, _ = run_cli(capsys, ["algorithms", "2mpso"])
    assert rc == 0 and "particles" in out and "capacity_aware" in out and "memso" not in out
    rc, _, err = run_cli(capsys, ["algorithms", "aco"])
    assert "unknown algorithm 'aco'" in one_line_error(rc, err)
