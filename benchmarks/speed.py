"""Speed of the algorithms: µs per fitness evaluation, wall time and peak memory of one run.

    python benchmarks/speed.py                                # generated days, n = 100 .. 2,000
    python benchmarks/speed.py --sizes 100,250,500,1000 --budget 100000 --layout clustered
    python benchmarks/speed.py --sizes 5000 --budget 10000    # the memory line of docs/scale.md
    python benchmarks/speed.py --instances c50,c100,c199 --budget 1000000  # benchmarks only
    python benchmarks/speed.py --sizes 5000 --budget 5000 --algorithms '' --arm 2mpso-city=2mpso:anticipation=1

µs per evaluation is the run's CPU time (the child's, single-threaded)
over its evaluations, so it holds on a loaded machine, where the wall time
does not.  Each (algorithm, day) runs once, on one core (``NUMBA_NUM_THREADS=1``), in a
fresh child process that first runs a small warm-up day (the numba kernels
are compiled or loaded from their cache there, not in the timed run), so the
peak resident memory printed is that run's own (the child's ``ru_maxrss``;
the warm-up's, a few dozen MB of interpreter and compiled code, is printed as
the base).  The generated days are ``<layout>-<n>-s<day seed>`` of
``benchmarks/_days.py``.  Below the table: the exponent ``k`` of
µs/evaluation ~ n^k, fitted by least squares on log-log, over n = 100 to
1,000 and over all sizes.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import subprocess
import sys

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from pathlib import Path

from _days import day_name, load_day
from _docs import markdown_table, replace_section

DOCS = Path(__file__).resolve().parents[1] / "docs" / "scale.md"
DEFAULT_SIZES = "100,250,500,1000,2000"
#: where the exponent is fitted "from 100 to 1,000"
SMALL_RANGE = (100, 1000)


def fit_exponent(ns: list[int], values: list[float]) -> float | None:
    """Slope of log(value) against log(n) by least squares, or ``None`` with fewer than two sizes."""
    points = [(math.log(n), math.log(v)) for n, v in zip(ns, values, strict=True) if v > 0]
    if len({x for x, _ in points}) < 2:
        return None
    mx = sum(x for x, _ in points) / len(points)
    my = sum(y for _, y in points) / len(points)
    sxx = sum((x - mx) ** 2 for x, _ in points)
    sxy = sum((x - mx) * (y - my) for x, y in points)
    return sxy / sxx


def run_child(spec: dict) -> dict:
    """One timed run in this process (the child): the figures as a dict."""
    import resource
    import time

    from hyperdvrp.algorithms import solve
    from hyperdvrp.experiments import parse_arm

    arm = parse_arm(spec["arm"] if "arm" in spec else f"{spec['algorithm']}={spec['algorithm']}")
    params = dict(arm.params)
    solve("c50", arm.algorithm, seed=0, config=arm.config(budget=2_000), params=params)  # compile / load the kernels
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    inst = load_day(spec["day"])
    t, c = time.perf_counter(), time.process_time()
    r = solve(inst, arm.algorithm, seed=spec["seed"], config=arm.config(budget=spec["budget"]), params=params)
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return {
        "n": inst.n_requests,
        "evaluations": r.evaluations,
        "wall_s": wall,
        "cpu_s": cpu,
        "distance": r.total_distance,
        "rejected": len(r.rejected),
        "base_mb": base / 1024,
        "peak_mb": peak / 1024,
    }


def measure(algorithm: str, day: str, budget: int, seed: int, arm: str | None = None) -> dict:
    """Run one (algorithm, day) in a fresh process, or the arm ``NAME=ALGORITHM:KEY=VALUE,...``; its figures."""
    spec = {"algorithm": algorithm, "day": day, "budget": budget, "seed": seed} | ({"arm": arm} if arm else {})
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    out = subprocess.run(
        [sys.executable, __file__, "--child", json.dumps(spec)], env=env, capture_output=True, text=True
    )
    if out.returncode != 0:
        raise SystemExit(f"{algorithm} on {day} failed:\n{out.stderr.strip()}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--algorithms", default="2mpso,memso", help="comma-separated registry names ('' for none)")
    ap.add_argument(
        "--arm",
        action="append",
        default=[],
        metavar="NAME=ALGORITHM:KEY=VALUE,...",
        help="also run this arm (its parameters and simulation settings; repeatable), shown by its name",
    )
    ap.add_argument(
        "--sizes",
        default=None,
        help="requests of the generated days (default 100,250,500,1000,2000, none when --instances is given)",
    )
    ap.add_argument("--layout", default="uniform", choices=("uniform", "clustered", "mixed"))
    ap.add_argument("--day-seed", type=int, default=1, help="seed of the generated days")
    ap.add_argument("--instances", default="", help="also these benchmarks or files (comma-separated)")
    ap.add_argument("--budget", type=int, default=1_000_000, help="fitness evaluations of each run")
    ap.add_argument("--seed", type=int, default=1, help="seed of the runs")
    ap.add_argument(
        "--docs-section",
        help="also write the table as section 'speed NAME' of --docs (e.g. before, after, memory)",
    )
    ap.add_argument("--docs", type=Path, default=DOCS, help="the page --docs-section writes into")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(run_child(json.loads(args.child))))
        return
    if args.sizes is None:
        args.sizes = "" if args.instances else DEFAULT_SIZES
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    days = [day_name(args.layout, n, args.day_seed) for n in sizes]
    extra = [s for s in args.instances.split(",") if s.strip()]
    print(
        f"{'algorithm':<8} {'day':<20} {'n':>5} {'budget':>9} {'evals':>9} {'wall s':>8} {'cpu s':>8} "
        f"{'µs/eval':>8} {'distance':>10} {'rej':>4} {'base MB':>8} {'peak MB':>8}",
        flush=True,
    )
    table: list[list[object]] = []
    fits: list[str] = []
    runners = [(a, None) for a in args.algorithms.split(",") if a.strip()]
    runners += [(a.partition("=")[0].strip(), a) for a in args.arm]
    for algorithm, arm in runners:
        per_size: dict[int, float] = {}
        for day in extra + days:
            m = measure(algorithm, day, args.budget, args.seed, arm)
            us = 1e6 * m["cpu_s"] / m["evaluations"] if m["evaluations"] else float("nan")
            if day in days:
                per_size[m["n"]] = us
            print(
                f"{algorithm:<8} {day:<20} {m['n']:>5} {args.budget:>9} {m['evaluations']:>9} {m['wall_s']:>8.2f} "
                f"{m['cpu_s']:>8.2f} {us:>8.1f} {m['distance']:>10.2f} {m['rejected']:>4} "
                f"{m['base_mb']:>8.0f} {m['peak_mb']:>8.0f}",
                flush=True,
            )
            table.append(
                [
                    algorithm,
                    day,
                    f"{m['n']:,}",
                    f"{m['evaluations']:,}",
                    f"{m['wall_s']:.2f}",
                    f"{m['cpu_s']:.2f}",
                    f"{us:.1f}" if m["evaluations"] else "—",
                    f"{m['distance']:.2f}",
                    m["rejected"],
                    f"{m['base_mb']:.0f}",
                    f"{m['peak_mb']:.0f}",
                ]
            )
        small = {n: v for n, v in per_size.items() if SMALL_RANGE[0] <= n <= SMALL_RANGE[1]}
        k_small = fit_exponent(list(small), list(small.values()))
        k_all = fit_exponent(list(per_size), list(per_size.values()))
        if k_all is not None:
            shown = "n/a" if k_small is None else f"{k_small:.2f}"
            fits.append(
                f"{algorithm}: µs/evaluation ~ n^k with k = {shown} for n = {SMALL_RANGE[0]}..{SMALL_RANGE[1]}, "
                f"k = {k_all:.2f} over n = {min(per_size)}..{max(per_size)}"
            )
            print(fits[-1], flush=True)
    if args.docs_section:
        header = [
            "algorithm",
            "day",
            "n",
            "evaluations",
            "wall s",
            "CPU s",
            "µs/evaluation (CPU)",
            "distance",
            "rejected",
            "base RSS MB",
            "peak RSS MB",
        ]
        body = (
            f"`python benchmarks/speed.py {shlex.join(sys.argv[1:])}` (budget {args.budget:,}, seed {args.seed}; "
            "base RSS: the child after the warm-up, before the day is made):\n\n"
            + markdown_table(header, table, "llrrrrrrrrr")
            + "".join(f"\n- {f}" for f in fits)
        )
        replace_section(args.docs, f"speed {args.docs_section}", body)


if __name__ == "__main__":
    main()
