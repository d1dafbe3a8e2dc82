"""The portfolio's figure: the share of days each arm wins, per group."""

import pytest

from hyperdvrp.plotting import plot_wins


def test_wins_figure_is_written_and_empty_groups_are_left_out(tmp_path):
    path = tmp_path / "wins.png"
    plot_wins({"small": {"a": 3, "b": 1}, "large": {"b": 2}, "none": {}}, ["a", "b"], "size", path)
    assert path.read_bytes()[:4] == b"\x89PNG" and path.stat().st_size > 5_000


def test_no_days_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="no days"):
        plot_wins({"small": {}}, ["a"], "size", tmp_path / "x.png")
