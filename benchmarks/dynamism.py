"""The degree-of-dynamism experiment: cut-offs 0.5 ... 0.9, four algorithms, 10 seeds at 10^6.

    python benchmarks/dynamism.py --store dynamism.sqlite            # run what is missing, write docs/
    python benchmarks/dynamism.py --store dynamism.sqlite --no-run   # only write docs/dynamism.md/.png

The runs go through the experiment runner (resumable, one worker per core);
each cut-off is its own configuration in the store.
"""

from __future__ import annotations

import argparse

from hyperdvrp.experiments import CUTOFFS, dynamism_cells, plan_grid, run_experiment, write_dynamism

#: the subset of the benchmarks: one of each family, small to mid-sized (the 21 would take ~5 h on 2 cores)
INSTANCES = ("c50", "c100", "f71", "tai75a")
ALGORITHMS = ("greedy", "2mpso", "memso", "hgs")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", default="dynamism.sqlite")
    ap.add_argument("--instances", default=",".join(INSTANCES))
    ap.add_argument("--algorithms", default=",".join(ALGORITHMS))
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--budget", type=int, default=1_000_000)
    ap.add_argument("--out", default="docs")
    ap.add_argument("--no-run", action="store_true", help="only tabulate what the store holds")
    args = ap.parse_args()
    if not args.no_run:
        for cutoff in CUTOFFS:
            specs = plan_grid(args.instances.split(","), args.algorithms.split(","), args.runs,
                              budget=args.budget, cutoff=cutoff)
            report = run_experiment(specs, args.store)
            print(f"cut-off {cutoff}: {report}")
    for path in write_dynamism(dynamism_cells(args.store, budget=args.budget), args.out):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
