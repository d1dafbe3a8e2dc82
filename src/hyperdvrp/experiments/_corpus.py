"""A corpus of days to learn a choice from: the benchmarks, variants of them, and generated days.

Twenty-one days are too few to fit a choice among several arms, so the
corpus adds days that are real days (the simulator takes them as it takes a
benchmark) built deterministically from a short *day key*, which is what the
results store records as the run's instance::

    c100                                          a shipped benchmark
    day:variant:c100:seed=3:cutoff=0.7:capacity=1.5
    day:gen:clustered:n=200:seed=4:dynamism=0.5:capacity=10
    day:gen:mixed:n=150:seed=1001:dynamism=0.7:capacity=5:depot=eccentric:demands=quadrant

* A **variant** keeps the benchmark's locations, demands and service times,
  draws every request's availability time uniformly over the day (the
  benchmarks' own times are close to uniform: 41-63% of them fall after
  half the day) with the key's seed, scales the capacity (never below the
  largest demand) and moves the cut-off.
* A **generated** day (``uniform``, ``clustered`` or ``mixed`` locations,
  Solomon's R, C and RC) is :func:`hyperdvrp.core.generate_day`'s, with the
  key's size, seed, degree of dynamism and capacity (in mean demands), and
  its depot and demand distribution where the key names them.

Because a day is rebuilt from its key, the store alone says what every run
was, on any machine, and Dask workers need no shared files.  Every day
records its *source* (the benchmark a variant comes from, or the generator's
layout, depot and demands), so a hold-out can leave a benchmark out with all
its variants.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import cache

import numpy as np

from ..core._errors import HyperdvrpError, shorten
from ..core._generate import DEFAULT_CAPACITY, DEFAULT_DYNAMISM, DEMANDS, DEPOTS, LAYOUTS, generate_day
from ..core._instance import BENCHMARKS, Instance, load_key

__all__ = [
    "DAY_PREFIX",
    "LAYOUTS",
    "CorpusDay",
    "CORPORA",
    "CorpusError",
    "corpus",
    "corpus_of",
    "days_below",
    "default_corpus",
    "load_day",
    "parse_day",
    "wide_corpus",
]

DAY_PREFIX = "day:"
_CUTOFFS = (0.5, 0.6, 0.7, 0.8, 0.9)
_CAPACITIES = (0.75, 1.0, 1.5)
_DYNAMISMS = (0.3, 0.5, 0.7, 0.9)
_GEN_CAPACITIES = (5.0, 10.0, 20.0)  # in mean demands: 5 to 20 stops a vehicle


class CorpusError(HyperdvrpError):
    """A day key that names no day."""


@dataclass(frozen=True)
class CorpusDay:
    """One day of the corpus: its key, its source (for grouped hold-out), its family and its cut-off."""

    key: str
    source: str
    family: str  # "benchmark", "variant" or "generated"
    cutoff: float
    layout: str  # "benchmark" for the benchmarks and their variants, else the generator's layout


#: the fields a day key of each kind may have
_FIELDS = {
    "variant": ("seed", "cutoff", "capacity"),
    "gen": ("n", "seed", "dynamism", "capacity", "depot", "demands"),
}


def _fields(key: str, parts: list[str], kind: str) -> dict[str, str]:
    out = {}
    for part in parts:
        name, eq, value = part.partition("=")
        if not eq:
            raise CorpusError(f"day key {shorten(key)!r}: expected NAME=VALUE, got {shorten(part)!r}")
        if name not in _FIELDS[kind]:
            raise CorpusError(
                f"day key {shorten(key)!r}: a {kind} day has no field {shorten(name)!r}; "
                f"its fields are {', '.join(_FIELDS[kind])}"
            )
        out[name] = value
    return out


def _generated_source(layout: str, depot: str, demands: str) -> str:
    """A generated day's source: its layout, and its depot and demands unless they are the defaults."""
    if (depot, demands) == (DEPOTS[0], DEMANDS[0]):
        return f"gen-{layout}"
    return f"gen-{layout}-{depot}-{demands}"


def parse_day(key: str) -> CorpusDay:
    """What ``key`` names (a benchmark or a ``day:`` key), without building the day."""
    if key in BENCHMARKS:
        return CorpusDay(key, key, "benchmark", 0.5, "benchmark")
    if not key.startswith(DAY_PREFIX):
        raise CorpusError(f"{shorten(key)!r} is neither a benchmark nor a day key ({DAY_PREFIX}variant:... or gen:...)")
    kind, *rest = key[len(DAY_PREFIX) :].split(":")
    try:
        if kind == "variant" and rest and rest[0] in BENCHMARKS:
            f = _fields(key, rest[1:], kind)
            int(f["seed"]), float(f["capacity"])
            return CorpusDay(key, rest[0], "variant", float(f["cutoff"]), "benchmark")
        if kind == "gen" and rest and rest[0] in LAYOUTS:
            f = _fields(key, rest[1:], kind)
            int(f["n"]), int(f["seed"]), float(f.get("dynamism", 0)), float(f.get("capacity", 0))
            depot, demands = f.get("depot", DEPOTS[0]), f.get("demands", DEMANDS[0])
            if depot in DEPOTS and demands in DEMANDS:
                return CorpusDay(key, _generated_source(rest[0], depot, demands), "generated", 0.5, rest[0])
    except (KeyError, ValueError):
        pass
    raise CorpusError(
        f"day key {shorten(key)!r}: expected {DAY_PREFIX}variant:BENCHMARK:seed=K:cutoff=X:capacity=S or "
        f"{DAY_PREFIX}gen:LAYOUT:n=N:seed=K[:dynamism=D:capacity=C:depot=DEPOT:demands=DEMANDS] (layouts "
        f"{', '.join(LAYOUTS)}; depots {', '.join(DEPOTS)}; demands {', '.join(DEMANDS)})"
    )


def _rng(*parts: object) -> np.random.Generator:
    return np.random.default_rng([zlib.crc32(str(p).encode()) for p in parts])


def _variant(key: str, source: str, seed: int, capacity_scale: float) -> Instance:
    base = load_key(source)
    rng = _rng("variant", source, seed)
    available = rng.uniform(0.0, base.day_length, size=base.n_requests + 1)
    available[0] = 0.0
    capacity = max(base.capacity * capacity_scale, float(base.demand.max()))
    return Instance(
        name=key,
        capacity=capacity,
        day_length=base.day_length,
        coords=base.coords,
        demand=base.demand,
        service=base.service,
        available=available,
        source=key,
    )


@cache
def load_day(key: str) -> Instance:
    """The day a key names: a benchmark, a file's absolute path (:func:`load_key`), or a ``day:`` key."""
    if not key.startswith(DAY_PREFIX):
        return load_key(key)
    day = parse_day(key)
    kind = "variant" if day.family == "variant" else "gen"
    f = _fields(key, key[len(DAY_PREFIX) :].split(":")[2:], kind)
    if day.family == "variant":
        return _variant(key, day.source, int(f["seed"]), float(f["capacity"]))
    return generate_day(
        int(f["n"]),
        layout=day.layout,
        seed=int(f["seed"]),
        capacity=float(f.get("capacity", DEFAULT_CAPACITY)),
        dynamism=float(f.get("dynamism", DEFAULT_DYNAMISM)),
        depot=f.get("depot", DEPOTS[0]),
        demands=f.get("demands", DEMANDS[0]),
        name=key,
    )


def days_below(days: Sequence[CorpusDay], below: int | None) -> list[CorpusDay]:
    """The days of fewer than ``below`` requests, in order (every day when ``below`` is ``None``)."""
    return list(days) if below is None else [d for d in days if load_day(d.key).n_requests < below]


def default_corpus(
    variants: int = 12,
    generated: int = 36,
    sizes: tuple[int, ...] = (100, 150, 200, 300),
    city: int = 6,
    city_sizes: tuple[int, ...] = (500, 1000),
) -> list[CorpusDay]:
    """The corpus ``experiment run --corpus`` runs: 21 benchmarks, ``variants`` of each, generated days.

    Variant ``k`` of a benchmark has seed ``k``, the cut-off ``0.5 + 0.1 (k mod 5)`` and the capacity
    scaled by 0.75, 1 or 1.5 (``k mod 3``), so each benchmark has every cut-off and every capacity.
    Generated day ``k`` cycles through the layouts, the ``sizes``, degrees of dynamism 0.3-0.9 and
    capacities of 5, 10 and 20 mean demands; then ``city`` days of a city's size (``city_sizes``,
    seeds after theirs) cycle through the layouts and sizes at 20 mean demands (at 5, a 1,000-request
    day would be 200 routes).  The defaults make 21 + 252 + 36 + 6 = 315 days.
    """
    generated_keys = []
    for k in range(generated + city):
        layout = LAYOUTS[k % len(LAYOUTS)]
        dynamism = _DYNAMISMS[k % len(_DYNAMISMS)]
        if k < generated:
            n = sizes[(k // len(LAYOUTS)) % len(sizes)]
            capacity = _GEN_CAPACITIES[(k // 2) % len(_GEN_CAPACITIES)]
        else:
            n = city_sizes[((k - generated) // len(LAYOUTS)) % len(city_sizes)]
            capacity = _GEN_CAPACITIES[-1]
        generated_keys.append(f"{DAY_PREFIX}gen:{layout}:n={n}:seed={k}:dynamism={dynamism:g}:capacity={capacity:g}")
    # variant seed by variant seed, the generated days spread among them: a run stopped
    # half-way has covered every source and every family alike
    keys = list(BENCHMARKS)
    per_round = -(-generated // variants) if variants else generated
    for k in range(1, variants + 1):
        cutoff = _CUTOFFS[k % len(_CUTOFFS)]
        capacity = _CAPACITIES[k % len(_CAPACITIES)]
        keys += [f"{DAY_PREFIX}variant:{s}:seed={k}:cutoff={cutoff:g}:capacity={capacity:g}" for s in BENCHMARKS]
        keys += generated_keys[(k - 1) * per_round : k * per_round]
    keys += generated_keys[variants * per_round :]
    return [parse_day(key) for key in keys]


def city_corpus() -> list[CorpusDay]:
    """The default corpus and 30 more days of a city's size: 345 days, 36 of 500 or 1,000 requests.

    The default corpus has 6 such days among 315, too few for a choice to learn where the arms
    built for a city's volume win; the 30 more continue its city days (the same recipe, the next
    seeds), so the first 315 days are the default corpus's and their stored runs count.
    """
    return default_corpus(city=36)


def wide_corpus(per_source: int = 6) -> list[CorpusDay]:
    """The city corpus and ``per_source`` generated days of each of 33 more sources: 543 days of 57 sources.

    A new source is a layout with a depot and a demand distribution of Uchoa et al.'s X instances
    other than the default pair (central, 1-40): 3 layouts x 3 depots x 4 demands, less the 3
    sources the city corpus has.  The selectors learn more from more sources than from more days
    of a source (``docs/portfolio_city/learning_curve.md``), so each has a few days, of 100 to 200
    requests, where the arms' choice pays most: day ``j`` of a source has ``(100, 150, 200)[j mod 3]``
    requests, the capacity of 5, 10 or 20 mean demands (``j // 2 mod 3``) and the degree of
    dynamism 0.3-0.9 (``j mod 4``).  Day ``j`` of every source comes before day ``j + 1`` of any, and
    the seeds (from 1000) are every day's own, so no two days share their customers.
    """
    sources = [
        (layout, depot, demands)
        for depot in DEPOTS
        for demands in DEMANDS
        for layout in LAYOUTS
        if (depot, demands) != (DEPOTS[0], DEMANDS[0])
    ]
    keys: list[str] = []
    for j in range(per_source):
        n = (100, 150, 200)[j % 3]
        capacity = _GEN_CAPACITIES[(j // 2) % len(_GEN_CAPACITIES)]
        dynamism = _DYNAMISMS[j % len(_DYNAMISMS)]
        for layout, depot, demands in sources:
            seed = 1000 + len(keys)
            keys.append(
                f"{DAY_PREFIX}gen:{layout}:n={n}:seed={seed}:dynamism={dynamism:g}:capacity={capacity:g}"
                f":depot={depot}:demands={demands}"
            )
    return city_corpus() + [parse_day(key) for key in keys]


#: the corpora ``experiment run --corpus NAME`` runs, by name
CORPORA = {"default": default_corpus, "city": city_corpus, "wide": wide_corpus}


def corpus(name: str) -> list[CorpusDay]:
    """The corpus called ``name`` (:data:`CORPORA`)."""
    if name not in CORPORA:
        raise CorpusError(f"no corpus is called {shorten(name)!r}; the corpora are {', '.join(CORPORA)}")
    return CORPORA[name]()


def corpus_of(keys: Iterable[str]) -> str | None:
    """The corpus whose days are exactly these, by name; ``None`` if none is (a part of one is not the corpus)."""
    wanted = set(keys)
    return next((name for name, make in CORPORA.items() if wanted == {d.key for d in make()}), None)
