"""Calibrate HGS's per_sqrt so that its wall time per day matches 2MPSO's at the portfolio's budget.

    python benchmarks/hgs_wall_time.py --per-sqrt 4 --days 24 --budget 20000
    python benchmarks/hgs_wall_time.py --arms benchmarks/portfolio_city_hgs.toml --pair 2mpso-city,hgs-750 \\
        --budget 1000000 --days 10

Runs 2MPSO (published settings) and HGS (``iterations=--iterations, per_sqrt=K``), or the two
arms ``--pair`` names of an arms file, on ``--days`` corpus days spread over the sizes (evenly spaced in the default
corpus ordered by size, the smallest and the largest included), the two runs
of a day one after the other so that both see the same load (after one
untimed run of each, which compiles the kernels), and prints per size class
the mean wall time per day of each, their ratio, and HGS's mean iterations
per day.  The iteration count is deterministic; only the wall times depend on
the machine and its load.
"""

from __future__ import annotations

import argparse
import statistics

from hyperdvrp.algorithms import solve
from hyperdvrp.experiments import Arm, default_corpus, read_arms
from hyperdvrp.experiments._corpus import load_day

SIZES = ((0, 100, "< 100"), (100, 150, "100-149"), (150, 250, "150-249"), (250, 10**9, ">= 250"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-sqrt", type=float, default=4.0)
    ap.add_argument("--days", type=int, default=24)
    ap.add_argument("--budget", type=int, default=20_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--iterations", type=int, default=1000, help="HGS's cap on iterations per slice")
    ap.add_argument("--arms", help="an arms file: time two of its arms instead (--per-sqrt and --iterations unused)")
    ap.add_argument("--pair", default="2mpso,hgs", help="the PSO arm and the HGS arm of --arms, comma-separated")
    args = ap.parse_args()
    if args.arms:
        by_name = {a.name: a for a in read_arms(args.arms)}
        pso, hgs = (by_name[name] for name in args.pair.split(","))
    else:
        pso = Arm("2mpso", "2mpso")
        hgs = Arm("hgs", "hgs", params={"iterations": args.iterations, "per_sqrt": args.per_sqrt})
    corpus = sorted(default_corpus(), key=lambda d: (load_day(d.key).n_requests, d.key))
    picks = sorted({round(i * (len(corpus) - 1) / max(args.days - 1, 1)) for i in range(args.days)})
    rows = []
    warm = load_day(corpus[0].key)  # compile the kernels first: the first day's times are not a JIT's
    solve(warm, pso.algorithm, args.seed, config=pso.config(budget=1_000), params=dict(pso.params))
    solve(warm, "hgs", args.seed, params={**hgs.params, "iterations": 10, "per_sqrt": 0})
    for day in (corpus[i] for i in picks):
        inst = load_day(day.key)
        cutoff = day.cutoff if day.family == "variant" else None
        a = solve(inst, pso.algorithm, args.seed, config=pso.config(cutoff=cutoff, budget=args.budget),
                  params=dict(pso.params))  # fmt: skip
        b = solve(inst, "hgs", args.seed, config=hgs.config(cutoff=cutoff, budget=args.budget), params=dict(hgs.params))
        rows.append((inst.n_requests, a.wall_time_s, b.wall_time_s, b.evaluations))
        print(f"{day.key}: n={inst.n_requests} {pso.name} {a.wall_time_s:.2f} s, {hgs.name} {b.wall_time_s:.2f} s "
              f"({b.evaluations} iterations)", flush=True)  # fmt: skip
    what = f"{pso.name} against {hgs.name} ({args.arms})" if args.arms else f"per_sqrt={args.per_sqrt:g}"
    print(f"\n{what}, budget {args.budget:,} (2MPSO's evaluations per day)")
    print("| size | days | 2MPSO mean wall [s] | HGS mean wall [s] | HGS / 2MPSO | HGS iterations per day |")
    print("|---|---:|---:|---:|---:|---:|")
    for lo, hi, label in (*SIZES, (0, 10**9, "all")):
        sel = [r for r in rows if lo <= r[0] < hi]
        if sel:
            wa, wb = statistics.fmean(r[1] for r in sel), statistics.fmean(r[2] for r in sel)
            it = statistics.fmean(r[3] for r in sel)
            print(f"| {label} | {len(sel)} | {wa:.2f} | {wb:.2f} | {wb / wa:.2f} | {it:.0f} |")


if __name__ == "__main__":
    main()
