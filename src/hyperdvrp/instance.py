"""Problem data: a DVRP instance and the reader of the Kilby/VRPTEST format.

An :class:`Instance` is indexed by *node*: node 0 is the depot and node ``i``
(1..N) is the request with visit id ``i`` of the file, placed at the location
the file's ``VISIT_LOCATION_SECTION`` gives it.  Every array below is indexed
that way, so kernels never translate ids.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import cached_property
from importlib import resources
from pathlib import Path

import numpy as np

from .errors import HyperdvrpError, LocatedError

__all__ = [
    "Instance",
    "InstanceFormatError",
    "UnknownInstanceError",
    "BENCHMARKS",
    "read_instance",
    "load_instance",
    "instance_key",
]

#: The 21 shipped benchmarks, in the order of the paper's tables.
BENCHMARKS: tuple[str, ...] = (
    "c50", "c75", "c100", "c100b", "c120", "c150", "c199",
    "f71", "f134",
    "tai75a", "tai75b", "tai75c", "tai75d",
    "tai100a", "tai100b", "tai100c", "tai100d",
    "tai150a", "tai150b", "tai150c", "tai150d",
)


class InstanceFormatError(LocatedError):
    """A malformed instance file; the message names the file, the line and the problem."""

    @property
    def path(self) -> str:
        return self.source


class UnknownInstanceError(HyperdvrpError, ValueError):
    """Neither a shipped benchmark name nor an existing file."""


@dataclass(frozen=True, eq=False)
class Instance:
    """A VRP with dynamic requests: one depot, a homogeneous unbounded fleet.

    Parameters
    ----------
    name
        Instance name (``c50``).
    capacity
        Vehicle capacity ``c``.
    day_length
        End of the working day ``T``; the day is ``[0, T]``.
    coords
        ``(N+1, 2)`` node coordinates, node 0 the depot.
    demand
        ``(N+1,)`` cargo sizes (positive; 0 for the depot).
    service
        ``(N+1,)`` service durations (0 for the depot).
    available
        ``(N+1,)`` times at which requests become known (0 for the depot).
    source
        Where the instance was read from, for messages.
    """

    name: str
    capacity: float
    day_length: float
    coords: np.ndarray
    demand: np.ndarray
    service: np.ndarray
    available: np.ndarray
    source: str = ""

    def __post_init__(self) -> None:
        n = self.coords.shape[0]
        for label in ("demand", "service", "available"):
            arr = getattr(self, label)
            if arr.shape != (n,):
                raise ValueError(f"{label} has shape {arr.shape}, expected ({n},)")
        if self.capacity <= 0:
            raise ValueError("capacity must be positive")
        if self.day_length <= 0:
            raise ValueError("day_length must be positive")
        for arr in (self.coords, self.demand, self.service, self.available):
            arr.setflags(write=False)

    @property
    def n_requests(self) -> int:
        """Number of requests N (nodes minus the depot)."""
        return self.coords.shape[0] - 1

    @cached_property
    def distances(self) -> np.ndarray:
        """``(N+1, N+1)`` Euclidean distance matrix; travel time equals distance."""
        from .kernels import distance_matrix

        d = distance_matrix(np.ascontiguousarray(self.coords, dtype=np.float64))
        d.setflags(write=False)
        return d

    def __repr__(self) -> str:
        return (
            f"Instance(name={self.name!r}, n={self.n_requests}, capacity={self.capacity:g}, "
            f"day_length={self.day_length:g})"
        )


# --------------------------------------------------------------------------- reader

_HEADER = re.compile(r"^\s*([A-Z_]+)\s*:\s*(.*?)\s*$")
_SECTION = re.compile(r"^\s*([A-Z_]+)\s*$")

# section name -> (expected columns, header giving the row count)
_SECTIONS: dict[str, tuple[int, str | None]] = {
    "DEPOTS": (1, "NUM_DEPOTS"),
    "DEMAND_SECTION": (2, "NUM_VISITS"),
    "LOCATION_COORD_SECTION": (3, "NUM_LOCATIONS"),
    "DEPOT_LOCATION_SECTION": (2, "NUM_DEPOTS"),
    "VISIT_LOCATION_SECTION": (2, "NUM_VISITS"),
    "DURATION_SECTION": (2, "NUM_VISITS"),
    "DEPOT_TIME_WINDOW_SECTION": (3, "NUM_DEPOTS"),
    "TIME_AVAIL_SECTION": (2, "NUM_VISITS"),
}
_REQUIRED_HEADERS = ("NUM_VISITS", "NUM_LOCATIONS", "CAPACITIES")


def _number(path: Path, lineno: int, token: str, what: str) -> float:
    try:
        value = float(token)
    except ValueError:
        raise InstanceFormatError(path, lineno, f"{what}: {token!r} is not a number") from None
    if not math.isfinite(value):
        raise InstanceFormatError(path, lineno, f"{what}: {token!r} is not a finite number")
    return value


def _integer(path: Path, lineno: int, token: str, what: str) -> int:
    value = _number(path, lineno, token, what)
    if value != int(value):
        raise InstanceFormatError(path, lineno, f"{what}: {token!r} is not an integer")
    return int(value)


def read_instance(path: str | Path, name: str | None = None) -> Instance:
    """Read a Kilby/VRPTEST ``.vrp`` file with dynamic availability times.

    Raises
    ------
    InstanceFormatError
        For any malformed content, naming the file, line and problem.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise InstanceFormatError(path, None, f"not a text file ({exc.reason})") from None
    except OSError as exc:
        raise InstanceFormatError(path, None, exc.strerror or str(exc)) from None

    headers: dict[str, tuple[int, str]] = {}
    rows: dict[str, list[tuple[int, list[str]]]] = {}
    section_line: dict[str, int] = {}
    current: str | None = None
    saw_eof = False
    lines = text.splitlines()
    for lineno, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if lineno == 1 and line.startswith("VRPTEST"):
            continue
        if line == "EOF":
            saw_eof = True
            break
        m = _HEADER.match(line)
        if m:
            key, value = m.groups()
            if key == "COMMENT":
                continue
            if key in headers:
                raise InstanceFormatError(path, lineno, f"header {key} is repeated (first on line {headers[key][0]})")
            headers[key] = (lineno, value)
            current = None
            continue
        m = _SECTION.match(line)
        if m and not line[0].isdigit():
            key = m.group(1)
            if key == "DATA_SECTION":
                current = None
                continue
            if key not in _SECTIONS:
                raise InstanceFormatError(path, lineno, f"unknown section {key}")
            if key in rows:
                raise InstanceFormatError(path, lineno, f"section {key} is repeated (first on line {section_line[key]})")
            rows[key] = []
            section_line[key] = lineno
            current = key
            continue
        if current is None:
            raise InstanceFormatError(path, lineno, f"data line outside any section: {line!r}")
        rows[current].append((lineno, line.split()))

    last = len(lines)
    if not saw_eof:
        where = f" inside {current}" if current else ""
        raise InstanceFormatError(path, last, f"file is truncated: it ends{where} without the EOF line")

    for key in _REQUIRED_HEADERS:
        if key not in headers:
            raise InstanceFormatError(path, None, f"missing header {key}")
    n_visits = _integer(path, headers["NUM_VISITS"][0], headers["NUM_VISITS"][1], "NUM_VISITS")
    n_locations = _integer(path, headers["NUM_LOCATIONS"][0], headers["NUM_LOCATIONS"][1], "NUM_LOCATIONS")
    n_depots = 1
    if "NUM_DEPOTS" in headers:
        n_depots = _integer(path, headers["NUM_DEPOTS"][0], headers["NUM_DEPOTS"][1], "NUM_DEPOTS")
        if n_depots != 1:
            raise InstanceFormatError(path, headers["NUM_DEPOTS"][0], f"NUM_DEPOTS is {n_depots}; only one depot is supported")
    if n_visits < 1:
        raise InstanceFormatError(path, headers["NUM_VISITS"][0], "NUM_VISITS must be at least 1")
    cap_line, cap_text = headers["CAPACITIES"]
    cap_tokens = cap_text.split()
    if len(cap_tokens) != 1:
        raise InstanceFormatError(path, cap_line, f"CAPACITIES must hold one value, got {cap_text!r}")
    capacity = _number(path, cap_line, cap_tokens[0], "CAPACITIES")
    if capacity <= 0:
        raise InstanceFormatError(path, cap_line, f"CAPACITIES must be positive, got {cap_tokens[0]}")
    counts = {"NUM_VISITS": n_visits, "NUM_LOCATIONS": n_locations, "NUM_DEPOTS": n_depots}

    for key, (ncols, count_key) in _SECTIONS.items():
        if key not in rows:
            raise InstanceFormatError(path, None, f"missing section {key}")
        expected = counts[count_key] if count_key else None
        got = len(rows[key])
        if expected is not None and got != expected:
            at = rows[key][-1][0] if rows[key] else section_line[key]
            raise InstanceFormatError(
                path, at, f"section {key} has {got} rows, expected {expected} ({count_key})"
            )
        for lineno, tokens in rows[key]:
            if len(tokens) != ncols:
                raise InstanceFormatError(
                    path, lineno, f"section {key}: expected {ncols} fields, got {len(tokens)}"
                )

    def keyed(key: str, id_range: range, what: str) -> dict[int, tuple[int, list[str]]]:
        out: dict[int, tuple[int, list[str]]] = {}
        for lineno, tokens in rows[key]:
            ident = _integer(path, lineno, tokens[0], f"{key} id")
            if ident not in id_range:
                raise InstanceFormatError(path, lineno, f"{key}: unknown {what} id {ident}")
            if ident in out:
                raise InstanceFormatError(path, lineno, f"{key}: {what} id {ident} is repeated (first on line {out[ident][0]})")
            out[ident] = (lineno, tokens[1:])
        return out

    visit_ids = range(1, n_visits + 1)
    depot_line, depot_tokens = rows["DEPOTS"][0]
    depot_id = _integer(path, depot_line, depot_tokens[0], "depot id")
    locations = keyed("LOCATION_COORD_SECTION", range(0, n_locations + max(depot_id, 0) + 1), "location")
    if len(locations) != n_locations:
        raise InstanceFormatError(path, section_line["LOCATION_COORD_SECTION"], "location ids are not distinct")
    xy = {
        loc: (_number(path, ln, t[0], f"x of location {loc}"), _number(path, ln, t[1], f"y of location {loc}"))
        for loc, (ln, t) in locations.items()
    }
    dep_loc_line, dep_loc = rows["DEPOT_LOCATION_SECTION"][0]
    depot_location = _integer(path, dep_loc_line, dep_loc[1], "depot location")
    if depot_location not in xy:
        raise InstanceFormatError(path, dep_loc_line, f"depot location {depot_location} is not in LOCATION_COORD_SECTION")

    demand_rows = keyed("DEMAND_SECTION", visit_ids, "visit")
    visit_loc_rows = keyed("VISIT_LOCATION_SECTION", visit_ids, "visit")
    duration_rows = keyed("DURATION_SECTION", visit_ids, "visit")
    avail_rows = keyed("TIME_AVAIL_SECTION", visit_ids, "visit")

    tw_line, tw = rows["DEPOT_TIME_WINDOW_SECTION"][0]
    day_open = _number(path, tw_line, tw[1], "depot opening time")
    day_close = _number(path, tw_line, tw[2], "depot closing time")
    if day_close <= 0 or day_close <= day_open:
        raise InstanceFormatError(
            path, tw_line, f"working day [{tw[1]}, {tw[2]}] is empty or non-positive"
        )
    if day_open != 0:
        raise InstanceFormatError(path, tw_line, f"depot must open at time 0, opens at {tw[1]}")

    n = n_visits + 1
    coords = np.zeros((n, 2))
    demand = np.zeros(n)
    service = np.zeros(n)
    available = np.zeros(n)
    coords[0] = xy[depot_location]
    for v in visit_ids:
        ln, (loc_tok,) = visit_loc_rows[v]
        loc = _integer(path, ln, loc_tok, f"location of visit {v}")
        if loc not in xy:
            raise InstanceFormatError(path, ln, f"visit {v} refers to unknown location {loc}")
        coords[v] = xy[loc]
        ln, (d_tok,) = demand_rows[v]
        size = abs(_number(path, ln, d_tok, f"demand of visit {v}"))
        if size > capacity:
            raise InstanceFormatError(path, ln, f"demand {size:g} of visit {v} exceeds the capacity {capacity:g}")
        demand[v] = size
        ln, (s_tok,) = duration_rows[v]
        s = _number(path, ln, s_tok, f"service time of visit {v}")
        if s < 0:
            raise InstanceFormatError(path, ln, f"service time {s:g} of visit {v} is negative")
        service[v] = s
        ln, (a_tok,) = avail_rows[v]
        a = _number(path, ln, a_tok, f"availability time of visit {v}")
        if a < 0 or a > day_close:
            raise InstanceFormatError(path, ln, f"availability time {a:g} of visit {v} is outside the day [0, {day_close:g}]")
        available[v] = a

    if name is None:
        name = headers["NAME"][1] if "NAME" in headers else path.stem
    return Instance(
        name=name,
        capacity=capacity,
        day_length=day_close,
        coords=coords,
        demand=demand,
        service=service,
        available=available,
        source=str(path),
    )


def shipped_path(name: str) -> Path:
    """Path of a shipped benchmark file (``c50`` -> ``.../c50D.vrp``)."""
    key = name.removesuffix("D") if name.removesuffix("D") in BENCHMARKS else name
    if key not in BENCHMARKS:
        raise UnknownInstanceError(
            f"unknown instance {name!r}: not a file and not one of the shipped benchmarks "
            f"({', '.join(BENCHMARKS)})"
        )
    return Path(str(resources.files("hyperdvrp") / "data" / "dvrp" / f"{key}D.vrp"))


def load_instance(name_or_path: str | Path) -> Instance:
    """Load a shipped benchmark by name (``"c50"``) or any Kilby-format file by path."""
    if isinstance(name_or_path, Instance):
        return name_or_path
    p = Path(name_or_path)
    if p.suffix or p.exists() or "/" in str(name_or_path):
        if not p.exists():
            raise UnknownInstanceError(f"{p}: no such file")
        return read_instance(p)
    path = shipped_path(str(name_or_path))
    return read_instance(path, name=path.stem.removesuffix("D"))


def instance_key(instance: str | Path) -> str:
    """The name a run of ``instance`` is stored under.

    A shipped benchmark name stays as it is; anything else is a file, stored
    under its absolute path so that a later fit or summary, run from any
    directory, can read its requests back (the hyper-heuristic computes its
    features from them).

    Raises
    ------
    UnknownInstanceError, InstanceFormatError
        For a name that is neither a file nor a benchmark, or a bad file.
    """
    text = str(instance)
    if text in BENCHMARKS:
        return text
    path = Path(text)
    if not path.is_file():
        # a shipped name's alias ("c50D") gives the name; anything else the reader's one-line error
        return load_instance(text).name
    return str(path.resolve())
