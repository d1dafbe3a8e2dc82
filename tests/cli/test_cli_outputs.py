"""Outputs never replace inputs or each other; limits and bad values are one line before any work."""

import json
import time

import pytest

from helpers import one_line_error, run_cli
from hyperdvrp.core._instance import shipped_path


@pytest.fixture
def vrp(tmp_path):
    p = tmp_path / "day.vrp"
    p.write_text(shipped_path("c50").read_text())
    return p


def test_an_output_never_replaces_the_input(capsys, vrp):
    before = vrp.read_bytes()
    line = one_line_error(*run_cli(capsys, ["solve", str(vrp), "-o", str(vrp)])[::2])
    assert "is an input of this command" in line
    line = one_line_error(*run_cli(capsys, ["solve", str(vrp), "--plot", str(vrp.with_suffix(".png")),
                                            "-o", str(vrp.parent / "." / vrp.name)])[::2])
    assert "is an input" in line
    assert vrp.read_bytes() == before


def test_two_outputs_never_share_a_path(capsys, tmp_path):
    out = tmp_path / "out.png"
    line = one_line_error(*run_cli(capsys, ["solve", "c50", "-o", str(out), "--plot", str(out)])[::2])
    assert "also the file of --output" in line
    assert not out.exists()


def test_an_existing_file_is_replaced_only_by_its_own_kind_and_it_is_said(capsys, tmp_path):
    out, png = tmp_path / "r.json", tmp_path / "r.png"
    rc, stdout, _ = run_cli(capsys, ["solve", "c50", "-o", str(out), "--plot", str(png), "--no-progress"])
    assert rc == 0 and f"result          {out}\n" in stdout and "replaced" not in stdout
    rc, stdout, _ = run_cli(capsys, ["solve", "c50", "-o", str(out), "--plot", str(png), "--no-progress"])
    assert rc == 0
    assert f"result          {out} (replaced the previous one)" in stdout
    assert f"routes          {png} (replaced the previous one)" in stdout
    notes = tmp_path / "notes.json"
    notes.write_text('{"mine": true}')
    line = one_line_error(*run_cli(capsys, ["solve", "c50", "-o", str(notes)])[::2])
    assert "exists and is not a result of hyperdvrp" in line
    assert notes.read_text() == '{"mine": true}'
    photo = tmp_path / "photo.png"
    photo.write_bytes(b"\xff\xd8 a jpeg named .png")
    line = one_line_error(*run_cli(capsys, ["solve", "c50", "--plot", str(photo)])[::2])
    assert "exists and is not a .png figure" in line


@pytest.mark.parametrize(
    "plot,needle",
    [
        ("routes", "needs a suffix that names the format, like"),
        ("routes.docx", ".docx is not a figure format"),
        ("/nonexistent-dir/r.png", "does not exist"),
    ],
)
def test_plot_is_checked_before_the_run(capsys, tmp_path, plot, needle):
    started = time.monotonic()
    path = plot if plot.startswith("/") else str(tmp_path / plot)
    line = one_line_error(*run_cli(capsys, ["solve", "c50", "-a", "2mpso", "--plot", path])[::2])
    assert needle in line
    assert time.monotonic() - started < 5  # a 2MPSO run at 10^6 evaluations would take far longer
    assert list(tmp_path.iterdir()) == []


def test_a_plot_in_another_format_is_written_in_it(capsys, tmp_path):
    svg = tmp_path / "r.svg"
    rc, stdout, _ = run_cli(capsys, ["solve", "c50", "--plot", str(svg), "--no-progress"])
    assert rc == 0 and b"<svg" in svg.read_bytes()[:1000]


def test_budget_accepts_integral_floats(capsys):
    rc, out, _ = run_cli(capsys, ["solve", "c50", "--budget", "1e6", "--json"])
    assert rc == 0 and json.loads(out)["config"]["budget"] == 1_000_000


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["solve", "c50", "--seed", "-1"], "seed must be at least 0, got -1"),
        (["solve", "c50", "--seed", "x"], "expected a number"),
        (["solve", "c50", "--budget", "nan"], "budget must be an integer, got nan"),
        (["solve", "c50", "--budget", "1e30"], "is more than the 1e+12 evaluations supported"),
        (["experiment", "run", "--runs", "300000000", "--algorithms", "greedy"], "more than the 100000 one experiment"),
        (["experiment", "run", "--slices", "100000000"], "slices 100000000 is more than the 10000 supported"),
        (["experiment", "run", "--seed-start", "-1"], "seed must be at least 0"),
        (["experiment", "run", "--workers", "0"], "must be at least 1"),
    ],
)
def test_limits_and_bad_values_are_one_line_before_any_work(capsys, tmp_path, argv, needle):
    started = time.monotonic()
    line = one_line_error(*run_cli(capsys, [*argv, *(["--store", str(tmp_path / "s.sqlite")]
                                                      if argv[0] == "experiment" else [])])[::2])
    assert needle in line
    assert time.monotonic() - started < 10
    assert not (tmp_path / "s.sqlite").exists()


def test_routes_prints_every_stop_with_departure_arrival_and_load(capsys):
    rc, out, _ = run_cli(capsys, ["solve", "c50", "--routes", "--no-progress"])
    assert rc == 0
    for header in ("vehicle", "request", "leaves", "arrives", "starts", "load"):
        assert header in out
    from hyperdvrp import solve

    result = solve("c50")
    first = result.schedule.routes[0]
    stop = first.stops[0]
    row = next(line for line in out.splitlines() if f" {stop.request} " in line and f"{stop.arrival:.2f}" in line)
    assert f"{stop.start:.2f}" in row
    assert f"{first.return_time:.2f}" in out
    served = [line for line in out.splitlines() if line.count("│") >= 8 and "depot" not in line
              and line.split("│")[3].strip().isdigit()]
    assert len(served) == 50


def test_control_characters_in_a_name_do_not_reach_the_terminal(capsys, tmp_path):
    p = tmp_path / "esc.vrp"
    p.write_text(shipped_path("c50").read_text().replace("NAME: c50", "NAME: \x1b]0;owned\x07c50"))
    rc, out, err = run_cli(capsys, ["solve", str(p), "--no-progress", "--routes"])
    assert rc == 0 and "\x1b" not in out and "\x07" not in out
    assert "\\x1b]0;owned\\x07c50" in out
    bad = tmp_path / "\x1b[31mred.vrp"
    rc, _, err = run_cli(capsys, ["solve", str(bad)])
    assert rc == 2 and "\x1b" not in err and "\\x1b[31mred.vrp" in err


def test_validate_and_routes_are_in_the_help(capsys):
    with pytest.raises(SystemExit):
        run_cli(capsys, ["solve", "--help"])
    text = capsys.readouterr().out
    assert "--routes" in text
    with pytest.raises(SystemExit):
        run_cli(capsys, ["--help"])
    assert "validate" in capsys.readouterr().out
