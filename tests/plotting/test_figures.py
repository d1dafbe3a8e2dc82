"""Every figure draws from the data its caller computes, and writes a PNG."""

from __future__ import annotations

import pytest

import hyperdvrp
from helpers import record
from hyperdvrp.experiments import DynamismCell, gap_series
from hyperdvrp.plotting import plot_dynamism, plot_gains, plot_gaps, plot_predictions, plot_routes

ROWS = [
    {"instance": "c50", "ratio": 0.97, "prediction": 0.98, "significant": True, "gain": 1.2, "paper_gain": 0.8},
    {"instance": "f71", "ratio": 1.04, "prediction": 0.99, "significant": False, "gain": -0.5, "paper_gain": None},
]


def _is_png(path) -> bool:
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_routes(tmp_path):
    inst = hyperdvrp.load_instance("c50")
    result = hyperdvrp.solve(inst, "greedy")
    ax = plot_routes(inst, result.schedule, result.config)
    ax.figure.savefig(tmp_path / "routes.png")
    assert _is_png(tmp_path / "routes.png")


def test_gaps_from_a_stores_runs(tmp_path):
    runs = [record(seed=s, total=600.0 + s) for s in (1, 2)] + [record(algorithm="2mpso", total=590.0)]
    instances, gaps = gap_series(runs)
    assert instances == ["c50"] and list(gaps) == ["2mpso", "memso"]
    plot_gaps(instances, gaps, tmp_path / "gaps.png")
    assert _is_png(tmp_path / "gaps.png")


def test_gaps_need_an_instance_with_a_bound():
    with pytest.raises(ValueError, match="static best-known value"):
        gap_series([record(instance="/tmp/mine.vrp")])


@pytest.mark.parametrize("plot", [plot_predictions, plot_gains])
def test_leave_one_out_figures(tmp_path, plot):
    plot(ROWS, tmp_path / "loo.png")
    assert _is_png(tmp_path / "loo.png")


def test_dynamism():
    cells = [DynamismCell("c50", alg, k, (600.0 + k, 610.0), (0, 1)) for alg in ("greedy", "memso") for k in (0.5, 0.7)]
    fig = plot_dynamism(cells)
    assert fig.axes
