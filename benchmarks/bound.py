"""The hindsight bound: the whole day solved as a static VRP, every request known at the start.

    python benchmarks/bound.py --instances c50,c100 --seconds 60
    python benchmarks/bound.py --instances uniform-n1000-s1,clustered-n1000-s1 --seconds 60

PyVRP's HGS (Wouda, Lan & Kool 2024) solves each day for a fixed time with
the day's constraints: the capacity, the service times, and every route back
at the depot by the end of the day (the depot's time window ``[0, T]``); the
availability times are ignored, which is what "in hindsight" means.  It is a
heuristic value, not a proven lower bound: for the benchmarks it is checked
against the best known value of the static counterpart (which has no day
length and no service times, so it may be a little lower).

Integers as in ``algorithms/_hgs.py``: distances times ``--scale``, rounded;
travel and service times rounded up and the end of the day down, so the
solution is feasible in real arithmetic.  The distance printed is the real
(float) length of the routes PyVRP returns.  Each value is written to
``--output`` (CSV, one line per day, time and seed; a day is recognised by a
digest of its data, so a changed generator does not reuse a stale bound);
``--write-docs`` puts every stored bound into the ``bounds`` section of
``docs/scale.md`` (``--no-run --write-docs``: only that), and the 21
benchmarks' dynamic results (the paper's and ours, ``--runs``) against their
bounds into its ``bounds benchmarks`` section: how far above the bound an
algorithm stands on the days the paper was measured on.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import cast

import numpy as np
from _days import load_day
from _docs import markdown_table, replace_section

from hyperdvrp.core import BENCHMARKS, Instance, leg_lengths, paper_table3, static_bks
from hyperdvrp.core.constants import ROUNDING

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUTPUT = ROOT / "benchmarks" / "results" / "bounds.csv"
DOCS = ROOT / "docs" / "scale.md"
RUNS = (ROOT / "docs" / "runs_2mpso.csv", ROOT / "docs" / "runs_memso.csv")
FIELDS = ("instance", "digest", "n", "seconds", "seed", "distance", "vehicles", "static_bks", "above_bks_percent")


def digest(inst: Instance) -> str:
    """A short hash of the day's data: the same day gives the same digest, whatever its file is called."""
    h = hashlib.sha256()
    h.update(np.array([inst.capacity, inst.day_length], dtype=np.float64).tobytes())
    for arr in (inst.coords, inst.demand, inst.service, inst.available):
        h.update(np.ascontiguousarray(arr, dtype=np.float64).tobytes())
    return h.hexdigest()[:16]


def static_problem(inst: Instance, scale: int):
    """PyVRP's ProblemData of the whole day: node ``i`` of the instance is location ``i``."""
    import pyvrp

    n = inst.n_requests
    D = inst.distance_matrix()
    locations = [pyvrp.Location(float(x), float(y)) for x, y in inst.coords]
    end = math.floor(inst.day_length * scale)
    depots = [pyvrp.Depot(0, tw_early=0, tw_late=end)]
    clients = [
        pyvrp.Client(
            i,
            delivery=[int(round(inst.demand[i]))],
            service_duration=math.ceil(inst.service[i] * scale),
        )
        for i in range(1, n + 1)
    ]
    vehicles = [
        pyvrp.VehicleType(
            num_available=n,
            capacity=[int(math.floor(inst.capacity + ROUNDING))],
            tw_early=0,
            tw_late=end,
        )
    ]
    D *= scale
    distance = np.rint(D).astype(np.int64)
    np.ceil(D, out=D)
    duration = D.astype(np.int64)
    del D
    return pyvrp.ProblemData(locations, clients, depots, vehicles, [distance], [duration])  # type: ignore[list-item]


def solve_static(inst: Instance, seconds: float, seed: int = 1, scale: int = 1000) -> tuple[float, list[list[int]]]:
    """The real length and the routes (instance nodes) of PyVRP's best feasible plan in ``seconds``."""
    import pyvrp
    from pyvrp.stop import MaxRuntime

    data = static_problem(inst, scale)
    res = pyvrp.solve(data, MaxRuntime(seconds), seed=seed, display=False, collect_stats=False)
    if not res.best.is_feasible():
        raise SystemExit(f"{inst.name}: PyVRP found no feasible plan in {seconds:g} s; give it more --seconds")
    # a route's activities name clients by their index among the clients: node = index + 1
    routes = [[a.idx + 1 for a in route if a.is_client()] for route in res.best.routes()]
    if sorted(v for r in routes for v in r) != list(range(1, inst.n_requests + 1)):
        raise SystemExit(f"{inst.name}: PyVRP's plan does not visit every request once")
    legs = [np.array([0, *r, 0]) for r in routes if r]
    total = sum(float(leg_lengths(inst.coords, p[:-1], p[1:]).sum()) for p in legs)
    return total, routes


def read_bounds(path: Path) -> list[dict[str, str]]:
    if not path.exists():
        return []
    with path.open(encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


def best_bound(path: Path, inst_digest: str) -> float | None:
    """The smallest stored bound of the day with this digest, or ``None``."""
    values = [float(r["distance"]) for r in read_bounds(path) if r["digest"] == inst_digest]
    return min(values) if values else None


def store_bound(path: Path, row: dict[str, object]) -> None:
    """Write ``row`` into the CSV at ``path``, replacing the line of the same day, time and seed."""
    key = (str(row["digest"]), str(row["seconds"]), str(row["seed"]))
    rows = [r for r in read_bounds(path) if (r["digest"], r["seconds"], r["seed"]) != key]
    rows.append({k: str(row[k]) for k in FIELDS})
    rows.sort(key=lambda r: (r["instance"], float(r["seconds"]), int(r["seed"])))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    with tmp.open("w", encoding="utf-8", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)


def bounds_section(rows: list[dict[str, str]]) -> str:
    """The stored bounds as markdown: the benchmarks next to their static best known, then the other days."""
    order = {name: i for i, name in enumerate(BENCHMARKS)}
    bench = sorted(
        (r for r in rows if r["static_bks"]), key=lambda r: (order.get(r["instance"], len(order)), r["instance"])
    )
    other = [r for r in rows if not r["static_bks"]]
    out = ""
    if bench:
        out += markdown_table(
            ["benchmark", "n", "PyVRP s", "bound", "vehicles", "static best known", "above it"],
            [[r["instance"], r["n"], r["seconds"], r["distance"], r["vehicles"], r["static_bks"],
              f"{float(r['above_bks_percent']):+.2f}%"] for r in bench],
        )  # fmt: skip
    if other:
        out += ("\n" if out else "") + markdown_table(
            ["day", "n", "PyVRP s", "bound", "vehicles"],
            [[r["instance"], r["n"], r["seconds"], r["distance"], r["vehicles"]] for r in other],
        )
    return out


def read_runs(paths: Sequence[Path]) -> dict[tuple[str, str], list[float]]:
    """The distances of the stored runs (``docs/runs_*.csv``) by (instance, algorithm)."""
    out: dict[tuple[str, str], list[float]] = {}
    for path in paths:
        with path.open(encoding="utf-8", newline="") as fh:
            for r in csv.DictReader(fh):
                out.setdefault((r["instance"], r["algorithm"]), []).append(float(r["total_distance"]))
    return out


def benchmark_gaps_section(bounds: list[dict[str, str]], runs: dict[tuple[str, str], list[float]]) -> str:
    """Each benchmark's paper and stored results as percentages above its best stored bound, and their means.

    A mean over the benchmarks weighs every day alike, as the scale tables do.
    """
    best: dict[str, float] = {}
    size: dict[str, str] = {}
    for r in bounds:
        best[r["instance"]] = min(float(r["distance"]), best.get(r["instance"], math.inf))
        size[r["instance"]] = r["n"]
    paper = paper_table3()
    names = [b for b in BENCHMARKS if b in best and (b, "2mpso") in runs and (b, "memso") in runs]
    counts = {len(v) for k, v in runs.items() if k[0] in names}

    def above(value: float, name: str) -> float:
        return 100 * (value / best[name] - 1)

    cols: list[tuple[str, Callable[[str], float]]] = [
        ("2MPSO paper avg", lambda b: above(cast(float, paper[b]["twompso_avg"]), b)),
        ("2MPSO ours mean", lambda b: above(float(np.mean(runs[b, "2mpso"])), b)),
        ("2MPSO ours best", lambda b: above(min(runs[b, "2mpso"]), b)),
        ("MEMSO paper avg", lambda b: above(cast(float, paper[b]["memso_avg"]), b)),
        ("MEMSO ours mean", lambda b: above(float(np.mean(runs[b, "memso"])), b)),
    ]
    table = {name: [f(name) for _, f in cols] for name in names}
    rows = [[b, size[b], f"{best[b]:.2f}", *(f"{v:+.1f}%" for v in table[b])] for b in names]
    means = np.mean([table[b] for b in names], axis=0) if names else []
    rows.append([f"mean of {len(names)}", "", "", *(f"**{v:+.1f}%**" for v in means)])
    runs_note = " or ".join(str(c) for c in sorted(counts))
    return (
        markdown_table(["benchmark", "n", "bound", *(c for c, _ in cols)], rows)
        + f"\nOurs: the stored grid runs ({runs_note} runs per benchmark and algorithm; `docs/runs_2mpso.csv` and "
        "`docs/runs_memso.csv` are at 10^6 evaluations with the published settings); the paper's: its Table 3 "
        "averages.\n"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--instances",
        default="c50,c100",
        help="comma-separated benchmark names, instance files or generated days (uniform-n1000-s1)",
    )
    ap.add_argument("--seconds", type=float, default=60.0, help="PyVRP's time per day")
    ap.add_argument("--seed", type=int, default=1, help="PyVRP's seed")
    ap.add_argument("--scale", type=int, default=1000, help="factor turning distances and times into integers")
    ap.add_argument("--output", type=Path, default=DEFAULT_OUTPUT, help="CSV the bounds are written to")
    ap.add_argument("--docs", type=Path, default=DOCS, help="the page --write-docs writes its section into")
    ap.add_argument(
        "--runs",
        type=Path,
        nargs="+",
        default=list(RUNS),
        help="the stored benchmark runs (CSV with instance, algorithm, total_distance) set against the bounds",
    )
    ap.add_argument(
        "--write-docs",
        action="store_true",
        help="write every stored bound into section 'bounds' of --docs, and the benchmark runs against them into "
        "section 'bounds benchmarks'",
    )
    ap.add_argument("--no-run", action="store_true", help="solve nothing (with --write-docs: only rewrite the section)")
    args = ap.parse_args()
    if not args.no_run:
        run(args)
    if args.write_docs:
        bounds = read_bounds(args.output)
        replace_section(args.docs, "bounds", bounds_section(bounds))
        replace_section(args.docs, "bounds benchmarks", benchmark_gaps_section(bounds, read_runs(args.runs)))


def run(args: argparse.Namespace) -> None:
    bks = static_bks()
    print(f"{'instance':<24} {'n':>5} {'wall s':>7} {'distance':>10} {'vehicles':>8} {'static BKS':>10} {'above':>7}")
    for name in args.instances.split(","):
        inst = load_day(name)
        t = time.perf_counter()
        total, routes = solve_static(inst, args.seconds, args.seed, args.scale)
        wall = time.perf_counter() - t
        ref = bks.get(inst.name)
        above = 100 * (total / ref - 1) if ref else None
        store_bound(
            args.output,
            {
                "instance": inst.name,
                "digest": digest(inst),
                "n": inst.n_requests,
                "seconds": f"{args.seconds:g}",
                "seed": args.seed,
                "distance": f"{total:.2f}",
                "vehicles": len(routes),
                "static_bks": "" if ref is None else f"{ref:.2f}",
                "above_bks_percent": "" if above is None else f"{above:.2f}",
            },
        )
        print(
            f"{inst.name:<24} {inst.n_requests:>5} {wall:>7.1f} {total:>10.2f} {len(routes):>8} "
            f"{'' if ref is None else f'{ref:.2f}':>10} {'' if above is None else f'{above:+.2f}%':>7}"
        )


if __name__ == "__main__":
    main()
