"""``hyperdvrp show``: the replay page of a result written by ``solve --output`` (or the service)."""

from __future__ import annotations

import argparse
import json

from ..core import HyperdvrpError, load_instance
from .common import writable


class ResultFileError(HyperdvrpError):
    """A result file that cannot be read as a result."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "show",
        help="write a page that replays a finished run in a browser",
        description="Write one self-contained HTML file (no network needed) that replays the day of "
        "RESULT.json: requests appear when they come in, stops are committed slice by slice, vehicles "
        "drive their legs; a slider and a play button move the clock.",
    )
    p.add_argument("result", metavar="RESULT.json", help="a result of 'hyperdvrp solve --output'")
    p.add_argument("--html", metavar="FILE.html", required=True, help="the page to write")
    p.add_argument(
        "--instance",
        metavar="INSTANCE",
        help="the benchmark or .vrp file the run was made on (default: the one the result names)",
    )
    p.set_defaults(func=run)


def read_result(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as exc:
        raise ResultFileError(f"{path}: cannot read ({exc.strerror})") from None
    except ValueError as exc:
        raise ResultFileError(f"{path}: not JSON ({exc})") from None
    missing = (
        [k for k in ("instance", "algorithm", "config", "routes", "total_distance") if k not in data]
        if isinstance(data, dict)
        else ["everything"]
    )
    if missing:
        raise ResultFileError(f"{path}: not a hyperdvrp result (no {', '.join(missing)})")
    return data


def run(args: argparse.Namespace) -> int:
    from ..web.export import write_day_html

    html = writable(args.html)
    assert html is not None  # --html is required
    result = read_result(args.result)
    try:
        instance = load_instance(args.instance or result["instance"])
    except HyperdvrpError as exc:
        if args.instance:
            raise
        raise ResultFileError(f"{exc}; pass the instance the run was made on with --instance") from None
    write_day_html(html, result, instance)
    print(f"replay page     {html}")
    return 0
