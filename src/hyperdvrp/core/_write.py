"""The writer of the Kilby/VRPTEST format: an :class:`Instance` as the text the reader reads back.

Every number is written exactly: an integral value as an integer (the
benchmarks' files hold only integers), any other as the shortest decimal that
reads back to the same ``float64`` (``repr``).  So ``read_instance`` of a
written file gives the same arrays, bit for bit, and the same instance gives
the same bytes.
"""

from __future__ import annotations

import os
from pathlib import Path

from ._errors import printable
from ._instance import Instance

__all__ = ["format_instance", "write_instance"]


def _num(x: float) -> str:
    """``x`` as the format writes it: ``12`` for 12.0, ``12.5``, ``-0`` never (``0``)."""
    v = float(x)
    if v.is_integer() and abs(v) < 2**53:
        return str(int(v))
    return repr(v)


def format_instance(instance: Instance, comments: tuple[str, ...] = ()) -> str:
    """The file text of ``instance``: visit ``i`` is node ``i`` at location ``i``, the depot location 0.

    Demands are written negative (deliveries), as in the benchmarks; the
    reader takes their absolute value.  ``NUM_VEHICLES`` is ``N``: the fleet
    is unbounded, one vehicle per request is always enough.
    """
    n = instance.n_requests
    xy, demand, service, avail = instance.coords, instance.demand, instance.service, instance.available
    lines = [
        "VRPTEST 1.0",
        *(f"COMMENT: {printable(c)}" for c in comments),
        f"NAME: {printable(instance.name)}",
        "NUM_DEPOTS: 1",
        "NUM_CAPACITIES: 1",
        f"NUM_VISITS: {n}",
        f"NUM_LOCATIONS: {n + 1}",
        f"NUM_VEHICLES: {n}",
        f"CAPACITIES: {_num(instance.capacity)}",
        "DATA_SECTION",
        "DEPOTS",
        "  0",
        "DEMAND_SECTION",
        *(f"  {i} {_num(-demand[i]) if demand[i] else '0'}" for i in range(1, n + 1)),
        "LOCATION_COORD_SECTION",
        *(f"  {i} {_num(xy[i, 0])} {_num(xy[i, 1])}" for i in range(n + 1)),
        "DEPOT_LOCATION_SECTION",
        "  0 0",
        "VISIT_LOCATION_SECTION",
        *(f"  {i} {i}" for i in range(1, n + 1)),
        "DURATION_SECTION",
        *(f"  {i} {_num(service[i])}" for i in range(1, n + 1)),
        "DEPOT_TIME_WINDOW_SECTION",
        f"  0 0 {_num(instance.day_length)}",
        "TIME_AVAIL_SECTION",
        *(f"  {i} {_num(avail[i])}" for i in range(1, n + 1)),
        "EOF",
    ]
    return "\n".join(lines) + "\n"


def write_instance(instance: Instance, path: str | os.PathLike[str], comments: tuple[str, ...] = ()) -> Path:
    """Write ``instance`` to ``path`` in the Kilby/VRPTEST format (atomically: a temporary file, then renamed).

    ``comments`` become ``COMMENT:`` lines after the first line.  Returns the path.
    """
    path = Path(path)
    text = format_instance(instance, comments)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
    return path
