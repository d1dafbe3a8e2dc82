"""Speed of the algorithms: fitness evaluations per second and wall time of one run.

    python benchmarks/speed.py --algorithms 2mpso,memso --instances c50,c100,c199 --budget 1000000

Runs each (algorithm, instance) once on one core, after a warm-up run that
compiles the numba kernels (and fills their cache), and prints a table.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from hyperdvrp.algorithms import solve  # noqa: E402
from hyperdvrp.core import BENCHMARKS  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--algorithms", default="2mpso,memso")
    ap.add_argument("--instances", default="c50,c100,c199", help="comma-separated names, or all")
    ap.add_argument("--budget", type=int, default=1_000_000)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    print(f"{'algorithm':<8} {'instance':<8} {'budget':>9} {'evals':>9} {'wall s':>8} {'evals/s':>10} {'distance':>10}")
    for algorithm in args.algorithms.split(","):
        solve("c50", algorithm, seed=0, budget=2_000)  # compile / load the kernel cache
        names = BENCHMARKS if args.instances == "all" else args.instances.split(",")
        for name in names:
            t = time.perf_counter()
            r = solve(name, algorithm, seed=args.seed, budget=args.budget)
            wall = time.perf_counter() - t
            print(
                f"{algorithm:<8} {name:<8} {args.budget:>9} {r.evaluations:>9} {wall:>8.2f} "
                f"{r.evaluations / wall if r.evaluations else 0:>10.0f} {r.total_distance:>10.2f}"
            )


if __name__ == "__main__":
    main()
