"""The ``hyperdvrp`` command line.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to the
function that runs it (``func(args) -> int``, the exit status).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from ..core._errors import HyperdvrpError, printable

#: sub-command modules, in the order ``--help`` lists them
COMMANDS = (
    "instances",
    "algorithms",
    "solve",
    "validate",
    "show",
    "features",
    "hh",
    "experiment",
    "serve",
    "replay",
    "train",
)


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__
    from .common import Parser

    parser = Parser(
        prog="hyperdvrp",
        description=(
            "Solve the Dynamic Vehicle Routing Problem (VRP with dynamic requests) with "
            "2MPSO, MEMSO and the PSO hyper-heuristic of Okulewicz & Mandziuk, and "
            "reproduce the paper's experiment on the 21 Kilby/Montemanni benchmarks."
        ),
    )
    parser.add_argument("--version", action="version", version=f"hyperdvrp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 0
        return int(args.func(args) or 0)
    except HyperdvrpError as exc:
        print(f"hyperdvrp: error: {printable(exc)}", file=sys.stderr)  # one line, no escapes reach the terminal
        return 2
    except KeyboardInterrupt:
        print("hyperdvrp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `hyperdvrp ... | head`: the reader left, nothing is wrong
        sys.stderr.close()
        return 0
