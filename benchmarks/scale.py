"""Quality at scale: generated 1,000-request days, 2MPSO and MEMSO against rolling-horizon HGS and the bound.

    python benchmarks/scale.py                       # 9 days x 3 algorithms, then docs/scale.md
    python benchmarks/scale.py --budget 10000 --layouts uniform --day-seeds 1 --runs /tmp/smoke.csv --docs ''
    python benchmarks/scale.py --cutoff 0            # the same days with every request known in the morning
    python benchmarks/scale.py --arm 2mpso-city=2mpso:anticipation=1,slices=25,advance=0 --arm memso=memso
    python benchmarks/scale.py --no-run              # only rewrite the tables from the stored runs

The days are ``<layout>-<n>-s<seed>`` of ``benchmarks/_days.py``.  Each day
is run by 2MPSO and MEMSO at ``--budget`` evaluations (their published
settings otherwise; ``--arm`` replaces them by other arms, written as for
``hyperdvrp experiment run --arms``), then by rolling-horizon HGS given the
wall time of the *slowest* of them on that day, so each PSO is compared with an HGS that had
at least its own time: the day's time is split evenly over HGS's slices (each
slice's deadline is its share of the day from the start, so a slice that runs
over is paid for by the next ones).  The hindsight bound of every day is read
from ``--bounds`` (written by ``benchmarks/bound.py``) and computed there if
missing.

Every run is appended to ``--runs`` (CSV) as soon as it ends, and a run that
is already there (same day data, arm, budget, seed, cut-off) is not repeated, so
an interrupted sweep goes on where it stopped.  The tables go to stdout and
into the generated sections of ``--docs``; the prose around them is kept.
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import subprocess
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from _days import LAYOUTS, day_name, load_day
from _docs import markdown_table, replace_section
from bound import DEFAULT_OUTPUT as DEFAULT_BOUNDS
from bound import best_bound, digest, solve_static, store_bound

from hyperdvrp.algorithms import default_config, make_algorithm, solve
from hyperdvrp.core import (
    DaySimulation,
    Instance,
    Result,
    check_schedule,
    instance_request,
    submission_order,
)
from hyperdvrp.experiments import Arm, parse_arm

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_RUNS = ROOT / "benchmarks" / "results" / "scale_runs.csv"
DEFAULT_DOCS = ROOT / "docs" / "scale.md"
PSOS = ("2mpso", "memso")
#: the arms of a sweep without --arm: 2MPSO and MEMSO at their published settings
DEFAULT_ARMS = tuple(Arm(a, a) for a in PSOS)
LABELS = {"2mpso": "2MPSO", "memso": "MEMSO", "hgs": "HGS"}
FIELDS = (
    "day",
    "digest",
    "algorithm",
    "budget",
    "seed",
    "distance",
    "vehicles",
    "rejected",
    "evaluations",
    "wall_s",
    "cpu_s",
    "time_limit_s",
    "commit",
    "cutoff",
    "arm",
)
#: HGS iterations per slice and budget high enough that only the clock stops it
UNBOUNDED = 10**9


def _commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    except OSError:
        return ""
    return out.stdout.strip() if out.returncode == 0 else ""


def _cutoff(cutoff: float | None) -> dict[str, float]:
    """The simulation override of a cut-off; ``None`` keeps the algorithm's published one."""
    return {} if cutoff is None else {"cutoff": cutoff}


def spec(arm: Arm) -> str:
    """What a run's ``arm`` column holds: empty for an algorithm at its published settings under its own name."""
    return "" if arm.name == arm.algorithm and not arm.params and not arm.settings else arm.describe()


def run_pso(inst: Instance, arm: Arm, budget: int, seed: int, cutoff: float | None = None) -> Result:
    """A day with ``arm`` at ``budget`` evaluations, the schedule checked."""
    config = arm.config(budget=budget, cutoff=cutoff)
    return solve(inst, arm.algorithm, seed=seed, config=config, params=dict(arm.params))


def run_timed(inst: Instance, algorithm: str, seconds: float, seed: int, cutoff: float | None = None) -> Result:
    """A day with ``algorithm`` limited only by the clock: ``seconds`` for the whole day, split over its slices."""
    algo = make_algorithm(algorithm, iterations=UNBOUNDED)
    cfg = default_config(algorithm, budget=UNBOUNDED * 1000, **_cutoff(cutoff))
    day = DaySimulation(tuple(inst.coords[0]), inst.capacity, inst.day_length, algo, cfg, seed, inst.name)
    start = time.monotonic()
    for s, ids in enumerate(submission_order(inst, cfg)):
        for r in ids:
            day.submit(instance_request(inst, r))
        day.plan_slice(start + seconds * (s + 1) / cfg.slices)
    result = day.result()
    check_schedule(inst, result.schedule, cfg)
    return result


def read_runs(path: Path) -> list[dict[str, str]]:
    if not path.exists():
        return []
    with path.open(encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


def append_run(path: Path, row: dict[str, object]) -> None:
    new = not path.exists()
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a", encoding="utf-8", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS, lineterminator="\n")
        if new:
            w.writeheader()
        w.writerow(row)


def find_run(
    runs: list[dict[str, str]],
    dig: str,
    algorithm: str,
    budget: int,
    seed: int,
    cutoff: float | None = None,
    arm: str = "",
) -> dict[str, str] | None:
    """The last stored run of that day (by digest), arm name, budget, seed, cut-off and :func:`spec`."""
    want = "" if cutoff is None else f"{cutoff:g}"
    hits = [
        r
        for r in runs
        if r["digest"] == dig
        and r["algorithm"] == algorithm
        and int(r["budget"]) == budget
        and int(r["seed"]) == seed
        and (r.get("cutoff") or "") == want
        and (r.get("arm") or "") == arm
    ]
    return hits[-1] if hits else None


def _row(
    inst: Instance,
    algorithm: str,
    budget: int,
    seed: int,
    r: Result,
    cpu: float,
    limit: float | None,
    cutoff: float | None = None,
    arm: str = "",
) -> dict[str, object]:
    return {
        "day": inst.name,
        "digest": digest(inst),
        "algorithm": algorithm,
        "budget": budget,
        "seed": seed,
        "distance": f"{r.total_distance:.2f}",
        "vehicles": r.vehicles,
        "rejected": len(r.rejected),
        "evaluations": r.evaluations,
        "wall_s": f"{r.wall_time_s:.2f}",
        "cpu_s": f"{cpu:.2f}",
        "time_limit_s": "" if limit is None else f"{limit:.2f}",
        "commit": _commit(),
        "cutoff": "" if cutoff is None else f"{cutoff:g}",
        "arm": arm,
    }


def _pct(value: float, bound: float | None) -> str:
    return "—" if bound is None else f"{100 * (value / bound - 1):+.1f}%"


def render(
    days: list[tuple[str, float | None]], runs: dict[tuple[str, str], dict[str, str]], arms: tuple[str, ...] = PSOS
) -> str:
    """The per-day table and the means, in markdown; ``runs[(day, arm)]`` is a stored run.

    A day missing a run shows a dash; the means are over the days that have
    the run (and a bound, for the percentage), with their count.  An arm is
    shown by its name unless it is one of :data:`LABELS`.
    """
    algorithms = (*arms, "hgs")
    header = ["day", "bound", "algorithm", "distance", "above bound", "wall s", "CPU s", "evaluations", "rejected"]
    rows: list[list[object]] = []
    for day, bound in days:
        for a in algorithms:
            r = runs.get((day, a))
            if r is None:
                rows.append([day, _num(bound), LABELS.get(a, a), "—", "—", "—", "—", "—", "—"])
                continue
            d = float(r["distance"])
            rows.append(
                [day, _num(bound), LABELS.get(a, a), f"{d:,.2f}", _pct(d, bound), r["wall_s"], r["cpu_s"],
                 f"{int(r['evaluations']):,}", r["rejected"]]
            )  # fmt: skip
    means: list[list[object]] = []
    for a in algorithms:
        have = [(runs[(day, a)], bound) for day, bound in days if (day, a) in runs]
        if not have:
            means.append([LABELS.get(a, a), 0, "—", "—", "—", "—", "—", "—"])
            continue
        gaps = [100 * (float(r["distance"]) / b - 1) for r, b in have if b]
        means.append(
            [
                LABELS.get(a, a),
                len(have),
                f"{statistics.mean(float(r['distance']) for r, _ in have):,.2f}",
                f"{statistics.mean(gaps):+.1f}%" if gaps else "—",
                f"{statistics.mean(float(r['wall_s']) for r, _ in have):.1f}",
                f"{statistics.mean(float(r['cpu_s']) for r, _ in have):.1f}",
                f"{statistics.mean(int(r['evaluations']) for r, _ in have):,.0f}",
                sum(int(r["rejected"]) for r, _ in have),
            ]
        )
    mean_header = ["algorithm", "days", "mean distance", "mean above bound", "mean wall s", "mean CPU s",
                   "mean evaluations", "rejected (all days)"]  # fmt: skip
    return (
        markdown_table(header, rows, "lrlrrrrrr")
        + "\n"
        + markdown_table(mean_header, means)
        + "\n'above bound' is 100 (distance / bound - 1) for each day; its mean is the mean of the days' percentages.\n"
    )


def _num(x: float | None) -> str:
    return "—" if x is None else f"{x:,.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="requests per generated day")
    ap.add_argument("--layouts", default=",".join(LAYOUTS), help="comma-separated layouts of the days")
    ap.add_argument("--day-seeds", default="1,2,3", help="comma-separated seeds of the days")
    ap.add_argument("--budget", type=int, default=1_000_000, help="fitness evaluations of each PSO run")
    ap.add_argument("--seed", type=int, default=1, help="seed of the runs")
    ap.add_argument(
        "--cutoff",
        type=float,
        default=None,
        help="cut-off ratio of every run (0: every request known in the morning); default: each algorithm's own",
    )
    ap.add_argument(
        "--arm",
        action="append",
        default=[],
        metavar="NAME=ALGORITHM:KEY=VALUE,...",
        help="an arm to run instead of 2MPSO and MEMSO at their published settings (repeat for several), e.g. "
        "2mpso-city=2mpso:anticipation=1,slices=25,advance=0; HGS gets the slowest arm's wall time",
    )
    ap.add_argument("--bound-seconds", type=float, default=60.0, help="PyVRP's time for a bound not yet stored")
    ap.add_argument("--bounds", type=Path, default=DEFAULT_BOUNDS, help="CSV of the bounds (benchmarks/bound.py)")
    ap.add_argument("--runs", type=Path, default=DEFAULT_RUNS, help="CSV the runs are appended to and resumed from")
    ap.add_argument("--docs", default=str(DEFAULT_DOCS), help="page whose generated sections are rewritten; '' none")
    ap.add_argument("--no-run", action="store_true", help="run nothing; only print and write the tables")
    args = ap.parse_args()
    arms = tuple(parse_arm(a) for a in args.arm) or DEFAULT_ARMS
    names = tuple(a.name for a in arms)
    published = arms == DEFAULT_ARMS
    #: HGS's runs are keyed by the arms whose wall time they had
    hgs_spec = "" if published else "wall time of " + ", ".join(f"{a.name}: {a.describe()}" for a in arms)
    day_names = [
        day_name(layout, args.n, int(s)) for layout in args.layouts.split(",") for s in args.day_seeds.split(",")
    ]
    days = [load_day(name) for name in day_names]
    if not args.no_run:
        solve("c50", "2mpso", seed=0, budget=2_000)  # compile / load the kernel cache before timing
    bounds: list[tuple[str, float | None]] = []
    chosen: dict[tuple[str, str], dict[str, str]] = {}
    for inst in days:
        dig = digest(inst)
        bound = best_bound(args.bounds, dig)
        if bound is None and not args.no_run:
            print(f"{inst.name}: hindsight bound, {args.bound_seconds:g} s of PyVRP", flush=True)
            bound, routes = solve_static(inst, args.bound_seconds)
            store_bound(
                args.bounds,
                {"instance": inst.name, "digest": dig, "n": inst.n_requests, "seconds": f"{args.bound_seconds:g}",
                 "seed": 1, "distance": f"{bound:.2f}", "vehicles": len(routes), "static_bks": "",
                 "above_bks_percent": ""},
            )  # fmt: skip
        bounds.append((inst.name, bound))
        for arm in arms:
            key = (dig, arm.name, args.budget, args.seed, args.cutoff, spec(arm))
            r = find_run(read_runs(args.runs), *key)
            if r is None and not args.no_run:
                cpu = time.process_time()
                res = run_pso(inst, arm, args.budget, args.seed, args.cutoff)
                cpu = time.process_time() - cpu
                append_run(args.runs, _row(inst, arm.name, args.budget, args.seed, res, cpu, None, *key[-2:]))
                print(f"{inst.name}: {arm.name} {res.total_distance:.2f} in {res.wall_time_s:.1f} s", flush=True)
                r = find_run(read_runs(args.runs), *key)
            if r is not None:
                chosen[(inst.name, arm.name)] = r
        key = (dig, "hgs", args.budget, args.seed, args.cutoff, hgs_spec)
        r = find_run(read_runs(args.runs), *key)
        pso_walls = [float(chosen[(inst.name, a)]["wall_s"]) for a in names if (inst.name, a) in chosen]
        if r is None and not args.no_run and len(pso_walls) == len(arms):
            limit = max(pso_walls)
            cpu = time.process_time()
            res = run_timed(inst, "hgs", limit, args.seed, args.cutoff)
            cpu = time.process_time() - cpu
            append_run(args.runs, _row(inst, "hgs", args.budget, args.seed, res, cpu, limit, *key[-2:]))
            print(
                f"{inst.name}: hgs {res.total_distance:.2f} in {res.wall_time_s:.1f} s (given {limit:.1f})", flush=True
            )
            r = find_run(read_runs(args.runs), *key)
        if r is not None:
            chosen[(inst.name, "hgs")] = r
    text = render(bounds, chosen, names)
    print(text)
    if args.docs:
        option = "" if args.cutoff is None else f" --cutoff {args.cutoff:g}"
        option += "".join(f" --arm {a}" for a in args.arm)
        who = (
            "2MPSO and MEMSO"
            if published
            else "the arms " + "; ".join(f"{a.name} = {a.describe()}" for a in arms) + ","
        )
        cut = (
            ""
            if args.cutoff is None
            else f", every run at cut-off {args.cutoff:g} (the requests that arrive after {args.cutoff:g} T are known "
            "at the start of the day)"
        )
        intro = (
            f"`python benchmarks/scale.py --n {args.n} --layouts {args.layouts} --day-seeds {args.day_seeds} "
            f"--budget {args.budget} --seed {args.seed}{option}`: {who} at {args.budget:,} evaluations, "
            "HGS given the wall time of the slowest of them on each day (its 'evaluations' are HGS "
            f"iterations){cut}; "
            "the bound is the best stored in `benchmarks/results/bounds.csv`.\n\n"
        )
        section = f"scale n={args.n} budget={args.budget}" + ("" if args.cutoff is None else f" cutoff={args.cutoff:g}")
        section += "" if published else " arms=" + ",".join(names)
        replace_section(Path(args.docs), section, intro + text)


if __name__ == "__main__":
    main()
