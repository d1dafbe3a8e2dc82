"""``hyperdvrp solve``: one simulated day of one instance with one algorithm."""

from __future__ import annotations

import argparse
import json
import math
import sys

from ..algorithms._parameters import parse_params
from ..algorithms._registry import ALGORITHMS
from ..algorithms._solve import default_config, solve
from ..core._errors import printable
from ..core._instance import Instance, load_instance, resolve_instance
from ..core._simulation import Result, SimulationConfig
from ..core._validate import InfeasibleScheduleError
from .common import Outputs, add_simulation_options, progress_bar, save_figure, simulation_overrides, write_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "solve",
        help="solve one instance and print, save and draw the plan",
        description="Simulate one working day of INSTANCE: requests are revealed slice by slice, the "
        "algorithm re-plans at every time slice, planned stops are committed as vehicles must leave "
        "for them. Prints total distance, vehicles used, evaluations and wall time (with --routes, "
        "every vehicle's stops). The executed schedule is checked by an independent validator; an "
        "infeasible one is reported, never returned.",
    )
    p.add_argument(
        "instance",
        help="a shipped benchmark name (c50, tai75a, ...; see 'hyperdvrp instances'; "
        "benchmark:c50 if a file of that name is in the folder) or a .vrp file "
        "(docs/format.md)",
    )
    p.add_argument(
        "--algorithm",
        "-a",
        default="greedy",
        choices=sorted(ALGORITHMS),
        type=str.lower,
        help="optimizer used at every time slice (default greedy)",
    )
    p.add_argument(
        "--param",
        "-p",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set a parameter of the algorithm, e.g. --param particles=40 (repeatable; "
        "'hyperdvrp algorithms' lists them with their defaults)",
    )
    add_simulation_options(p)
    p.add_argument(
        "--output",
        "-o",
        metavar="FILE.json",
        help="write the result and schedule as JSON (replaces only an earlier result, never an input)",
    )
    p.add_argument(
        "--plot",
        metavar="FILE.png",
        help="draw the routes (customers coloured by reveal time); the suffix names the format (.png, .pdf, .svg, ...)",
    )
    p.add_argument(
        "--html",
        metavar="FILE.html",
        help="write one self-contained page that replays the day in a browser (slider, play)",
    )
    p.add_argument(
        "--routes",
        action="store_true",
        help="also print every vehicle's stops: when it leaves for each, arrives, starts serving, and its load",
    )
    p.add_argument(
        "--json", action="store_true", help="print the JSON result on standard output instead of the summary"
    )
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar over the time slices")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    kind, source = resolve_instance(args.instance)
    outputs = Outputs([source])
    output = outputs.result("--output", args.output)
    plot = outputs.figure("--plot", args.plot)
    html = outputs.page("--html", args.html)
    instance = load_instance(args.instance)
    config = default_config(args.algorithm, **simulation_overrides(args))
    params = parse_params(args.algorithm, args.param)
    show = not (args.no_progress or args.json) and sys.stderr.isatty()
    try:
        with progress_bar(f"{instance.name} · {args.algorithm}", config.slices, show) as update:
            result = solve(instance, args.algorithm, seed=args.seed, config=config, params=params, progress=update)
    except InfeasibleScheduleError as exc:
        print(
            f"hyperdvrp: {args.algorithm} produced an infeasible schedule for {printable(instance.name)}:",
            file=sys.stderr,
        )
        for v in exc.violations:
            print(f"  - {printable(v)}", file=sys.stderr)
        return 3
    data = result.to_dict()
    if output:
        write_json(output, data)
    if plot:
        import matplotlib

        matplotlib.use("Agg")
        from ..plotting import plot_routes

        ax = plot_routes(
            instance,
            result.schedule,
            config,
            title=f"{instance.name} · {args.algorithm} · seed {args.seed}: "
            f"{result.total_distance:.2f}, {result.vehicles} vehicles",
        )
        save_figure(ax.figure, plot, dpi=130, bbox_inches="tight")
    if html:
        from ..web.export import write_day_html

        write_day_html(html.path, data, instance)
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    for line in summary_lines(instance, args.algorithm, args.seed, config, params, result):
        print(line)
    for out, what in ((output, "result"), (plot, "routes"), (html, "replay page")):
        if out:
            print(out.line(what))
    if args.routes:
        print_routes(instance, result)
    return 0


def summary_lines(
    instance: Instance, algorithm: str, seed: int, config: SimulationConfig, params: dict, result: Result
) -> list[str]:
    """The summary ``solve`` prints, one ``label  value`` line each (control characters escaped)."""
    lines = [
        f"instance        {printable(instance.name)} (n={instance.n_requests})",
        f"algorithm       {algorithm} (seed {seed})",
        f"config          slices={config.slices} cutoff={config.cutoff} advance={config.advance} "
        f"budget={config.budget} dispatch={config.dispatch}",
    ]
    if params:
        lines.append(f"params          {' '.join(f'{k}={v}' for k, v in params.items())}")
    lines += [
        f"total distance  {result.total_distance:.2f}",
        f"vehicles        {result.vehicles}",
        f"evaluations     {result.evaluations}",
        f"wall time       {result.wall_time_s:.2f} s",
        "schedule        valid (checked by the independent validator)",
    ]
    if result.rejected:
        first = result.rejected[0]
        more = f"; {len(result.rejected) - 1} more in the JSON output" if len(result.rejected) > 1 else ""
        shown = ", ".join(str(r.request) for r in result.rejected[:10]) + (" ..." if len(result.rejected) > 10 else "")
        n = len(result.rejected)
        lines.append(f"rejected        {n} request{'s' if n > 1 else ''}: {shown} ({first.reason}{more})")
    return lines


def route_rows(instance: Instance, result: Result) -> list[list[str]]:
    """One row per depot departure, stop and depot return of every used vehicle.

    Columns: vehicle, stop, request, leaves (its previous place), arrives,
    starts service, cargo of the stop, load (cargo served so far on the route).
    """
    xy = instance.coords
    rows: list[list[str]] = []
    vehicle = 0
    for route in result.schedule.routes:
        if not route.stops:
            continue
        vehicle += 1
        rows.append([str(vehicle), "", "depot", f"{route.depart:.2f}", "", "", "", "0"])
        prev, load = 0, 0.0
        for k, stop in enumerate(route.stops, start=1):
            r = stop.request
            leg = math.hypot(xy[r][0] - xy[prev][0], xy[r][1] - xy[prev][1])
            load += float(instance.demand[r])
            rows.append(
                [
                    "",
                    str(k),
                    str(r),
                    f"{stop.arrival - leg:.2f}",
                    f"{stop.arrival:.2f}",
                    f"{stop.start:.2f}",
                    f"{instance.demand[r]:g}",
                    f"{load:g}",
                ]
            )
            prev = r
        leg = math.hypot(xy[0][0] - xy[prev][0], xy[0][1] - xy[prev][1])
        rows.append(
            ["", "", "depot", f"{route.return_time - leg:.2f}", f"{route.return_time:.2f}", "", "", f"{load:g}"]
        )
    return rows


def print_routes(instance: Instance, result: Result) -> None:
    """Every vehicle's stops as a table on standard output."""
    from rich.console import Console
    from rich.table import Table

    table = Table(
        title=f"Routes of {printable(instance.name)} (times in the file's units; capacity {instance.capacity:g})",
        title_justify="left",
    )
    for header in ("vehicle", "stop", "request", "leaves", "arrives", "starts", "cargo", "load"):
        table.add_column(header, justify="right")
    for row in route_rows(instance, result):
        table.add_row(*row)
    Console(width=max(100, Console().width), highlight=False).print(table)
