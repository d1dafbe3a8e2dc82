"""``hyperdvrp instances generate``: new days from a seed or from a CVRPLIB file, and its refusals."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers import CVRPLIB, one_line_error, run_cli
from hyperdvrp.core import generate_day, known_at_start, read_instance


def _generate(capsys, *argv: str) -> tuple[int, str, str]:
    return run_cli(capsys, ["instances", "generate", *argv])


def test_the_same_options_write_the_same_bytes(capsys, tmp_path: Path) -> None:
    a, b, c = (tmp_path / f"{k}.vrp" for k in "abc")
    base = ["--n", "250", "--layout", "mixed", "--capacity", "8", "--day-length", "7", "--dynamism", "0.3"]
    for out, seed in ((a, "3"), (b, "3"), (c, "4")):
        rc, stdout, _ = _generate(capsys, *base, "--seed", seed, "-o", str(out))
        assert rc == 0 and f"instance        {out}\n" in stdout
    assert a.read_bytes() == b.read_bytes() != c.read_bytes()
    day = read_instance(a)
    api = generate_day(250, layout="mixed", seed=3, capacity=8, day_length=7, dynamism=0.3)
    assert all(np.array_equal(getattr(day, f), getattr(api, f)) for f in ("coords", "demand", "service", "available"))
    assert (~known_at_start(day)[1:]).sum() == 75 and day.name == "mixed-n250-s3"


def test_the_first_command_works_with_the_defaults(capsys, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    rc, stdout, _ = _generate(capsys, "--n", "100")
    assert rc == 0 and "uniform-n100-s0: 100 requests (50 revealed during the day)" in stdout
    assert read_instance(tmp_path / "uniform-n100-s0.vrp").n_requests == 100
    rc, stdout, _ = run_cli(capsys, ["solve", "uniform-n100-s0.vrp", "--algorithm", "greedy", "--no-progress"])
    assert rc == 0 and "total distance" in stdout.lower()


def test_the_depot_and_the_demands_are_options_and_named(capsys, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    rc, stdout, _ = _generate(capsys, "--n", "60", "--depot", "eccentric", "--demands", "unit", "--capacity", "6")
    assert rc == 0 and "uniform-n60-s0-eccentric-unit: 60 requests" in stdout and "capacity 6," in stdout
    day = read_instance(tmp_path / "uniform-n60-s0-eccentric-unit.vrp")
    api = generate_day(60, depot="eccentric", demands="unit", capacity=6)
    assert all(np.array_equal(getattr(day, f), getattr(api, f)) for f in ("coords", "demand", "service", "available"))
    text = (tmp_path / "uniform-n60-s0-eccentric-unit.vrp").read_text()
    assert "--layout uniform --depot eccentric --demands unit --seed 0 --capacity 6" in text


def test_an_existing_instance_is_replaced_and_said(capsys, tmp_path: Path) -> None:
    out = tmp_path / "day.vrp"
    assert _generate(capsys, "--n", "20", "-o", str(out))[0] == 0
    rc, stdout, _ = _generate(capsys, "--n", "20", "--seed", "1", "-o", str(out))
    assert rc == 0 and "(replaced the previous one)" in stdout and read_instance(out).name == "uniform-n20-s1"


def test_from_a_cvrplib_file(capsys, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "toy.vrp").write_text(CVRPLIB)
    rc, stdout, _ = _generate(capsys, "--from", "toy.vrp", "--dynamism", "0.4", "--seed", "2")
    assert rc == 0 and "toy-n6-k2: 5 requests (2 revealed during the day), capacity 30" in stdout
    day = read_instance(tmp_path / "toyD.vrp")
    assert day.demand.tolist() == [0, 12, 7, 9, 14, 3] and day.coords[3].tolist() == [30, 70]
    assert "made from the CVRPLIB instance toy.vrp" in (tmp_path / "toyD.vrp").read_text()


def test_help_explains_every_option(capsys) -> None:
    with pytest.raises(SystemExit):
        run_cli(capsys, ["instances", "generate", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for option in (
        "--n",
        "--layout",
        "--depot",
        "--demands",
        "--seed",
        "--capacity",
        "--day-length",
        "--dynamism",
        "--name",
        "--from",
        "--output",
    ):
        assert option in text
    assert "round(D x N)" in text and "floor(L x R)" in text and "mean demand" in text


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        ([], "give --n N"),
        (["--n", "0"], "number of requests must be 1 to"),
        (["--n", "x"], "--n: invalid int value"),
        (["--n", "5", "--layout", "grid"], "invalid choice"),
        (["--n", "5", "--capacity", "-1"], "capacity must be more than 0"),
        (["--n", "5", "--day-length", "nan"], "day length must be"),
        (["--n", "5", "--dynamism", "1.5"], "dynamism must be at least 0 and at most 1"),
        (["--n", "5", "--seed", "-3"], "seed"),
        (["--from", "toy.vrp", "--n", "5"], "--n cannot go with --from"),
        (["--from", "toy.vrp", "--layout", "mixed", "--capacity", "3"], "--layout, --capacity cannot go with --from"),
        (["--from", "toy.vrp", "--depot", "random", "--demands", "unit"], "--depot, --demands cannot go with --from"),
        (["--from", "missing.vrp"], "missing.vrp: no such file"),
        (["--from", "toy.vrp", "-o", "toy.vrp"], "is an input of this command"),
        (["--n", "5", "-o", "notes.txt"], "exists and is not a Kilby-format instance"),
        (["--n", "5", "-o", "nodir/x.vrp"], "does not exist"),
        (["--from", "notes.txt"], "not a CVRPLIB instance"),
    ],
)
def test_bad_options_are_one_sentence(capsys, tmp_path: Path, monkeypatch, argv: list[str], words: str) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "toy.vrp").write_text(CVRPLIB)
    (tmp_path / "notes.txt").write_text("my notes\n")
    line = one_line_error(*_generate(capsys, *argv)[::2])
    assert words in line
    assert (tmp_path / "notes.txt").read_text() == "my notes\n" and (tmp_path / "toy.vrp").read_text() == CVRPLIB
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt", "toy.vrp"]


def test_listing_the_benchmarks_still_works(capsys) -> None:
    rc, stdout, _ = run_cli(capsys, ["instances", "--json"])
    assert rc == 0 and '"name": "c50"' in stdout
