"""``hyperdvrp replay``: play a benchmark's day against a running dispatch service."""

from __future__ import annotations

import argparse
import json

from ..algorithms import ALGORITHMS
from ..core import load_instance
from .common import add_simulation_options, simulation_overrides, writable, write_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "replay",
        help="play a benchmark's day against a running 'hyperdvrp serve', as an order system would",
        description="Create a day on the server with the requests known at the start of INSTANCE, post "
        "every later request once the day has reached its availability time (with the manual clock, "
        "after setting the clock to it), and write the final result. With the manual clock the result "
        "equals 'hyperdvrp solve INSTANCE' with the same algorithm, seed and settings. Calls are retried "
        "while the server restarts.",
    )
    p.add_argument("instance", help="a shipped benchmark name or a .vrp file")
    p.add_argument("--url", required=True, help="the service, e.g. http://127.0.0.1:8000")
    p.add_argument(
        "--algorithm",
        "-a",
        default="greedy",
        choices=sorted(ALGORITHMS) + ["auto"],
        type=str.lower,
        help="optimizer, or 'auto' for the hyper-heuristic's morning choice (default greedy)",
    )
    add_simulation_options(p)
    p.add_argument(
        "--clock",
        choices=("manual", "real"),
        default="manual",
        help="manual: the client sets the clock (exact, as fast as planning goes); real: wall time",
    )
    p.add_argument("--speed", type=float, default=1.0, help="real clock: day time units per second (default 1)")
    p.add_argument("--time-limit", type=float, help="real clock: seconds of planning per slice at most")
    p.add_argument("--token", help="bearer token of the server")
    p.add_argument(
        "--patience",
        type=float,
        default=120.0,
        help="seconds to keep retrying while the server cannot be reached (default 120)",
    )
    p.add_argument("--output", "-o", metavar="FILE.json", help="write the result JSON")
    p.add_argument("--json", action="store_true", help="print the result JSON instead of the summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..service.client import ReplayError, replay

    output = writable(args.output)
    instance = load_instance(args.instance)
    if not args.speed > 0:
        raise ReplayError(f"--speed must be positive, got {args.speed:g}")
    settings = {**simulation_overrides(args), "time_limit": args.time_limit}
    result = replay(
        instance,
        args.url,
        algorithm=args.algorithm,
        seed=args.seed,
        clock=args.clock,
        speed=args.speed,
        settings=settings,
        token=args.token,
        patience=args.patience,
    )
    if output:
        write_json(output, result)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"instance        {result['instance']} (n={instance.n_requests})")
    print(f"algorithm       {result['algorithm']} (seed {result['seed']}, {args.clock} clock)")
    print(f"total distance  {result['total_distance']:.2f}")
    print(f"vehicles        {result['vehicles']}")
    print(f"evaluations     {result['evaluations']}")
    if result.get("rejected"):
        print(f"rejected        {len(result['rejected'])} requests")
    if output:
        print(f"result          {output}")
    return 0
