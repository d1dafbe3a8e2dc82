"""Throughput of experiment runs: runs per minute at a given budget, with 1 and 2 local workers.

Runs a grid through :func:`hyperdvrp.experiments._runner.run_experiment` into a
throw-away store, exactly as ``hyperdvrp experiment run`` does, so the
figures include what a user pays for: spawning the workers, importing (and
loading the compiled kernels) in each, sending runs out and committing every
result.  The per-run compute time (the runs' own wall time) is shown next to
it, so the overhead is visible: for sub-second runs start-up dominates, for
the paper's 10^6-evaluation runs it vanishes.

Example::

    python benchmarks/throughput.py --algorithm greedy --runs 5
    python benchmarks/throughput.py --algorithm memso --budget 100000 --runs 1 --instances c50,c100
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from hyperdvrp.core import BENCHMARKS
from hyperdvrp.experiments import ResultsStore, plan_grid, run_experiment


def measure(algorithm: str, budget: int | None, runs: int, instances: list[str], workers: int) -> dict:
    """Run the grid once on ``workers`` processes into a fresh store; timings of that."""
    specs = plan_grid(instances, [algorithm], runs, budget=budget)
    with tempfile.TemporaryDirectory() as tmp:
        store = Path(tmp) / "throughput.sqlite"
        t0 = time.perf_counter()
        report = run_experiment(specs, store, workers=workers, progress=False)
        elapsed = time.perf_counter() - t0
        if report.failures:
            raise SystemExit(f"{len(report.failures)} runs failed, first: {report.failures[0][1]}")
        with ResultsStore(store) as db:
            run_times = [r.wall_time_s for r in db.runs()]
    return {
        "workers": workers,
        "runs": len(specs),
        "budget": specs[0].config.budget,
        "elapsed_s": elapsed,
        "runs_per_min": 60.0 * len(specs) / elapsed,
        "mean_run_s": statistics.fmean(run_times),
        "compute_runs_per_min": 60.0 * len(specs) / sum(run_times) * workers,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--algorithm", default="greedy", help="registry name (default: greedy)")
    parser.add_argument("--budget", type=int, help="evaluations per run (default: the algorithm's)")
    parser.add_argument("--runs", type=int, default=5, help="runs per instance (default: 5)")
    parser.add_argument("--instances", default="all", help="comma-separated benchmarks (default: all 21)")
    parser.add_argument("--workers", default="1,2", help="worker counts to compare (default: 1,2)")
    args = parser.parse_args()
    instances = list(BENCHMARKS) if args.instances == "all" else args.instances.split(",")
    counts = [int(w) for w in args.workers.split(",")]

    results = [measure(args.algorithm, args.budget, args.runs, instances, w) for w in counts]
    base = results[0]["runs_per_min"]
    print(f"{args.algorithm}, budget {results[0]['budget']}, {results[0]['runs']} runs "
          f"on {len(instances)} instances")
    print(f"{'workers':>7} {'elapsed [s]':>11} {'runs/min':>9} {'speed-up':>8} "
          f"{'mean run [s]':>12} {'runs/min, compute only':>22}")
    for r in results:
        print(f"{r['workers']:>7} {r['elapsed_s']:>11.2f} {r['runs_per_min']:>9.0f} "
              f"{r['runs_per_min'] / base:>8.2f} {r['mean_run_s']:>12.4f} {r['compute_runs_per_min']:>22.0f}")


if __name__ == "__main__":
    main()
