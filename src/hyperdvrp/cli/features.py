"""``hyperdvrp features``: the paper's Table 2 features of the requests known at t = 0."""

from __future__ import annotations

import argparse
import math

from ..core._errors import HyperdvrpError
from ..core._instance import BENCHMARKS, load_instance
from ..experiments._report import Column, render_table
from ..selection._features import CONVENTIONS, DEFAULT_K_MAX, DEFAULT_N_REFS, FEATURES, feature_table

#: features printed as integers
_INTEGER = ("m_v", "k_gap")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "features",
        help="compute the hyper-heuristic's features (the paper's Table 2)",
        description=(
            "Compute, for each instance, the features of the requests known at the start of the "
            "day (a_i > cutoff*T or a_i = 0) that the hyper-heuristic's model uses: mean, sample "
            "standard deviation and skewness of x and y (scaled to [0,1] over a frame that "
            "--convention fixes) and of demand/capacity; m_v = ceil(known demand / capacity); k_gap, "
            "the gap statistic's number of clusters; nc = |1 - m_v/k_gap|. One row per instance, "
            "columns instance," + ",".join(FEATURES) + ". k_gap (hence nc) is random: it depends "
            "on --seed."
        ),
    )
    p.add_argument(
        "instances",
        nargs="?",
        default="all",
        metavar="all|NAME[,NAME...]",
        help="'all' (default) for the 21 shipped benchmarks in the paper's order, or a "
        "comma-separated list of benchmark names (c50,tai75a) or Kilby-format file paths",
    )
    p.add_argument(
        "--format",
        choices=("md", "csv"),
        default="md",
        help="md (default): a Markdown table, moments and nc rounded to two decimals as in the "
        "paper; csv: full precision, readable back by 'hyperdvrp hh model --features FILE' (and 'hh loo')",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="N",
        help="seed of the gap statistic's reference sets and k-means starts (default 0); the "
        "same seed gives the same table",
    )
    p.add_argument(
        "--cutoff",
        type=float,
        default=0.5,
        metavar="R",
        help="cut-off ratio: the requests known in the morning are those with a_i > R*T or "
        "a_i = 0 (default 0.5, the benchmarks' convention)",
    )
    p.add_argument(
        "--convention",
        choices=CONVENTIONS,
        default="morning",
        help="the frame the coordinates are scaled to: 'morning' (default) the bounding box of the "
        "depot and the requests known at t = 0, so that nothing later enters; 'paper' the bounding "
        "box of all the day's locations, depot included, which reproduces the paper's Table 2 "
        "(and reads requests the morning does not know)",
    )
    p.add_argument(
        "--refs",
        type=int,
        default=DEFAULT_N_REFS,
        metavar="B",
        help=f"number of uniform reference sets of the gap statistic (default {DEFAULT_N_REFS})",
    )
    p.add_argument(
        "--k-max",
        type=int,
        default=DEFAULT_K_MAX,
        metavar="K",
        help=f"largest number of clusters the gap statistic tries (default {DEFAULT_K_MAX})",
    )
    p.set_defaults(func=run)


def parse_instances(spec: str) -> list[str]:
    """``'all'`` or a comma-separated list, duplicates removed, order kept."""
    spec = spec.strip()
    if spec == "all":
        return list(BENCHMARKS)
    names = [s.strip() for s in spec.split(",")]
    if any(not s for s in names):
        raise HyperdvrpError(f"empty name in instance list {spec!r}")
    return list(dict.fromkeys(names))


def _cell(name: str, value: float, precise: bool) -> str:
    if isinstance(value, float) and math.isnan(value):
        return "NA"
    if name in _INTEGER:
        return str(int(value))
    return f"{value:.10g}" if precise else f"{value:.2f}"


def render(table: dict[str, dict[str, float]], fmt: str) -> str:
    """The table as Markdown (two decimals) or CSV (full precision), by the report's renderer."""
    columns = [Column("instance", "instance"), *(Column(f, f, "", "r") for f in FEATURES)]
    rows = [{"instance": name, **{f: _cell(f, row[f], fmt == "csv") for f in FEATURES}} for name, row in table.items()]
    return render_table(rows, columns, fmt).rstrip("\n")


def run(args: argparse.Namespace) -> int:
    if not 0.0 <= args.cutoff <= 1.0:
        raise HyperdvrpError(f"--cutoff must be between 0 and 1, got {args.cutoff:g}")
    if args.refs < 1:
        raise HyperdvrpError(f"--refs must be at least 1, got {args.refs}")
    if args.k_max < 1:
        raise HyperdvrpError(f"--k-max must be at least 1, got {args.k_max}")
    # load every instance first, so a bad name fails before any computation
    instances = [load_instance(name) for name in parse_instances(args.instances)]
    table = feature_table(
        instances,
        cutoff=args.cutoff,
        random_state=args.seed,
        convention=args.convention,
        k_max=args.k_max,
        n_refs=args.refs,
    )
    print(render(table, args.format))
    return 0
