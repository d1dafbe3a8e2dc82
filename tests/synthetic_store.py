"""Results stores filled with made-up runs, so that tests need not solve 21 x 2 x 20 days.

Each instance gets runs of MEMSO and 2MPSO around the paper's Table 3
averages (``avg - spread, avg, avg + spread``, spread 1% of the average), as
proper :class:`~hyperdvrp.experiments._store.RunRecord` rows of the published
configurations at the budget: exactly what ``experiment run`` would store,
minus the schedules' content.
"""

from __future__ import annotations

from pathlib import Path

from hyperdvrp import __version__
from hyperdvrp.experiments import published_spec
from hyperdvrp.core import paper_table3
from hyperdvrp.experiments import ResultsStore, RunRecord

PREFIX = {"memso": "memso", "2mpso": "twompso"}


def records(instance: str, algorithm: str, runs: list[float], budget: int, seed_start: int = 1) -> list[RunRecord]:
    """Records of ``algorithm`` on ``instance`` with these totals, at the published settings."""
    spec = published_spec(instance, algorithm, seed_start, budget)
    return [
        RunRecord(
            instance=instance, algorithm=algorithm, config_hash=spec.config_hash, seed=seed_start + k,
            simulation=spec.config.to_dict(), params=spec.params, total_distance=total, vehicles=1,
            evaluations=budget, wall_time_s=0.01, routes=[], version=__version__,
            started_at="2024-01-01T00:00:00.000+00:00", finished_at="2024-01-01T00:00:01.000+00:00",
            host="test",
        )
        for k, total in enumerate(runs)
    ]


def paper_like_runs(instance: str, algorithm: str, n: int = 3) -> list[float]:
    """``n`` totals centred on the paper's average, 1% apart: the mean is the paper's."""
    avg = paper_table3()[instance][f"{PREFIX[algorithm]}_avg"]
    half = (n - 1) / 2
    return [avg * (1 + 0.01 * (k - half)) for k in range(n)]


def fill(path: Path, instances, budget: int = 10**6, algorithms=("memso", "2mpso")) -> Path:
    """A store at ``path`` with paper-like runs of ``algorithms`` on ``instances``."""
    with ResultsStore(path) as store:
        for inst in instances:
            for alg in algorithms:
                for rec in records(inst, alg, paper_like_runs(inst, alg), budget):
                    store.add(rec)
    return path
