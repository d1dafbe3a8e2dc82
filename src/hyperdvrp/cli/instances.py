"""``hyperdvrp instances``: the shipped benchmarks and their facts."""

from __future__ import annotations

import argparse
import json

from ..core._instance import BENCHMARKS, load_instance
from ..core._reference import static_bks
from ..core._simulation import known_at_start


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "instances",
        help="list the shipped benchmarks",
        description="List the 21 shipped Kilby/Montemanni benchmarks: number of requests n, vehicle "
        "capacity, working-day length T, service time, requests known at the start "
        "(a_i > 0.5 T or a_i = 0) and the static best-known value (a lower bound).",
    )
    p.add_argument("--json", action="store_true", help="print a JSON list instead of a table")
    p.set_defaults(func=run)


def rows() -> list[dict]:
    bks = static_bks()
    out = []
    for name in BENCHMARKS:
        inst = load_instance(name)
        out.append(
            {
                "name": name,
                "n": inst.n_requests,
                "capacity": float(inst.capacity),
                "T": float(inst.day_length),
                "service": float(inst.service[1:].mean()),
                "known_at_start": int(known_at_start(inst).sum()),
                "static_bks": bks[name],
            }
        )
    return out


def run(args: argparse.Namespace) -> int:
    data = rows()
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    from rich.console import Console
    from rich.table import Table

    table = Table(title="Shipped benchmarks")
    for col, label in [
        ("name", "name"),
        ("n", "n"),
        ("capacity", "capacity"),
        ("T", "T"),
        ("service", "service"),
        ("known_at_start", "known at start"),
        ("static_bks", "static BKS"),
    ]:
        table.add_column(label, justify="left" if col == "name" else "right")
    for r in data:
        table.add_row(
            r["name"],
            str(r["n"]),
            f"{r['capacity']:g}",
            f"{r['T']:g}",
            f"{r['service']:g}",
            str(r["known_at_start"]),
            f"{r['static_bks']:.2f}",
        )
    Console().print(table)
    return 0
