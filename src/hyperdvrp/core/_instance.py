"""Problem data: a DVRP instance and the reader of the Kilby/VRPTEST format.

An :class:`Instance` is indexed by *node*: node 0 is the depot and node ``i``
(1..N) is the request with visit id ``i`` of the file, placed at the location
the file's ``VISIT_LOCATION_SECTION`` gives it.  Every array below is indexed
that way, so kernels never translate ids.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ._errors import HyperdvrpError, LocatedError, path_exists, path_is_file, printable, shorten

__all__ = [
    "Instance",
    "InstanceFormatError",
    "UnknownInstanceError",
    "AmbiguousInstanceError",
    "InstanceDataError",
    "DEFAULT_MAX_VISITS",
    "max_visits",
    "unservable_problem",
    "resolve_instance",
    "load_key",
    "BENCHMARKS",
    "read_instance",
    "load_instance",
    "instance_key",
]

#: The 21 shipped benchmarks, in the order of the paper's tables.
BENCHMARKS: tuple[str, ...] = (
    "c50",
    "c75",
    "c100",
    "c100b",
    "c120",
    "c150",
    "c199",
    "f71",
    "f134",
    "tai75a",
    "tai75b",
    "tai75c",
    "tai75d",
    "tai100a",
    "tai100b",
    "tai100c",
    "tai100d",
    "tai150a",
    "tai150b",
    "tai150c",
    "tai150d",
)


class InstanceFormatError(LocatedError):
    """A malformed instance file; the message names the file, the line and the problem."""

    @property
    def path(self) -> str:
        return self.source


class UnknownInstanceError(HyperdvrpError, ValueError):
    """Neither a shipped benchmark name nor an existing file."""


class AmbiguousInstanceError(HyperdvrpError, ValueError):
    """A bare name that is both a shipped benchmark and a file of the working directory."""


class InstanceDataError(HyperdvrpError, ValueError):
    """Instance data that make no problem: NaN coordinates, a negative demand, too many visits, ..."""


#: where the accepted file format is described, for error messages
FORMAT_DOC = "docs/format.md"
#: the prefix that names a shipped benchmark explicitly (``benchmark:c50``)
BENCHMARK_PREFIX = "benchmark:"
#: default largest number of visits: the (N+1) x (N+1) float64 distance matrix of
#: 10,000 visits takes 800 MB; ``HYPERDVRP_MAX_VISITS`` raises (or lowers) it
DEFAULT_MAX_VISITS = 10_000


def max_visits() -> int:
    """The largest number of visits an instance may have (``HYPERDVRP_MAX_VISITS``, default 10,000)."""
    text = os.environ.get("HYPERDVRP_MAX_VISITS", "").strip()
    if not text:
        return DEFAULT_MAX_VISITS
    try:
        value = int(text)
    except ValueError:
        raise InstanceDataError(f"HYPERDVRP_MAX_VISITS={shorten(text)} is not an integer") from None
    if value < 1:
        raise InstanceDataError(f"HYPERDVRP_MAX_VISITS={value} must be at least 1")
    return value


def visits_limit_problem(n_visits: int) -> str | None:
    """Why ``n_visits`` visits cannot be solved here (memory), or ``None`` if they can."""
    limit = max_visits()
    if n_visits <= limit:
        return None
    gib = (n_visits + 1) ** 2 * 8 / 2**30
    return (
        f"{n_visits} visits are more than the {limit} supported (the distance matrix alone would take "
        f"{gib:.1f} GiB); split the day into smaller instances, or set HYPERDVRP_MAX_VISITS if the "
        "machine has the memory"
    )


def _float_array(value: object, label: str, shape: tuple[int, ...] | None) -> np.ndarray:
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{label} must be an array of numbers, got a string")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{label} must be an array of numbers") from None
    if shape is not None and arr.shape != shape:
        raise InstanceDataError(f"{label} has shape {arr.shape}, expected {shape}")
    bad: np.ndarray = (
        np.flatnonzero(~np.isfinite(arr).reshape(arr.shape[0], -1).all(axis=1))
        if arr.size
        else np.zeros(0, dtype=np.int64)
    )
    if len(bad):
        raise InstanceDataError(f"{label} of node {int(bad[0])} is not a finite number")
    return arr


def _positive_number(value: object, label: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{label} must be a number, got {type(value).__name__}")
    x = float(value)
    if not math.isfinite(x) or x <= 0:
        raise InstanceDataError(f"{label} must be a positive finite number, got {x!r}")
    return x


@dataclass(frozen=True, eq=False)
class Instance:
    """A VRP with dynamic requests: one depot, a homogeneous unbounded fleet.

    The data are checked when the instance is made, whether by the reader or
    by hand: every number finite, demands and service times non-negative,
    availability times within the day, at most :func:`max_visits` visits.
    The arrays are copied as read-only ``float64``.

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
        ``(N+1,)`` cargo sizes (non-negative; 0 for the depot).
    service
        ``(N+1,)`` service durations (0 for the depot).
    available
        ``(N+1,)`` times at which requests become known (0 for the depot), in ``[0, T]``.
    source
        Where the instance was read from, for messages.

    Raises
    ------
    TypeError
        For a value of the wrong kind (a string for a number, ...).
    InstanceDataError
        For values that make no problem (NaN, negative, out of the day, too many visits).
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
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a string, got {type(self.name).__name__}")
        if not isinstance(self.source, str):
            raise TypeError(f"source must be a string, got {type(self.source).__name__}")
        capacity = _positive_number(self.capacity, "capacity")
        day = _positive_number(self.day_length, "day_length")
        coords = _float_array(self.coords, "coords", None)
        if coords.ndim != 2 or coords.shape[1] != 2 or coords.shape[0] < 2:
            raise InstanceDataError(
                f"coords has shape {coords.shape}, expected (N+1, 2) with the depot and at least one request"
            )
        n = coords.shape[0]
        problem = visits_limit_problem(n - 1)
        if problem:
            raise InstanceDataError(problem)
        arrays = {"coords": coords}
        for label in ("demand", "service", "available"):
            arrays[label] = _float_array(getattr(self, label), label, (n,))
        for label in ("demand", "service", "available"):
            negative = np.flatnonzero(arrays[label] < 0)
            if len(negative):
                node = int(negative[0])
                raise InstanceDataError(f"{label} of node {node} is negative ({arrays[label][node]:g})")
        late = np.flatnonzero(arrays["available"] > day)
        if len(late):
            node = int(late[0])
            raise InstanceDataError(
                f"available time {arrays['available'][node]:g} of node {node} is after the end of the day {day:g}"
            )
        object.__setattr__(self, "capacity", capacity)
        object.__setattr__(self, "day_length", day)
        for label, arr in arrays.items():
            arr.setflags(write=False)
            object.__setattr__(self, label, arr)

    @property
    def n_requests(self) -> int:
        """Number of requests N (nodes minus the depot)."""
        return self.coords.shape[0] - 1

    def distance_matrix(self) -> np.ndarray:
        """A new ``(N+1, N+1)`` Euclidean distance matrix; travel time equals distance.

        The instance keeps none: at 5,000 requests one takes 200 MB, and the
        simulator builds its own, of the revealed requests only.
        """
        from ._distances import distance_matrix

        return distance_matrix(np.ascontiguousarray(self.coords, dtype=np.float64))

    def __repr__(self) -> str:
        return (
            f"Instance(name={self.name!r}, n={self.n_requests}, capacity={self.capacity:g}, "
            f"day_length={self.day_length:g})"
        )


# --------------------------------------------------------------------------- reader

_HEADER = re.compile(r"^\s*([A-Z_]+)\s*:\s*(.*?)\s*$")
_SECTION = re.compile(r"^\s*([A-Z_]+)\s*$")

# section name -> (expected columns, header giving the row count)
_SECTIONS: dict[str, tuple[int, str]] = {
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
#: words that mark a file of another format (TSPLIB/CVRPLIB, Solomon): quoted, since they are not data
_OTHER_FORMATS = {
    "NODE_COORD_SECTION": "TSPLIB/CVRPLIB",
    "DEPOT_SECTION": "TSPLIB/CVRPLIB",
    "EDGE_WEIGHT_SECTION": "TSPLIB/CVRPLIB",
    "DISPLAY_DATA_SECTION": "TSPLIB/CVRPLIB",
    "TYPE": "TSPLIB/CVRPLIB",
    "DIMENSION": "TSPLIB/CVRPLIB",
    "EDGE_WEIGHT_TYPE": "TSPLIB/CVRPLIB",
    "CAPACITY": "TSPLIB/CVRPLIB",
    "VEHICLE": "Solomon",
    "CUSTOMER": "Solomon",
}


def _expected_format() -> str:
    return f"hyperdvrp reads the Kilby/VRPTEST format with availability times, described in {FORMAT_DOC}"


def _other_format(path: Path, lineno: int, word: str) -> InstanceFormatError:
    return InstanceFormatError(
        path, lineno, f"this looks like a {_OTHER_FORMATS[word]} file ({word}); {_expected_format()}"
    )


def _number(path: Path, lineno: int, token: str, what: str) -> float:
    # the token is file content: the message names the field, not the text
    try:
        value = float(token)
    except ValueError:
        raise InstanceFormatError(path, lineno, f"{what} is not a number") from None
    if not math.isfinite(value) or "_" in token:
        raise InstanceFormatError(path, lineno, f"{what} is not a finite number")
    return value


def _integer(path: Path, lineno: int, token: str, what: str) -> int:
    value = _number(path, lineno, token, what)
    if value != int(value):
        raise InstanceFormatError(path, lineno, f"{what} is not an integer")
    return int(value)


@dataclass
class _Parsed:
    """A file cut into headers and section rows, nothing interpreted yet."""

    headers: dict[str, tuple[int, str]]
    rows: dict[str, list[tuple[int, list[str]]]]
    section_line: dict[str, int]


def _read_text(path: Path) -> str:
    try:
        if not path_exists(path):
            raise UnknownInstanceError(f"{shorten(path)}: no such file")
        return path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InstanceFormatError(path, None, f"not a UTF-8 text file ({exc.reason}); {_expected_format()}") from None
    except OSError as exc:
        raise InstanceFormatError(path, None, exc.strerror or type(exc).__name__) from None


def _parse(path: Path, text: str) -> _Parsed:
    """Cut ``text`` into headers and section rows; structural errors only."""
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
            if key in _OTHER_FORMATS:
                raise _other_format(path, lineno, key)
            if key in headers:
                raise InstanceFormatError(path, lineno, f"header {key} is repeated (first on line {headers[key][0]})")
            headers[key] = (lineno, value)
            current = None
            continue
        m = _SECTION.match(line)
        if m:
            key = m.group(1)
            if key == "DATA_SECTION":
                current = None
                continue
            if key in _OTHER_FORMATS:
                raise _other_format(path, lineno, key)
            if key not in _SECTIONS:
                raise InstanceFormatError(
                    path,
                    lineno,
                    f"unknown section (the format's sections are {', '.join(_SECTIONS)}); {_expected_format()}",
                )
            if key in rows:
                raise InstanceFormatError(
                    path, lineno, f"section {key} is repeated (first on line {section_line[key]})"
                )
            rows[key] = []
            section_line[key] = lineno
            current = key
            continue
        if current is None:
            # a first word "WORD:" would have made the line a header
            first = line.split()[0]
            if first in _OTHER_FORMATS:
                raise _other_format(path, lineno, first)
            raise InstanceFormatError(
                path,
                lineno,
                f"a line that is neither a header, a section name nor a row of a section; {_expected_format()}",
            )
        rows[current].append((lineno, line.split()))

    if not saw_eof:
        where = f" inside {current}" if current else ""
        raise InstanceFormatError(path, len(lines), f"file is truncated: it ends{where} without the EOF line")
    return _Parsed(headers, rows, section_line)


def unservable_problem(
    coords: np.ndarray, service: np.ndarray, day: float, demand: np.ndarray, capacity: float
) -> str | None:
    """Why no request of the day could be served at all (the data make it meaningless), or ``None``.

    A request can be served at best by a vehicle that leaves the depot at
    time 0, drives straight to it, serves it and drives back: that takes
    ``2 d(0, i) + u_i``, which must fit in ``[0, T]`` for at least one request;
    and its demand must fit in a vehicle.  Single requests that cannot be
    served are rejected by the simulator at their reveal.
    """
    if np.all(demand[1:] > capacity):
        return f"every demand exceeds the capacity ({capacity:g}): no request can be served"
    u = service[1:]
    if np.all(u >= day):
        return f"every service time is at least the length of the day ({day:g}): no request can be served"
    trip = 2.0 * np.hypot(*(coords[1:] - coords[0]).T) + u
    if np.all(trip > day):
        best = int(np.argmin(trip)) + 1
        return (
            f"no request can be served within the day [0, {day:g}]: even the nearest (visit {best}) needs "
            f"{trip[best - 1]:g} to drive there from the depot, be served and drive back"
        )
    return None


def _check_day(
    path: Path, coords: np.ndarray, service: np.ndarray, day: float, demand: np.ndarray, capacity: float
) -> None:
    """Refuse a day in which no request could be served at all (:func:`unservable_problem`)."""
    problem = unservable_problem(coords, service, day, demand, capacity)
    if problem:
        raise InstanceFormatError(path, None, problem)


def _check_headers(path: Path, headers: dict[str, tuple[int, str]]) -> tuple[dict[str, int], float]:
    """Check: the required headers are there and hold sensible counts; returns the counts and the capacity."""
    for key in _REQUIRED_HEADERS:
        if key not in headers:
            raise InstanceFormatError(path, None, f"missing header {key}; {_expected_format()}")
    n_visits = _integer(path, headers["NUM_VISITS"][0], headers["NUM_VISITS"][1], "NUM_VISITS")
    n_locations = _integer(path, headers["NUM_LOCATIONS"][0], headers["NUM_LOCATIONS"][1], "NUM_LOCATIONS")
    n_depots = 1
    if "NUM_DEPOTS" in headers:
        n_depots = _integer(path, headers["NUM_DEPOTS"][0], headers["NUM_DEPOTS"][1], "NUM_DEPOTS")
        if n_depots != 1:
            raise InstanceFormatError(
                path, headers["NUM_DEPOTS"][0], f"NUM_DEPOTS is {n_depots}; only one depot is supported"
            )
    if n_visits < 1:
        raise InstanceFormatError(path, headers["NUM_VISITS"][0], "NUM_VISITS must be at least 1")
    too_many = visits_limit_problem(n_visits)
    if too_many:
        raise InstanceFormatError(path, headers["NUM_VISITS"][0], too_many)
    if n_locations < 1:
        raise InstanceFormatError(path, headers["NUM_LOCATIONS"][0], "NUM_LOCATIONS must be at least 1")
    cap_line, cap_text = headers["CAPACITIES"]
    cap_tokens = cap_text.split()
    if len(cap_tokens) != 1:
        raise InstanceFormatError(path, cap_line, f"CAPACITIES must hold one value, got {len(cap_tokens)}")
    capacity = _number(path, cap_line, cap_tokens[0], "CAPACITIES")
    if capacity <= 0:
        raise InstanceFormatError(path, cap_line, f"CAPACITIES must be positive, got {capacity:g}")
    counts = {"NUM_VISITS": n_visits, "NUM_LOCATIONS": n_locations, "NUM_DEPOTS": n_depots}
    return counts, capacity


def _check_sections(path: Path, parsed: _Parsed, counts: dict[str, int]) -> None:
    """Check: every section is there, with as many rows as its count header says, each of the right width."""
    rows, section_line = parsed.rows, parsed.section_line
    for key, (ncols, count_key) in _SECTIONS.items():
        if key not in rows:
            raise InstanceFormatError(path, None, f"missing section {key}; {_expected_format()}")
        expected = counts[count_key]
        got = len(rows[key])
        if got != expected:
            at = rows[key][-1][0] if rows[key] else section_line[key]
            raise InstanceFormatError(path, at, f"section {key} has {got} rows, expected {expected} ({count_key})")
        for lineno, tokens in rows[key]:
            if len(tokens) != ncols:
                raise InstanceFormatError(path, lineno, f"section {key}: expected {ncols} fields, got {len(tokens)}")


def _keyed(path: Path, parsed: _Parsed, key: str, id_range: range, what: str) -> dict[int, tuple[int, list[str]]]:
    """The rows of section ``key`` by their id, each id checked to be in ``id_range`` and given once."""
    out: dict[int, tuple[int, list[str]]] = {}
    for lineno, tokens in parsed.rows[key]:
        ident = _integer(path, lineno, tokens[0], f"{key} id")
        if ident not in id_range:
            raise InstanceFormatError(path, lineno, f"{key}: unknown {what} id {ident}")
        if ident in out:
            raise InstanceFormatError(
                path, lineno, f"{key}: {what} id {ident} is repeated (first on line {out[ident][0]})"
            )
        out[ident] = (lineno, tokens[1:])
    return out


def _build_arrays(
    path: Path, parsed: _Parsed, counts: dict[str, int], capacity: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """Build: the arrays of the depot and the visits from the checked rows, each value checked with its line.

    Returns ``(coords, demand, service, available, day_length)``.
    """
    rows = parsed.rows
    n_visits, n_locations = counts["NUM_VISITS"], counts["NUM_LOCATIONS"]

    visit_ids = range(1, n_visits + 1)
    depot_line, depot_tokens = rows["DEPOTS"][0]
    depot_id = _integer(path, depot_line, depot_tokens[0], "depot id")
    if depot_id < 0:
        raise InstanceFormatError(path, depot_line, f"depot id {depot_id} is negative")
    # NUM_LOCATIONS rows (checked), each id once: as many locations as NUM_LOCATIONS says
    locations = _keyed(path, parsed, "LOCATION_COORD_SECTION", range(0, n_locations + depot_id + 1), "location")
    xy = {
        loc: (_number(path, ln, t[0], f"x of location {loc}"), _number(path, ln, t[1], f"y of location {loc}"))
        for loc, (ln, t) in locations.items()
    }
    dep_loc_line, dep_loc = rows["DEPOT_LOCATION_SECTION"][0]
    depot_location = _integer(path, dep_loc_line, dep_loc[1], "depot location")
    if depot_location not in xy:
        raise InstanceFormatError(
            path, dep_loc_line, f"depot location {depot_location} is not in LOCATION_COORD_SECTION"
        )

    demand_rows = _keyed(path, parsed, "DEMAND_SECTION", visit_ids, "visit")
    visit_loc_rows = _keyed(path, parsed, "VISIT_LOCATION_SECTION", visit_ids, "visit")
    duration_rows = _keyed(path, parsed, "DURATION_SECTION", visit_ids, "visit")
    avail_rows = _keyed(path, parsed, "TIME_AVAIL_SECTION", visit_ids, "visit")

    tw_line, tw = rows["DEPOT_TIME_WINDOW_SECTION"][0]
    day_open = _number(path, tw_line, tw[1], "depot opening time")
    day_close = _number(path, tw_line, tw[2], "depot closing time")
    if day_close <= 0 or day_close <= day_open:
        raise InstanceFormatError(path, tw_line, f"working day [{day_open:g}, {day_close:g}] is empty or non-positive")
    if day_open != 0:
        raise InstanceFormatError(path, tw_line, f"depot must open at time 0, opens at {day_open:g}")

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
        # the format writes deliveries as negative demands: the size is the absolute value
        # a size over the capacity is not a file error: the simulator rejects that request at its reveal
        demand[v] = abs(_number(path, ln, d_tok, f"demand of visit {v}"))
        ln, (s_tok,) = duration_rows[v]
        s = _number(path, ln, s_tok, f"service time of visit {v}")
        if s < 0:
            raise InstanceFormatError(path, ln, f"service time {s:g} of visit {v} is negative")
        service[v] = s
        ln, (a_tok,) = avail_rows[v]
        a = _number(path, ln, a_tok, f"availability time of visit {v}")
        if a < 0 or a > day_close:
            raise InstanceFormatError(
                path, ln, f"availability time {a:g} of visit {v} is outside the day [0, {day_close:g}]"
            )
        available[v] = a
    if not np.isfinite(coords).all() or np.abs(coords).max() > 1e150:
        raise InstanceFormatError(path, None, "coordinates are too large for distances to be finite")
    _check_day(path, coords, service, day_close, demand, capacity)
    return coords, demand, service, available, day_close


def read_instance(path: str | Path, name: str | None = None) -> Instance:
    """Read a Kilby/VRPTEST ``.vrp`` file with dynamic availability times.

    The format is described in ``docs/format.md``.  The file is parsed into
    headers and rows, each value is checked (with its line), then the
    :class:`Instance` is built, which checks the data once more as a whole.

    Raises
    ------
    InstanceFormatError
        For any malformed content, naming the file, line and problem (never
        quoting the file's text).
    UnknownInstanceError
        If ``path`` does not exist.
    """
    path = Path(path)
    parsed = _parse(path, _read_text(path))
    counts, capacity = _check_headers(path, parsed.headers)
    _check_sections(path, parsed, counts)
    coords, demand, service, available, day_close = _build_arrays(path, parsed, counts, capacity)
    headers = parsed.headers
    if name is None:
        name = printable(headers["NAME"][1]) if "NAME" in headers and headers["NAME"][1] else path.stem
    # every value the Instance checks was checked above with its line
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


def benchmark_name(text: str) -> str | None:
    """The benchmark ``text`` names (``c50``, ``c50D``, ``benchmark:c50`` -> ``c50``), else ``None``."""
    key = text.removeprefix(BENCHMARK_PREFIX)
    if key in BENCHMARKS:
        return key
    if key.endswith("D") and key[:-1] in BENCHMARKS:
        return key[:-1]
    return None


def shipped_path(name: str) -> Path:
    """Path of a shipped benchmark file (``c50`` -> ``.../c50D.vrp``)."""
    key = benchmark_name(name)
    if key is None:
        raise UnknownInstanceError(
            f"unknown instance {shorten(name)!r}: not a file and not one of the shipped benchmarks "
            f"({', '.join(BENCHMARKS)})"
        )
    return Path(str(resources.files("hyperdvrp") / "data" / "dvrp" / f"{key}D.vrp"))


def _looks_like_path(text: str) -> bool:
    return "/" in text or os.sep in text or text.startswith(".") or text.startswith("~") or bool(Path(text).suffix)


def resolve_instance(name_or_path: str | Path) -> tuple[str, Path]:
    """What ``name_or_path`` names: ``("benchmark", shipped file)`` or ``("file", path)``.

    * ``benchmark:c50`` is always the shipped benchmark;
    * a bare benchmark name (``c50``, or its file's stem ``c50D``) is the
      benchmark, unless a file of that name exists in the working directory:
      then it could be either, and :class:`AmbiguousInstanceError` asks for
      ``./c50`` or ``benchmark:c50``;
    * anything else (a :class:`~pathlib.Path`, a name with a ``/`` or a
      suffix) is a file.

    Raises
    ------
    AmbiguousInstanceError, UnknownInstanceError
    """
    if isinstance(name_or_path, Path):
        if not path_is_file(name_or_path):
            raise UnknownInstanceError(f"{shorten(name_or_path)}: no such file")
        return "file", name_or_path
    if not isinstance(name_or_path, str):
        raise TypeError(f"an instance is an Instance, a benchmark name or a path, got {type(name_or_path).__name__}")
    text = name_or_path
    if text.startswith(BENCHMARK_PREFIX):
        return "benchmark", shipped_path(text)
    bench = benchmark_name(text)
    if bench is not None and not _looks_like_path(text):
        if path_exists(text):
            raise AmbiguousInstanceError(
                f"{text!r} is both a shipped benchmark and a file in this folder: write ./{text} for the file "
                f"or {BENCHMARK_PREFIX}{bench} for the benchmark"
            )
        return "benchmark", shipped_path(bench)
    if path_is_file(text):
        return "file", Path(text)
    if path_exists(text):
        raise UnknownInstanceError(f"{shorten(text)}: is not a file")
    if _looks_like_path(text):
        raise UnknownInstanceError(f"{shorten(text)}: no such file")
    raise UnknownInstanceError(
        f"unknown instance {shorten(text)!r}: not a file and not one of the shipped benchmarks "
        f"({', '.join(BENCHMARKS)})"
    )


def load_instance(name_or_path: str | Path | Instance) -> Instance:
    """Load a shipped benchmark by name (``"c50"``) or any Kilby-format file by path.

    How a name is told from a path is :func:`resolve_instance`'s rule.
    """
    if isinstance(name_or_path, Instance):
        return name_or_path
    kind, path = resolve_instance(name_or_path)
    if kind == "benchmark":
        return read_instance(path, name=path.stem.removesuffix("D"))
    return read_instance(path)


def load_key(key: str) -> Instance:
    """Load what :func:`instance_key` returned: a benchmark name or an absolute path, never ambiguous.

    Workers load runs by key with this, whatever their working directory holds.
    """
    if key in BENCHMARKS:
        path = shipped_path(key)
        return read_instance(path, name=key)
    return read_instance(Path(key))


def instance_key(instance: str | Path) -> str:
    """The name a run of ``instance`` is stored under, which says what it was.

    A shipped benchmark is stored under its bare name (``c50``); a file under
    its absolute path (it starts with ``/``, so it can never pass for a
    benchmark), so that a later fit or summary, run from any directory, can
    read its requests back (the hyper-heuristic computes its features from them).

    Raises
    ------
    UnknownInstanceError, AmbiguousInstanceError, InstanceFormatError
        For a name that is neither a file nor a benchmark, one that is both,
        or a bad file.
    """
    kind, path = resolve_instance(instance)
    if kind == "benchmark":
        return path.stem.removesuffix("D")
    try:
        return str(path.resolve())
    except OSError as exc:
        raise UnknownInstanceError(f"{shorten(path)}: {exc.strerror or exc}") from None
