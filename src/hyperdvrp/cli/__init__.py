"""The ``hyperdvrp`` command line.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to the
function that runs it (``func(args) -> int``, the exit status).
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading
from types import FrameType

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


def _run(args: argparse.Namespace) -> int:
    """Run the command, SIGTERM stopping it as Ctrl-C does, with status 143 instead of 130.

    A service manager or a batch system stops a job with SIGTERM, on which
    Python dies at once by default, saying nothing of what was done.  The
    handler goes in only where nobody else has one, and comes out afterwards.
    """
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL
    ):
        return int(args.func(args) or 0)
    received: list[int] = []

    def terminate(signum: int, frame: FrameType | None) -> None:
        received.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, terminate)
    try:
        code = int(args.func(args) or 0)
    except KeyboardInterrupt:
        if not received:
            raise
        print("hyperdvrp: interrupted", file=sys.stderr)
        code = 130
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    return 143 if received and code == 130 else code


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "func", None):
            parser.print_help()
            return 0
        return _run(args)
    except HyperdvrpError as exc:
        print(f"hyperdvrp: error: {printable(exc)}", file=sys.stderr)  # one line, no escapes reach the terminal
        return 2
    except KeyboardInterrupt:
        print("hyperdvrp: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `hyperdvrp ... | head`: the reader left, nothing is wrong
        sys.stderr.close()
        return 0
