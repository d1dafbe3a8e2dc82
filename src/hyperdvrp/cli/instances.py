"""``hyperdvrp instances``: the shipped benchmarks and their facts; ``instances generate``: new days."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..core._errors import HyperdvrpError, printable
from ..core._generate import (
    DEFAULT_CAPACITY,
    DEFAULT_DAY_LENGTH,
    DEFAULT_DYNAMISM,
    DEMANDS,
    DEPOTS,
    LAYOUTS,
    generate_day,
    static_to_day,
)
from ..core._instance import BENCHMARKS, Instance, load_instance, max_visits
from ..core._reference import static_bks
from ..core._simulation import known_at_start
from ..core._write import format_instance
from .common import Outputs, seed_arg, write_text


class GenerateOptionError(HyperdvrpError):
    """Options of ``instances generate`` that do not go together."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "instances",
        help="list the shipped benchmarks; 'instances generate' writes new days",
        description="List the 21 shipped Kilby/Montemanni benchmarks: number of requests n, vehicle "
        "capacity, working-day length T, service time, requests known at the start "
        "(a_i > 0.5 T or a_i = 0) and the static best-known value (a lower bound). "
        "'hyperdvrp instances generate' writes a new day of any size by the benchmarks' recipe.",
    )
    p.add_argument("--json", action="store_true", help="print a JSON list instead of a table")
    p.set_defaults(func=run)
    sub = p.add_subparsers(dest="instances_command", metavar="ACTION")
    _register_generate(sub)


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def _register_generate(sub: argparse._SubParsersAction) -> None:
    g = sub.add_parser(
        "generate",
        help="write a new dynamic day: generated from a seed, or made from a static CVRPLIB instance",
        description=(
            "Write a dynamic day in the Kilby format, made by the recipe of the benchmarks (docs/generator.md): "
            "locations on the grid [0, 1000]^2 around a central depot, demands 1..40, one service time, "
            "availability times before the cut-off 0.5 T for the requests revealed during the day and after it "
            "for those known in the morning. The same options give the same file, byte for byte. With --from, "
            "the requests are those of a static CVRPLIB instance, given availability times and a day."
        ),
    )
    g.add_argument(
        "--n",
        type=int,
        metavar="N",
        help=f"number of requests, 1 to {max_visits()} (required unless --from)",
    )
    g.add_argument(
        "--layout",
        choices=LAYOUTS,
        help="where the customers are: uniform over the grid, clustered around 3 to 8 seeds, or mixed "
        "(half each; Solomon's R, C, RC) (default: uniform)",
    )
    g.add_argument(
        "--depot",
        choices=DEPOTS,
        help="where the depot is: the grid's centre, its corner (0, 0), or uniform on it (Uchoa et al.'s C, E, R) "
        "(default: central)",
    )
    g.add_argument(
        "--demands",
        choices=DEMANDS,
        help="the demands: uniform in 1..40; every one 1 (capacity counts stops); 70-95%% in 1..10 and the others "
        "in 50..100; or 51..100 in two opposite quadrants and 1..50 in the others (default: 1-40)",
    )
    g.add_argument("--seed", type=seed_arg, default=0, help="the day's random seed (default 0)")
    g.add_argument(
        "--capacity",
        type=_number,
        metavar="K",
        help=f"vehicle capacity in mean demands: Q = round(K x the mean demand), a vehicle holds about K "
        f"requests (default {DEFAULT_CAPACITY:g}; the benchmarks have 7.7 to 20.3)",
    )
    g.add_argument(
        "--day-length",
        type=_number,
        metavar="L",
        help=f"the day T = floor(L x R), R the distance from the depot to its farthest request (default "
        f"{DEFAULT_DAY_LENGTH:g}, as in every benchmark; with --from: the file's DISTANCE if it has one, else "
        f"{DEFAULT_DAY_LENGTH:g})",
    )
    g.add_argument(
        "--dynamism",
        type=_number,
        metavar="D",
        default=DEFAULT_DYNAMISM,
        help=f"share of the requests revealed during the day (before the cut-off 0.5 T): exactly round(D x N) "
        f"of them; the others are known in the morning (default {DEFAULT_DYNAMISM:g}; the benchmarks have "
        "0.37 to 0.59)",
    )
    g.add_argument("--name", help="the instance's name (default: <layout>-n<N>-s<seed>, or the CVRPLIB NAME)")
    g.add_argument(
        "--from",
        dest="source",
        metavar="FILE",
        help="a static CVRPLIB instance (read with vrplib): its customers, depot, demands, capacity and service "
        "times become the day's; --n, --layout, --depot, --demands and --capacity do not apply",
    )
    g.add_argument(
        "--output",
        "-o",
        metavar="FILE",
        help="the file to write; an existing file is replaced only if it is a Kilby-format instance "
        "(default: <name>.vrp, or <CVRPLIB file name>D.vrp with --from)",
    )
    g.set_defaults(func=run_generate)


def _day(args: argparse.Namespace) -> tuple[Instance, list[str]]:
    """The day the options ask for, and the comment lines that say how it was made."""
    if args.source is not None:
        given = [
            opt
            for opt, v in (
                ("--n", args.n),
                ("--layout", args.layout),
                ("--depot", args.depot),
                ("--demands", args.demands),
                ("--capacity", args.capacity),
            )
            if v is not None
        ]
        if given:
            raise GenerateOptionError(
                f"instances generate: {', '.join(given)} cannot go with --from: the requests and the capacity "
                "are the file's"
            )
        day = static_to_day(args.source, seed=args.seed, day_length=args.day_length, dynamism=args.dynamism)
        if args.name is not None:
            day = _renamed(day, args.name)
        how = (
            f"made from the CVRPLIB instance {Path(args.source).name} by hyperdvrp instances generate "
            f"--seed {args.seed} --dynamism {args.dynamism:g}"
            + (f" --day-length {args.day_length:g}" if args.day_length is not None else "")
        )
        return day, [how]
    if args.n is None:
        raise GenerateOptionError("instances generate: give --n N (the number of requests) or --from FILE")
    layout = args.layout or "uniform"
    depot, demands = args.depot or DEPOTS[0], args.demands or DEMANDS[0]
    capacity = DEFAULT_CAPACITY if args.capacity is None else args.capacity
    day_length = DEFAULT_DAY_LENGTH if args.day_length is None else args.day_length
    day = generate_day(
        args.n,
        layout=layout,
        seed=args.seed,
        capacity=capacity,
        day_length=day_length,
        dynamism=args.dynamism,
        depot=depot,
        demands=demands,
        name=args.name,
    )
    how = (
        f"generated by hyperdvrp instances generate --n {args.n} --layout {layout} --depot {depot} "
        f"--demands {demands} --seed {args.seed} "
        f"--capacity {capacity:g} --day-length {day_length:g} --dynamism {args.dynamism:g}"
    )
    return day, [how]


def _renamed(day: Instance, name: str) -> Instance:
    return Instance(
        name=name,
        capacity=day.capacity,
        day_length=day.day_length,
        coords=day.coords,
        demand=day.demand,
        service=day.service,
        available=day.available,
        source=day.source,
    )


def run_generate(args: argparse.Namespace) -> int:
    outputs = Outputs([args.source])
    if args.output is not None:
        outputs.instance("--output", args.output)  # checked before any work
    day, comments = _day(args)
    default = f"{Path(args.source).stem}D.vrp" if args.source is not None else f"{day.name}.vrp"
    out = outputs.outputs[0] if outputs.outputs else outputs.instance("--output", default)
    assert out is not None
    write_text(out, format_instance(day, tuple(comments)))
    revealed = int((~known_at_start(day))[1:].sum())
    print(
        f"{printable(day.name)}: {day.n_requests} requests ({revealed} revealed during the day), capacity "
        f"{day.capacity:g}, day [0, {day.day_length:g}], service {day.service[1]:g}"
    )
    print(out.line("instance"))
    return 0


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
