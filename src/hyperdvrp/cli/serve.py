"""``hyperdvrp serve``: the dispatch service over HTTP (FastAPI under uvicorn)."""

from __future__ import annotations

import argparse
import ipaddress

from ..core import HyperdvrpError
from ..experiments import DEFAULT_STORE, check_store


class ServeError(HyperdvrpError):
    """Options that would make the server unsafe or unable to start."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "serve",
        help="run the dispatch service: real days over HTTP, planned on the clock",
        description="Serve the dispatch API (OpenAPI docs at /docs): create days, post requests as they "
        "come, advance a manual clock or let a real one run, read the plan, stream events. Every accepted "
        "request and committed stop is on disk in the store before it is reported; after a crash, "
        "restart on the same store and the days go on.",
    )
    p.add_argument("--store", default=DEFAULT_STORE, help=f"results store holding the days (default {DEFAULT_STORE})")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1, loopback only)")
    p.add_argument("--port", type=int, default=8000, help="port (default 8000)")
    p.add_argument("--token", help="require 'Authorization: Bearer TOKEN' on every write; needed off loopback")
    p.add_argument(
        "--max-body", type=int, default=None, metavar="BYTES", help="largest request body accepted (default 2 MiB)"
    )
    p.add_argument(
        "--planner",
        choices=("process", "thread"),
        default="process",
        help="where each day plans: a process of its own, so the API never waits on the optimizer "
        "(default), or a thread of the server",
    )
    p.set_defaults(func=run)


def _loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def run(args: argparse.Namespace) -> int:
    if not _loopback(args.host) and not args.token:
        raise ServeError(f"listening on {args.host} exposes the service beyond this machine: give --token")
    if not 0 < args.port < 65536:
        raise ServeError(f"--port must be in 1..65535, got {args.port}")
    if args.token is not None and len(args.token) < 8:
        raise ServeError("--token must be at least 8 characters")
    check_store(args.store)  # a foreign file is refused before the server starts
    import uvicorn

    from ..service.app import DEFAULT_MAX_BODY, create_app

    app = create_app(
        args.store,
        token=args.token,
        max_body=args.max_body or DEFAULT_MAX_BODY,
        warmup=args.planner == "thread",
        planner=args.planner,
    )
    uvicorn.run(app, host=args.host, port=args.port, log_level="info", timeout_graceful_shutdown=2)
    return 0
