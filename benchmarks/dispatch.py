"""Compare dispatch policies and advance-commitment ratios for one algorithm.

    python benchmarks/dispatch.py --algorithm greedy --advance 0,0.02,0.04 --seeds 1

Prints, for every (dispatch, advance) pair, the sum over the 21 benchmarks of
the mean total distance over the seeds, and on how many benchmarks it is the
best pair.  Used to choose each algorithm's default.
"""

from __future__ import annotations

import argparse
import itertools

import numpy as np

from hyperdvrp.algorithms import solve
from hyperdvrp.core import BENCHMARKS


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--algorithm", default="greedy")
    ap.add_argument("--advance", default="0,0.02,0.04")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--budget", type=int, default=None)
    ap.add_argument("--instances", default="all")
    args = ap.parse_args()
    names = BENCHMARKS if args.instances == "all" else args.instances.split(",")
    pairs = list(itertools.product(("early", "late"), [float(a) for a in args.advance.split(",")]))
    table = np.zeros((len(names), len(pairs)))
    for i, name in enumerate(names):
        for j, (dispatch, advance) in enumerate(pairs):
            settings = {"dispatch": dispatch, "advance": advance, "budget": args.budget}
            runs = [solve(name, args.algorithm, seed=s, **settings).total_distance for s in range(1, args.seeds + 1)]
            table[i, j] = np.mean(runs)
    wins = np.bincount(table.argmin(axis=1), minlength=len(pairs))
    print(f"{args.algorithm}: sum over {len(names)} benchmarks of the mean of {args.seeds} seed(s)")
    print(f"{'dispatch':<9}{'advance':>8}{'sum':>12}{'best on':>9}")
    for j, (dispatch, advance) in enumerate(pairs):
        print(f"{dispatch:<9}{advance:>8.2f}{table[:, j].sum():>12.2f}{wins[j]:>9}")


if __name__ == "__main__":
    main()
