"""``hyperdvrp algorithms``: the registered algorithms, their simulation defaults and parameters."""

from __future__ import annotations

import argparse
import json

from ..algorithms._parameters import parameter_specs
from ..algorithms._registry import ALGORITHMS, algorithm_class
from ..algorithms._solve import default_config


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "algorithms",
        help="list the algorithms, their simulation defaults and their parameters",
        description="List the registered algorithms with the simulation settings each was published "
        "with (time slices, cut-off, advance commitment, dispatch, budget) and every parameter: its "
        "type, its default and what it does. Any parameter can be set with --param NAME=VALUE in "
        "'hyperdvrp solve' and --param ALGORITHM.NAME=VALUE in 'hyperdvrp experiment run'.",
    )
    p.add_argument(
        "names",
        nargs="*",
        metavar="ALGORITHM",
        type=str.lower,
        help=f"algorithms to show, of {', '.join(ALGORITHMS)} (default: all)",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=run)


def describe(name: str) -> dict:
    """One algorithm as data: its summary line, simulation defaults and parameters."""
    cls = algorithm_class(name)
    return {
        "name": name,
        "summary": cls.__doc__.strip().splitlines()[0] if cls.__doc__ else "",
        "simulation": default_config(name).to_dict(),
        "parameters": [
            {"name": s.name, "type": s.type, "default": s.default, "range": s.range, "description": s.description}
            for s in parameter_specs(name)
        ],
    }


def run(args: argparse.Namespace) -> int:
    data = [describe(name) for name in (args.names or ALGORITHMS)]
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    from rich.console import Console
    from rich.table import Table

    console = Console()
    for algo in data:
        sim = " ".join(f"{k}={v}" for k, v in algo["simulation"].items())
        console.print(f"[bold]{algo['name']}[/bold]: {algo['summary']}")
        console.print(f"  simulation defaults: {sim}")
        if not algo["parameters"]:
            console.print("  no parameters\n")
            continue
        table = Table(show_edge=False, pad_edge=False, box=None)
        for col in ("parameter", "type", "default", "range", "what it does"):
            table.add_column(col, overflow="fold")
        for prm in algo["parameters"]:
            table.add_row(prm["name"], prm["type"], str(prm["default"]), prm["range"], prm["description"])
        console.print(table)
        console.print()
    return 0
