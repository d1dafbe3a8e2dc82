"""Dynamic days made like the benchmarks: generated from a seed, or from a static CVRPLIB instance.

The recipe (its sources and figures are in ``docs/generator.md``):

* **locations** on the integer grid ``[0, 1000]^2``, laid out as Uchoa et al.
  (2017) lay out the X instances, after Solomon's R/C/RC: ``uniform`` draws
  every customer uniformly; ``clustered`` draws 3 to 8 seeds uniformly and
  every other customer with a density proportional to
  ``sum_s exp(-d(x, s)/40)``; ``mixed`` makes half the customers clustered and
  half uniform;
* **the depot**, as Uchoa et al. place it: ``central`` at (500, 500) (the
  default), ``eccentric`` at the corner (0, 0), ``random`` uniform on the grid;
* **demands**: ``1-40`` integers uniform in 1..40 (the default); or three of
  Uchoa et al.'s distributions: ``unit`` (every demand 1: capacity counts
  stops), ``small-large`` (a share uniform in 70-95% of them in 1..10, the
  others in 50..100) and ``quadrant`` (51..100 in the quadrants of the grid's
  centre where ``x`` and ``y`` are both above it or both below, 1..50 in the
  other two); the capacity is ``capacity`` times the mean demand, rounded,
  never below the largest demand: a vehicle holds about ``capacity`` requests
  (the 21 benchmarks: 7.7 to 20.3, median 10.6);
* **the day**: ``T = floor(day_length * R)``, ``R`` the distance from the
  depot to its farthest request; every one of the 21 benchmarks has exactly
  ``T = floor(8 R)``;
* **service time**: one integer per day, ``round(0.226 R)``, the median of the
  benchmarks' ``u / R`` (0.009 to 0.37);
* **availability times**, integers: ``round(dynamism * N)`` requests, chosen at
  random, get a time uniform in ``1..floor(T/2)``: they arrive during the day,
  before the cut-off ``T_co = 0.5`` of the benchmarks; the others a time
  uniform in ``floor(T/2)+1..T-1``: by the Kilby/Montemanni convention they are
  left over from the previous day and known at ``t = 0``.  With ``dynamism =
  0.5`` every time is about uniform over the day, as in the benchmarks, where
  the share revealed during the day is 0.37 to 0.59.

The same arguments give the same :class:`Instance` and the same file bytes
(numpy's PCG64 from the seed; same numpy version).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from ._errors import HyperdvrpError, path_is_file, shorten
from ._instance import (
    Instance,
    InstanceDataError,
    InstanceFormatError,
    UnknownInstanceError,
    max_visits,
    unservable_problem,
)
from ._limits import check_seed

__all__ = [
    "GenerateError",
    "LAYOUTS",
    "DEPOTS",
    "DEMANDS",
    "DEFAULT_CAPACITY",
    "DEFAULT_DAY_LENGTH",
    "DEFAULT_DYNAMISM",
    "generate_day",
    "static_to_day",
]

#: the layouts of the customers: Solomon's R, C and RC, as Uchoa et al. draw them
LAYOUTS = ("uniform", "clustered", "mixed")
#: where the depot is: the grid's centre, its corner (0, 0), or uniform on it (Uchoa et al.'s C, E, R)
DEPOTS = ("central", "eccentric", "random")
#: the demand distributions: ours (uniform 1..40), then Uchoa et al.'s U, SL and Q
DEMANDS = ("1-40", "unit", "small-large", "quadrant")
#: vehicle capacity in mean demands: a vehicle holds about 10 requests (benchmarks' median 10.6)
DEFAULT_CAPACITY = 10.0
#: day length in distances from the depot to its farthest request (every benchmark: exactly 8)
DEFAULT_DAY_LENGTH = 8.0
#: share of the requests revealed during the day, before the cut-off (benchmarks: 0.37 to 0.59)
DEFAULT_DYNAMISM = 0.5
#: the grid side of the locations (Uchoa et al.'s X instances)
GRID = 1000
#: demands are integers uniform in 1..MAX_DEMAND
MAX_DEMAND = 40
#: service time per distance from the depot to the farthest request (median of the 21 benchmarks)
SERVICE_PER_RADIUS = 0.226
#: the cut-off ratio of the benchmarks: requests after it are known at the start
CUTOFF = 0.5
#: decay of the clusters' density, exp(-d / CLUSTER_DECAY) (Uchoa et al.)
CLUSTER_DECAY = 40.0
#: the shortest day the integer availability times fit in
MIN_DAY = 4


class GenerateError(HyperdvrpError, ValueError):
    """A parameter of the generator that makes no day (a negative size, an unknown layout, ...)."""


def _ratio(value: Any, what: str, *, low: float, high: float | None = None, open_low: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise GenerateError(f"{what} must be a number, got {type(value).__name__}")
    x = float(value)
    bad_low = x <= low if open_low else x < low
    if not math.isfinite(x) or bad_low or (high is not None and x > high):
        side = f"more than {low:g}" if open_low else f"at least {low:g}"
        bound = f"{side} and at most {high:g}" if high is not None else side
        raise GenerateError(f"{what} must be {bound}, got {x!r}")
    return x


def _uniform_points(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.integers(0, GRID + 1, size=(n, 2)).astype(np.float64)


def _clustered_points(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` points: 3..8 uniform seeds, the others drawn around them (density ~ sum_s exp(-d/40)).

    Around one seed that density has a distance ``r ~ Gamma(2, 40)`` and a
    uniform angle; a point off the grid is drawn again, its seed too, so the
    accepted points have the summed density restricted to the grid.
    """
    n_seeds = min(n, int(rng.integers(3, 9)))
    seeds = _uniform_points(rng, n_seeds)
    out = [seeds]
    need = n - n_seeds
    while need > 0:
        m = 2 * need + 16
        which = rng.integers(0, n_seeds, size=m)
        r = rng.gamma(2.0, CLUSTER_DECAY, size=m)
        theta = rng.uniform(0.0, 2.0 * math.pi, size=m)
        pts = np.rint(seeds[which] + np.column_stack((r * np.cos(theta), r * np.sin(theta))))
        pts = pts[((pts >= 0) & (pts <= GRID)).all(axis=1)][:need]
        out.append(pts)
        need -= len(pts)
    return np.concatenate(out)


def _locations(rng: np.random.Generator, n: int, layout: str) -> np.ndarray:
    if layout == "uniform":
        return _uniform_points(rng, n)
    if layout == "clustered":
        return _clustered_points(rng, n)
    half = n // 2
    return (
        np.concatenate((_clustered_points(rng, half), _uniform_points(rng, n - half)))
        if half
        else _uniform_points(rng, n)
    )


def _demands(rng: np.random.Generator, points: np.ndarray, kind: str) -> np.ndarray:
    """Integer demands of the customers at ``points``, drawn as :data:`DEMANDS` says (the module's docstring)."""
    n = len(points)
    if kind == "1-40":
        return rng.integers(1, MAX_DEMAND + 1, size=n).astype(np.float64)
    if kind == "unit":
        return np.ones(n)
    if kind == "small-large":
        small = rng.random(n) < rng.uniform(0.70, 0.95)
        return np.where(small, rng.integers(1, 11, size=n), rng.integers(50, 101, size=n)).astype(np.float64)
    centre = GRID / 2
    large = (points[:, 0] >= centre) == (points[:, 1] >= centre)
    return np.where(large, rng.integers(51, 101, size=n), rng.integers(1, 51, size=n)).astype(np.float64)


def _depot(rng: np.random.Generator, where: str) -> np.ndarray:
    if where == "central":
        return np.array([GRID / 2, GRID / 2])
    if where == "eccentric":
        return np.zeros(2)
    return _uniform_points(rng, 1)[0]


def _choice(value: Any, what: str, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise GenerateError(f"unknown {what} {shorten(str(value))!r}; the {what}s are {', '.join(choices)}")
    return str(value)


def _suffix(depot: str, demands: str) -> str:
    """What a default name adds for a depot or demands other than the defaults."""
    return (f"-{depot}" if depot != DEPOTS[0] else "") + (f"-{demands}" if demands != DEMANDS[0] else "")


def _availability(rng: np.random.Generator, n: int, day: float, dynamism: float) -> np.ndarray:
    """Integer availability times: ``round(dynamism * n)`` in ``1..floor(T/2)``, the rest after the cut-off."""
    half = math.floor(day * CUTOFF)
    last = math.ceil(day) - 1
    dynamic = np.zeros(n, dtype=bool)
    dynamic[rng.permutation(n)[: round(dynamism * n)]] = True
    a = np.where(
        dynamic,
        rng.integers(1, half + 1, size=n),
        rng.integers(half + 1, last + 1, size=n),
    )
    return a.astype(np.float64)


def _radius(coords: np.ndarray) -> float:
    return float(np.hypot(*(coords[1:] - coords[0]).T).max())


def _day_of(radius: float, day_length: float, what: str) -> float:
    day = math.floor(day_length * radius)
    if day < MIN_DAY:
        raise GenerateError(
            f"{what}: the day would last {day_length:g} x {radius:g} (the distance to the farthest request), "
            f"less than {MIN_DAY} time units; give a longer --day-length"
        )
    return float(day)


def _count(n: Any) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise GenerateError(f"the number of requests must be an integer, got {type(n).__name__}")
    n = int(n)
    limit = max_visits()
    if n < 1 or n > limit:
        raise GenerateError(f"the number of requests must be 1 to {limit} (the visit limit), got {n}")
    return n


def generate_day(
    n: int,
    *,
    layout: str = "uniform",
    seed: int = 0,
    capacity: float = DEFAULT_CAPACITY,
    day_length: float = DEFAULT_DAY_LENGTH,
    dynamism: float = DEFAULT_DYNAMISM,
    depot: str = "central",
    demands: str = "1-40",
    name: str | None = None,
) -> Instance:
    """A dynamic day of ``n`` requests made by the benchmarks' recipe (the module's docstring).

    Parameters
    ----------
    n
        Number of requests, 1 to the visit limit (10,000 by default).
    layout
        ``uniform``, ``clustered`` or ``mixed`` (Solomon's R, C, RC).
    seed
        The day's random seed: the same arguments give the same day.
    capacity
        Vehicle capacity in mean demands: ``Q = round(capacity * mean demand)``.
    day_length
        ``T = floor(day_length * R)``, ``R`` the distance from the depot to the farthest request.
    dynamism
        Share of the requests revealed during the day (before the cut-off ``0.5 T``):
        exactly ``round(dynamism * n)`` of them.
    depot
        ``central``, ``eccentric`` (the grid's corner) or ``random`` (Uchoa et al.'s C, E, R).
    demands
        ``1-40``, ``unit``, ``small-large`` or ``quadrant`` (:data:`DEMANDS`).
    name
        Instance name; default ``<layout>-n<n>-s<seed>``, then ``-<depot>`` and ``-<demands>`` where
        they are not the defaults.

    Raises
    ------
    GenerateError
        For a parameter that makes no day.
    """
    n = _count(n)
    layout = _choice(layout, "layout", LAYOUTS)
    depot = _choice(depot, "depot", DEPOTS)
    demands = _choice(demands, "demand distribution", DEMANDS)
    seed = check_seed(seed)
    capacity = _ratio(capacity, "capacity", low=0.0)
    day_length = _ratio(day_length, "day length", low=0.0)
    dynamism = _ratio(dynamism, "dynamism", low=0.0, high=1.0, open_low=False)
    rng = np.random.default_rng(seed)
    points = _locations(rng, n, layout)
    demand = np.concatenate(([0.0], _demands(rng, points, demands)))
    coords = np.concatenate(([_depot(rng, depot)], points))  # drawn last: the default days stay as they were
    radius = _radius(coords)
    if radius == 0:  # every customer drawn on the depot
        radius = 1.0
    day = _day_of(radius, day_length, "generate")
    service = np.full(n + 1, float(round(SERVICE_PER_RADIUS * radius)))
    service[0] = 0.0
    available = np.concatenate(([0.0], _availability(rng, n, day, dynamism)))
    q = float(max(1, round(capacity * float(demand[1:].mean())), demand.max()))
    problem = unservable_problem(coords, service, day, demand, q)
    if problem:
        raise GenerateError(f"generate: {problem}; give a larger --capacity or --day-length")
    return Instance(
        name=name if name is not None else f"{layout}-n{n}-s{seed}" + _suffix(depot, demands),
        capacity=q,
        day_length=day,
        coords=coords,
        demand=demand,
        service=service,
        available=available,
        source="generated",
    )


def _read_cvrplib(path: Path) -> dict[str, Any]:
    import vrplib

    if not path_is_file(path):
        raise UnknownInstanceError(f"{shorten(path)}: no such file")
    try:
        with path.open(encoding="utf-8-sig") as fh:
            head = fh.read(16)
    except UnicodeDecodeError:
        raise InstanceFormatError(path, None, "not a text file; --from takes a CVRPLIB instance") from None
    except OSError as exc:
        raise InstanceFormatError(path, None, exc.strerror or type(exc).__name__) from None
    if head.startswith("VRPTEST"):
        raise InstanceFormatError(
            path, None, "this is already a dynamic day (Kilby/VRPTEST format); --from takes a static CVRPLIB instance"
        )
    try:
        data: dict[str, Any] = vrplib.read_instance(path, compute_edge_weights=False)
    except (RuntimeError, ValueError, KeyError, IndexError, TypeError, AttributeError):
        raise InstanceFormatError(
            path, None, "not a CVRPLIB instance the vrplib package can read (NAME, TYPE: CVRP, sections, EOF)"
        ) from None
    except OSError as exc:
        raise InstanceFormatError(path, None, exc.strerror or type(exc).__name__) from None
    return data


def _cvrplib_arrays(path: Path, data: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, float, np.ndarray | None]:
    """``(coords, demand, capacity, service or None)`` of a CVRPLIB instance, depot first."""
    kind = str(data.get("type", "CVRP")).split()[0].upper() if data.get("type") is not None else "CVRP"
    if kind != "CVRP":
        raise InstanceFormatError(path, None, f"TYPE is {shorten(kind)}, not CVRP; --from takes a CVRP instance")
    for key, label in (("node_coord", "NODE_COORD_SECTION"), ("demand", "DEMAND_SECTION"), ("capacity", "CAPACITY")):
        if key not in data:
            raise InstanceFormatError(
                path, None, f"no {label}; a dynamic day needs coordinates, demands and a capacity"
            )
    try:
        xy = np.asarray(data["node_coord"], dtype=np.float64)
        demand = np.asarray(data["demand"], dtype=np.float64).reshape(-1)
        capacity = float(data["capacity"])
        depots = np.asarray(data.get("depot", []), dtype=np.int64).reshape(-1)
    except (TypeError, ValueError):
        raise InstanceFormatError(path, None, "coordinates, demands, capacity and depot must be numbers") from None
    n_nodes = xy.shape[0] if xy.ndim == 2 else 0
    if xy.ndim != 2 or xy.shape[1] != 2 or n_nodes < 2:
        raise InstanceFormatError(
            path, None, "NODE_COORD_SECTION must give x and y of the depot and at least one customer"
        )
    if demand.shape[0] != n_nodes:
        raise InstanceFormatError(path, None, f"DEMAND_SECTION has {demand.shape[0]} rows for {n_nodes} nodes")
    if len(depots) != 1:
        raise InstanceFormatError(
            path, None, f"DEPOT_SECTION gives {len(depots)} depots; a dynamic day has exactly one"
        )
    depot = int(depots[0])
    if not 0 <= depot < n_nodes:
        raise InstanceFormatError(path, None, f"the depot {depot + 1} is not a node of NODE_COORD_SECTION")
    if not np.isfinite(xy).all() or not np.isfinite(demand).all():
        raise InstanceFormatError(path, None, "coordinates and demands must be finite numbers")
    if (demand < 0).any():
        raise InstanceFormatError(path, None, f"the demand of node {int(np.argmax(demand < 0)) + 1} is negative")
    if not math.isfinite(capacity) or capacity <= 0:
        raise InstanceFormatError(path, None, f"CAPACITY must be positive, got {capacity:g}")
    if n_nodes - 1 > max_visits():
        raise InstanceFormatError(path, None, f"{n_nodes - 1} customers are more than the {max_visits()} supported")
    order = np.concatenate(([depot], np.delete(np.arange(n_nodes), depot)))
    service = None
    if data.get("service_time") is not None:
        try:
            s = np.broadcast_to(np.asarray(data["service_time"], dtype=np.float64), (n_nodes,))
        except ValueError:
            raise InstanceFormatError(path, None, "SERVICE_TIME must be one number or one per node") from None
        service = np.array(s[order])
        service[0] = 0.0
    demand = demand[order]
    demand[0] = 0.0
    return xy[order], demand, capacity, service


def static_to_day(
    path: str | os.PathLike[str],
    *,
    seed: int = 0,
    day_length: float | None = None,
    dynamism: float = DEFAULT_DYNAMISM,
) -> Instance:
    """A static CVRPLIB instance (read with ``vrplib``) made a dynamic day.

    Node ``i`` of the day is the ``i``-th customer of the file (the depot
    removed).  Coordinates, demands and the capacity are the file's; distances
    are this project's unrounded Euclidean ones.  The service times are the
    file's ``SERVICE_TIME`` if it has one, else the generator's
    ``round(0.226 R)``; the day ``T = floor(day_length * R)``, and when
    ``day_length`` is ``None`` the file's ``DISTANCE`` (its route-length
    limit) if it has one, else ``floor(8 R)``.  The availability times are the
    generator's, from ``seed`` and ``dynamism``.

    Raises
    ------
    UnknownInstanceError
        If ``path`` is not a file.
    InstanceFormatError
        For a file that is not a CVRP instance with coordinates and one depot.
    GenerateError
        For a parameter that makes no day.
    """
    path = Path(path)
    seed = check_seed(seed)
    dynamism = _ratio(dynamism, "dynamism", low=0.0, high=1.0, open_low=False)
    if day_length is not None:
        day_length = _ratio(day_length, "day length", low=0.0)
    data = _read_cvrplib(path)
    coords, demand, capacity, service = _cvrplib_arrays(path, data)
    radius = _radius(coords) or 1.0
    n = coords.shape[0] - 1
    if day_length is None and data.get("distance") is not None:
        limit = float(data["distance"])
        if not math.isfinite(limit) or limit < MIN_DAY:
            raise InstanceFormatError(path, None, f"DISTANCE {limit:g} cannot be the length of a day")
        day = float(limit)
    else:
        day = _day_of(radius, DEFAULT_DAY_LENGTH if day_length is None else day_length, shorten(path))
    if service is None:
        service = np.full(n + 1, float(round(SERVICE_PER_RADIUS * radius)))
        service[0] = 0.0
    rng = np.random.default_rng(seed)
    available = np.concatenate(([0.0], _availability(rng, n, day, dynamism)))
    problem = unservable_problem(coords, service, day, demand, capacity)
    if problem:
        raise InstanceFormatError(path, None, problem)
    name = str(data.get("name") or path.stem)
    try:
        return Instance(
            name=name,
            capacity=capacity,
            day_length=day,
            coords=coords,
            demand=demand,
            service=service,
            available=available,
            source=str(path),
        )
    except InstanceDataError as exc:
        raise InstanceFormatError(path, None, str(exc)) from None
