"""``hyperdvrp train``: the night job -- the other algorithm on every finished day, stored for the next fit."""

from __future__ import annotations

import argparse

from ..experiments import DEFAULT_STORE, StoreNotFoundError, check_store


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "train",
        help="the night job: run MEMSO and 2MPSO on every finished day of the service, store the runs",
        description="For every finished day in the store, replay the whole day offline with the algorithms "
        "of the paper's pair that did not plan it (at their published settings and the day's budget) and "
        "store the runs, so that the next 'auto' day is chosen by a model that has learnt from it. Days "
        "already trained are skipped.",
    )
    p.add_argument("--store", default=DEFAULT_STORE, help=f"the service's results store (default {DEFAULT_STORE})")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not check_store(args.store):
        raise StoreNotFoundError(f"no results store at {args.store}")
    from ..service.night import train

    def show(r) -> None:
        total = f" {r.total_distance:.2f}" if r.total_distance is not None else ""
        print(f"day {r.day}  {r.algorithm:<6} {r.outcome}{total}", flush=True)

    runs = train(args.store, report=show)
    ran = sum(1 for r in runs if r.outcome != "stored already")
    print(f"{ran} run{'s' if ran != 1 else ''} stored, {len(runs) - ran} already there")
    return 0
