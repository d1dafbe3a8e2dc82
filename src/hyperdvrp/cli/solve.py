"""``hyperdvrp solve``: one simulated day of one instance with one algorithm."""

from __future__ import annotations

import argparse
import json
import sys

from ..algorithms import ALGORITHMS
from ..algorithms.parameters import parse_params
from ..instance import load_instance
from ..solver import default_config, solve
from ..validate import InfeasibleScheduleError
from .common import add_simulation_options, progress_bar, simulation_overrides, writable, write_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "solve",
        help="solve one instance and print, save and draw the plan",
        description="Simulate one working day of INSTANCE: requests are revealed slice by slice, the "
        "algorithm re-plans at every time slice, planned stops are committed as vehicles must leave "
        "for them. Prints total distance, vehicles used, evaluations and wall time. The executed "
        "schedule is checked by an independent validator; an infeasible one is reported, never returned.",
    )
    p.add_argument("instance", help="a shipped benchmark name (c50, tai75a, ...; see 'hyperdvrp instances') or a .vrp file")
    p.add_argument("--algorithm", "-a", default="greedy", choices=sorted(ALGORITHMS), type=str.lower,
                   help="optimizer used at every time slice (default greedy)")
    p.add_argument("--param", "-p", action="append", default=[], metavar="NAME=VALUE",
                   help="set a parameter of the algorithm, e.g. --param particles=40 (repeatable; "
                        "'hyperdvrp algorithms' lists them with their defaults)")
    add_simulation_options(p)
    p.add_argument("--output", "-o", metavar="FILE.json", help="write the result and schedule as JSON")
    p.add_argument("--plot", metavar="FILE.png", help="draw the routes (customers coloured by reveal time)")
    p.add_argument("--html", metavar="FILE.html", help="write a page that replays the day in a browser (slider, play)")
    p.add_argument("--json", action="store_true", help="print the JSON result on standard output instead of the summary")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar over the time slices")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    output, plot, html = writable(args.output), writable(args.plot), writable(args.html)
    instance = load_instance(args.instance)
    config = default_config(args.algorithm, **simulation_overrides(args))
    params = parse_params(args.algorithm, args.param)
    show = not (args.no_progress or args.json) and sys.stderr.isatty()
    try:
        with progress_bar(f"{instance.name} · {args.algorithm}", show) as update:
            result = solve(instance, args.algorithm, seed=args.seed, config=config, params=params,
                           progress=update)
    except InfeasibleScheduleError as exc:
        print(f"hyperdvrp: {args.algorithm} produced an infeasible schedule for {instance.name}:", file=sys.stderr)
        for v in exc.violations:
            print(f"  - {v}", file=sys.stderr)
        return 3
    data = result.to_dict()
    if output:
        write_json(output, data)
    if plot:
        import matplotlib

        matplotlib.use("Agg")
        from ..plotting import plot_routes

        ax = plot_routes(instance, result.schedule, config,
                         title=f"{instance.name} · {args.algorithm} · seed {args.seed}: "
                               f"{result.total_distance:.2f}, {result.vehicles} vehicles")
        ax.figure.savefig(plot, dpi=130, bbox_inches="tight")
    if html:
        from ..web.export import write_day_html

        write_day_html(html, data, instance)
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    print(f"instance        {instance.name} (n={instance.n_requests})")
    print(f"algorithm       {args.algorithm} (seed {args.seed})")
    print(f"config          slices={config.slices} cutoff={config.cutoff} advance={config.advance} "
          f"budget={config.budget} dispatch={config.dispatch}")
    if params:
        print(f"params          {' '.join(f'{k}={v}' for k, v in params.items())}")
    print(f"total distance  {result.total_distance:.2f}")
    print(f"vehicles        {result.vehicles}")
    print(f"evaluations     {result.evaluations}")
    print(f"wall time       {result.wall_time_s:.2f} s")
    print("schedule        valid (checked by the independent validator)")
    for path, what in ((output, "result"), (plot, "routes"), (html, "replay page")):
        if path:
            print(f"{what:<15} {path}")
    return 0
