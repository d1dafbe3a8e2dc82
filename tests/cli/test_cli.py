import itertools
import json
import math

import pytest

from hyperdvrp.cli import main
from hyperdvrp.core import load_instance

KEYS = {"instance", "algorithm", "seed", "config", "total_distance", "vehicles", "evaluations", "wall_time_s", "routes"}


def test_solve_writes_json_and_plot(tmp_path, capsys):
    out, png = tmp_path / "c50.json", tmp_path / "c50.png"
    assert main(["solve", "c50", "--output", str(out), "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    assert "total distance" in text and "valid" in text
    data = json.loads(out.read_text())
    assert KEYS <= set(data)
    assert data["instance"] == "c50" and data["algorithm"] == "greedy" and data["seed"] == 1
    assert set(data["config"]) >= {"slices", "cutoff", "advance", "budget"}
    assert data["config"]["slices"] == 25 and data["config"]["cutoff"] == 0.5
    route = data["routes"][0]
    assert set(route) >= {"depart", "return", "load", "distance", "stops"}
    assert set(route["stops"][0]) >= {"request", "arrival", "start"}
    served = sorted(s["request"] for r in data["routes"] for s in r["stops"])
    assert served == list(range(1, 51))
    # the total is the length of the routes driven, recomputed here from the file's coordinates
    xy = load_instance("c50").coords
    driven = 0.0
    for r in data["routes"]:
        nodes = [0, *(s["request"] for s in r["stops"]), 0]
        driven += sum(math.dist(xy[a], xy[b]) for a, b in itertools.pairwise(nodes))
    assert data["total_distance"] == pytest.approx(driven, abs=1e-6)
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_solve_json_to_stdout_and_options(capsys):
    assert main(["solve", "f71", "--json", "--slices", "30", "--cutoff", "0.4", "--advance", "0.05",
                 "--dispatch", "early", "--seed", "7", "--budget", "10"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["config"] == {"slices": 30, "cutoff": 0.4, "advance": 0.05, "budget": 10, "dispatch": "early"}
    assert data["seed"] == 7


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["solve", "nope"], "unknown instance 'nope'"),
        (["solve", "c50", "--slices", "0"], "slices must be at least 1"),
        (["solve", "c50", "--seed", "-1"], "seed must be at least 0, got -1"),
        (["solve", "c50", "--slices", "100000000"], "slices 100000000 is more than the 10000 supported"),
        (["solve", "c50", "--budget", "2.5"], "budget must be an integer, got 2.5"),
        (["solve", "c50", "--cutoff", "1.5"], "cutoff must be in [0, 1)"),
        (["solve", "c50", "--output", "/nonexistent-dir/x.json"], "does not exist"),
    ],
)
def test_user_errors_are_one_line(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_unknown_algorithm_is_rejected_in_one_line(capsys):
    rc = main(["solve", "c50", "--algorithm", "ant-colony"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert err[0].startswith("hyperdvrp: error: solve: argument --algorithm") and "--help" in err[0]


def test_instances_json(capsys):
    assert main(["instances", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 21
    c50 = rows[0]
    assert c50 == {"name": "c50", "n": 50, "capacity": 160.0, "T": 351.0, "service": 15.0,
                   "known_at_start": 27, "static_bks": 524.61}


def test_help_lists_every_option(capsys):
    with pytest.raises(SystemExit):
        main(["solve", "--help"])
    text = capsys.readouterr().out
    for opt in ("--algorithm", "--seed", "--budget", "--slices", "--cutoff", "--advance", "--dispatch",
                "--output", "--plot", "--json", "--no-progress"):
        assert opt in text
