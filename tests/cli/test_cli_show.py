"""``solve --html`` and ``show --html``: the replay page from the command line (no browser needed)."""

import json
import re

import pytest

from helpers import one_line_error, run_cli
from hyperdvrp.algorithms import solve


@pytest.fixture(scope="module")
def c50_result(tmp_path_factory):
    path = tmp_path_factory.mktemp("show") / "c50.json"
    path.write_text(json.dumps(solve("c50", "greedy").to_dict()))
    return path


def embedded(html: str) -> dict:
    return json.loads(re.search(r'<script type="application/json" id="day-data">(.*?)</script>', html, re.S).group(1))


def test_show_writes_one_offline_page(c50_result, tmp_path, capsys):
    page = tmp_path / "day.html"
    rc, out, _ = run_cli(capsys, ["show", str(c50_result), "--html", str(page)])
    assert rc == 0 and str(page) in out
    html = page.read_text()
    assert not re.search(r'(src|href)="(https?:)?//', html), "the page must not load anything from the network"
    assert "<style>" in html and "DayView" in html
    data = embedded(html)
    assert data["name"] == "c50" and len(data["requests"]) == 50
    assert sum(len(v["stops"]) for v in data["vehicles"]) == 50


def test_solve_html_is_the_same_page(c50_result, tmp_path, capsys):
    page = tmp_path / "solve.html"
    rc, out, _ = run_cli(capsys, ["solve", "c50", "--html", str(page), "--no-progress"])
    assert rc == 0 and "replay page" in out
    shown = tmp_path / "shown.html"
    run_cli(capsys, ["show", str(c50_result), "--html", str(shown)])
    assert embedded(page.read_text()) == embedded(shown.read_text())


def test_solve_checks_the_html_path_before_the_run(capsys, monkeypatch):
    import hyperdvrp.cli.solve as cli_solve

    monkeypatch.setattr(cli_solve, "solve", lambda *a, **k: pytest.fail("the run started"))
    rc, _, err = run_cli(capsys, ["solve", "c50", "--html", "/nonexistent-dir/day.html"])
    assert "does not exist" in one_line_error(rc, err)


@pytest.mark.parametrize("content,needle", [
    (None, "cannot read"),
    ("{not json", "not JSON"),
    ('{"instance": "c50"}', "not a hyperdvrp result"),
])
def test_show_refuses_what_is_not_a_result(content, needle, tmp_path, capsys):
    path = tmp_path / "r.json"
    if content is not None:
        path.write_text(content)
    rc, _, err = run_cli(capsys, ["show", str(path), "--html", str(tmp_path / "d.html")])
    assert needle in one_line_error(rc, err)


def test_show_against_the_wrong_instance_is_one_line(c50_result, tmp_path, capsys):
    rc, _, err = run_cli(capsys, ["show", str(c50_result), "--instance", "c75", "--html", str(tmp_path / "d.html")])
    assert "pass the instance it was run on" in one_line_error(rc, err)
    data = json.loads(c50_result.read_text())
    data["instance"] = "lost.vrp"
    moved = tmp_path / "moved.json"
    moved.write_text(json.dumps(data))
    rc, _, err = run_cli(capsys, ["show", str(moved), "--html", str(tmp_path / "d.html")])
    assert "--instance" in one_line_error(rc, err)
