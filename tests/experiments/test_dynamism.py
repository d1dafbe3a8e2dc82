"""The degree-of-dynamism tables, from a small real store (greedy on c50 at two cut-offs)."""

from __future__ import annotations

from hyperdvrp.algorithms import solve
from hyperdvrp.experiments import dynamism_cells, dynamism_table, plan_grid, run_experiment, write_dynamism


def test_cells_tables_and_figure_from_a_store(tmp_path):
    store = tmp_path / "d.sqlite"
    for cutoff in (0.5, 0.9):
        run_experiment(plan_grid(["c50"], ["greedy"], 2, budget=0, cutoff=cutoff), store, workers=1, progress=False)
    cells = dynamism_cells(store)
    assert [(c.instance, c.algorithm, c.cutoff, len(c.distances)) for c in cells] == [
        ("c50", "greedy", 0.5, 2),
        ("c50", "greedy", 0.9, 2),
    ]
    late = solve("c50", "greedy", 1, budget=0, cutoff=0.9)
    assert cells[1].mean == late.total_distance and cells[1].mean_rejected == len(late.rejected) > 0
    assert cells[0].mean_rejected == 0
    table = dynamism_table(cells)
    assert (
        f"| c50 | greedy | 2 | {cells[0].mean:.2f} (0.0) | {late.total_distance:.2f} ({len(late.rejected):.1f}) |"
        in table
    )
    md, png = write_dynamism(cells, tmp_path / "docs")
    assert "## Sum of the mean distances" in md.read_text() and png.stat().st_size > 10_000
