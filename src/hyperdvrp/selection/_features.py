"""Features of the requests known at the start of the day (the paper's Table 2).

The hyper-heuristic picks MEMSO or 2MPSO *before* the day starts, so the only
information it can use is the set of requests known at ``t = 0`` (those left
over from the previous day, see :func:`hyperdvrp.core._simulation.known_at_start`).
This module turns that set into the paper's twelve numbers:

``mu_x, sd_x, skew_x, mu_y, sd_y, skew_y``
    Mean, sample standard deviation (``ddof=1``) and skewness (the biased
    ``g1`` estimator, :func:`scipy.stats.skew`'s default) of the request
    coordinates after min-max scaling to ``[0, 1]`` over a *frame*, which the
    convention fixes (:data:`CONVENTIONS`):

    ``"morning"``
        the bounding box of the depot and the requests known at ``t = 0``,
        or a service area the user declares for the day.  Only what is known
        in the morning enters, so it is the convention for choosing an
        algorithm for a day that is not over yet.
    ``"paper"``
        the bounding box of *all* the day's locations, depot included, later
        requests too.  It reproduces the paper's Table 2, and is kept, under
        this name, for reproducing the paper; it reads the future.
``mu_s, sd_s, skew_s``
    The same three moments of ``demand / capacity``, so that volume is
    measured in vehicle loads.
``m_v``
    ``ceil(total known demand / capacity)``: a lower bound on the vehicles
    needed for the known requests.
``k_gap``
    The number of spatial clusters of the known requests, estimated by the gap
    statistic (:func:`gap_statistic`).
``nc``
    ``|1 - m_v / k_gap|``: large when the number of vehicles the volume needs
    does not match the number of clusters, i.e. when the requests cannot be
    split among vehicles cluster by cluster.

With these definitions the nine moments reproduce the paper's Table 2 to two
decimals for all 21 benchmarks.  ``k_gap`` (hence ``nc``) depends on the
random uniform reference sets and on k-means' random starts, so it reproduces
the paper for most, not all, instances; it is seedable through
``random_state``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
from scipy.stats import skew

from ..core._errors import HyperdvrpError
from ..core._instance import BENCHMARKS, Instance, load_instance
from ..core._simulation import known_at_start
from ..core.constants import ROUNDING

__all__ = [
    "CONVENTIONS",
    "FEATURES",
    "MOMENTS",
    "DEFAULT_K_MAX",
    "DEFAULT_N_REFS",
    "compute_features",
    "day_features",
    "feature_table",
    "gap_statistic",
    "gap_curve",
]

#: the twelve features, in the order of the table the CLI prints
FEATURES: tuple[str, ...] = (
    "mu_x",
    "sd_x",
    "skew_x",
    "mu_y",
    "sd_y",
    "skew_y",
    "mu_s",
    "sd_s",
    "skew_s",
    "m_v",
    "k_gap",
    "nc",
)

#: how coordinates are scaled: from the morning's information only, or the paper's whole-day frame
CONVENTIONS: tuple[str, ...] = ("morning", "paper")

#: the nine moments (the features that do not depend on the gap statistic)
MOMENTS: tuple[str, ...] = FEATURES[:9]

#: the largest number of clusters the gap statistic considers (also capped at n - 1)
DEFAULT_K_MAX = 10

#: number of uniform reference sets of the gap statistic
DEFAULT_N_REFS = 50

#: k-means initialisations per fit.  One k-means++ start is R's ``kmeans`` default
#: (``nstart = 1``) and keeps the 21 benchmarks within about two seconds; more
#: starts were tried (3) and did not make ``k_gap`` closer to the paper, because
#: the spread comes from the random reference sets, not from k-means' local optima.
N_INIT = 1


# --------------------------------------------------------------------------- gap statistic


def _log_wk(points: np.ndarray, k: int, seed: int) -> float:
    """``log W_k``: log of k-means' pooled within-cluster sum of squares.

    Tibshirani et al. (2001) define ``W_k = sum_r D_r / (2 n_r)`` with ``D_r``
    the sum of the *squared* pairwise distances in cluster ``r``, which is
    exactly the within-cluster sum of squares, i.e. k-means' ``inertia_``.
    """
    from sklearn.cluster import KMeans

    if k == 1:
        # no need to run k-means for a single cluster
        w = float(((points - points.mean(axis=0)) ** 2).sum())
    else:
        w = float(KMeans(n_clusters=k, n_init=N_INIT, random_state=seed).fit(points).inertia_)
    # identical points give W = 0; keep the logarithm finite so the rule still applies
    return math.log(max(w, 1e-300))


def _single_thread():
    """Run k-means on one thread.

    The point sets are tiny (tens of points), so OpenMP threads only add
    synchronisation; on a busy machine their spin-waits made the 21
    benchmarks take 30 s instead of 2 s.
    """
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1)


def _prepare(points, k_max: int | None, n_refs: int, random_state):
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[0] < 2:
        raise ValueError(f"gap statistic needs an (n >= 2, d) array of points, got shape {pts.shape}")
    if n_refs < 1:
        raise ValueError("n_refs must be at least 1")
    n = pts.shape[0]
    k_max = DEFAULT_K_MAX if k_max is None else int(k_max)
    if k_max < 1:
        raise ValueError("k_max must be at least 1")
    # k-means with k = n is degenerate (W = 0), so cap at n - 1 (but allow k = 1)
    k_max = max(1, min(k_max, n - 1))
    rng = np.random.default_rng(random_state)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    # all reference sets are drawn up front, so that the result does not depend on
    # how many k were evaluated (early stopping below gives the same answer as the
    # full curve)
    refs = lo + rng.random((n_refs, n, pts.shape[1])) * (hi - lo)
    # one k-means seed per (reference set, k), also fixed up front
    seeds = rng.integers(0, 2**31 - 1, size=(n_refs + 1, k_max + 1))
    return pts, k_max, refs, seeds


def _gap_at(pts, refs, seeds, k):
    """``Gap(k)`` and ``s(k)`` (Tibshirani et al. 2001, eq. 3 and step 3)."""
    log_w = _log_wk(pts, k, int(seeds[0, k]))
    ref_log_w = np.array([_log_wk(r, k, int(seeds[b + 1, k])) for b, r in enumerate(refs)])
    b = ref_log_w.size
    gap = float(ref_log_w.mean() - log_w)
    # sd with 1/B as in the paper, inflated by sqrt(1 + 1/B) for the simulation error
    s = float(ref_log_w.std(ddof=0) * math.sqrt(1.0 + 1.0 / b))
    return gap, s


def gap_curve(
    points,
    k_max: int | None = DEFAULT_K_MAX,
    n_refs: int = DEFAULT_N_REFS,
    random_state=0,
) -> tuple[np.ndarray, np.ndarray]:
    """The whole gap curve: ``Gap(k)`` and ``s(k)`` for ``k = 1..k_max``.

    For diagnostics and plots; :func:`gap_statistic` gives the same choice but
    stops as soon as the rule is met, which is several times faster.

    Returns
    -------
    gap, s : numpy.ndarray
        Arrays of length ``k_max`` (after capping at ``n - 1``); index ``i`` is ``k = i + 1``.
    """
    pts, k_max, refs, seeds = _prepare(points, k_max, n_refs, random_state)
    with _single_thread():
        out = np.array([_gap_at(pts, refs, seeds, k) for k in range(1, k_max + 1)])
    return out[:, 0], out[:, 1]


def gap_statistic(
    points,
    k_max: int | None = DEFAULT_K_MAX,
    n_refs: int = DEFAULT_N_REFS,
    random_state=0,
) -> int:
    """Estimate the number of clusters with the gap statistic (Tibshirani et al. 2001).

    ``Gap(k) = E*[log W*_k] - log W_k`` compares the k-means within-cluster
    dispersion ``W_k`` of the points with its expectation under a null
    reference of no clustering: ``n_refs`` sets of as many points drawn
    uniformly over the points' bounding box (Tibshirani et al.'s option (a)).  The
    estimate is the smallest ``k`` with ``Gap(k) >= Gap(k+1) - s(k+1)``, where
    ``s(k) = sd_k * sqrt(1 + 1/B)`` accounts for the simulation error of the
    reference expectation.  If no ``k < k_max`` satisfies the rule, ``k_max``
    is returned.

    Parameters
    ----------
    points
        ``(n, d)`` array of points, ``n >= 2``.
    k_max
        Largest number of clusters considered; capped at ``n - 1``.
    n_refs
        Number ``B`` of uniform reference sets.
    random_state
        Seed (or :class:`numpy.random.Generator`) of the reference sets and of
        k-means' initialisations; the same seed gives the same answer.

    Returns
    -------
    int
        The estimated number of clusters, ``1 <= k <= k_max``.

    Notes
    -----
    k-means is scikit-learn's (k-means++ start, one initialisation, Lloyd
    iterations).  Every reference set is drawn before any k is evaluated, so
    stopping at the first ``k`` that satisfies the rule gives exactly what
    evaluating the whole curve (:func:`gap_curve`) would give.
    """
    pts, k_max, refs, seeds = _prepare(points, k_max, n_refs, random_state)
    if k_max == 1:
        return 1
    with _single_thread():
        prev = _gap_at(pts, refs, seeds, 1)
        for k in range(1, k_max):
            nxt = _gap_at(pts, refs, seeds, k + 1)
            if prev[0] >= nxt[0] - nxt[1]:
                return k
            prev = nxt
    return k_max


# --------------------------------------------------------------------------- features


def _scaled(points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``points`` min-max scaled per axis to the frame ``[lo, hi]``."""
    span = np.where(hi > lo, hi - lo, 1.0)  # a degenerate axis maps to 0, not NaN
    return (points - lo) / span


def _frame(points: np.ndarray, area: Sequence[float] | None) -> tuple[np.ndarray, np.ndarray]:
    """``(lo, hi)``: the declared area ``(xmin, ymin, xmax, ymax)``, else the bounding box of ``points``."""
    if area is not None:
        xmin, ymin, xmax, ymax = (float(v) for v in area)
        if not all(math.isfinite(v) for v in (xmin, ymin, xmax, ymax)) or xmax <= xmin or ymax <= ymin:
            raise HyperdvrpError(
                f"area must be XMIN,YMIN,XMAX,YMAX with XMIN < XMAX and YMIN < YMAX, got {tuple(area)}"
            )
        return np.array([xmin, ymin]), np.array([xmax, ymax])
    return points.min(axis=0), points.max(axis=0)


def _moments(v: np.ndarray) -> tuple[float, float, float]:
    """Mean, sample sd (ddof=1) and biased skewness g1 of ``v``.

    NaN where undefined (no value; one value for sd and skewness).  A constant
    sample has skewness 0/0; it is taken as symmetric (0) so that, e.g., an
    instance whose known requests all have the same demand still has a
    usable ``skew_s``.
    """
    n = v.size
    mean = float(v.mean()) if n else math.nan
    sd = float(v.std(ddof=1)) if n > 1 else math.nan
    if n < 2:
        g1 = math.nan
    elif np.ptp(v) == 0.0:
        g1 = 0.0
    else:
        g1 = float(skew(v))
    return mean, sd, g1


def day_features(
    depot: Sequence[float],
    capacity: float,
    coords: np.ndarray,
    demand: np.ndarray,
    *,
    area: Sequence[float] | None = None,
    random_state=0,
    k_max: int | None = DEFAULT_K_MAX,
    n_refs: int = DEFAULT_N_REFS,
) -> dict[str, float]:
    """Table 2 for a morning: the depot and the requests known now, in the morning convention.

    ``coords`` ``(n, 2)`` and ``demand`` ``(n,)`` are the known requests; the
    frame is ``area`` if given, else their bounding box with the depot.  This
    is what the dispatch service and ``hh solve`` compute: nothing about
    requests not yet known enters.
    """
    xy = np.asarray(coords, dtype=np.float64).reshape(-1, 2)
    lo, hi = _frame(np.vstack([np.asarray(depot, dtype=np.float64).reshape(1, 2), xy]), area)
    return _table2(
        _scaled(xy, lo, hi), np.asarray(demand, dtype=np.float64), float(capacity), random_state, k_max, n_refs
    )


def _table2(
    xy: np.ndarray, demand: np.ndarray, capacity: float, random_state, k_max: int | None, n_refs: int
) -> dict[str, float]:
    """The twelve features of requests at scaled locations ``xy`` with ``demand``."""
    load = demand / capacity
    out: dict[str, float] = {}
    for prefix, values in (("x", xy[:, 0]), ("y", xy[:, 1]), ("s", load)):
        out[f"mu_{prefix}"], out[f"sd_{prefix}"], out[f"skew_{prefix}"] = _moments(values)
    # a tolerance so that a total of exactly c loads is c vehicles, not c + 1
    out["m_v"] = int(math.ceil(float(demand.sum()) / capacity - ROUNDING))
    if xy.shape[0] >= 2:
        k_gap = gap_statistic(xy, k_max=k_max, n_refs=n_refs, random_state=random_state)
        out["k_gap"] = int(k_gap)
        out["nc"] = abs(1.0 - out["m_v"] / k_gap)
    else:
        out["k_gap"] = math.nan
        out["nc"] = math.nan
    return {name: out[name] for name in FEATURES}


def compute_features(
    instance: Instance | str,
    cutoff: float = 0.5,
    random_state=0,
    *,
    convention: str = "morning",
    area: Sequence[float] | None = None,
    k_max: int | None = DEFAULT_K_MAX,
    n_refs: int = DEFAULT_N_REFS,
) -> dict[str, float]:
    """The paper's Table 2 features of the requests known at ``t = 0``.

    Parameters
    ----------
    instance
        An :class:`~hyperdvrp.core._instance.Instance` or a name/path for
        :func:`~hyperdvrp.core._instance.load_instance`.
    cutoff
        Cut-off time as a fraction of the day: requests with
        ``a_i > cutoff * T`` (or ``a_i == 0``) are the ones known in the morning.
    random_state
        Seed of the gap statistic (the only random feature).
    convention
        ``"morning"`` (the frame from the morning's information, or ``area``)
        or ``"paper"`` (the whole day's locations, as the paper's Table 2).
    area
        ``(xmin, ymin, xmax, ymax)`` of the day's service area (morning convention only).
    k_max, n_refs
        Passed to :func:`gap_statistic`.

    Returns
    -------
    dict
        ``{name: value}`` for every name in :data:`FEATURES`, in that order.
        ``m_v`` and ``k_gap`` are ``int``; the others ``float``.
        With fewer than two known requests the moments that need two values
        and the gap statistic are undefined: those entries are NaN.
    """
    if convention not in CONVENTIONS:
        raise HyperdvrpError(f"convention must be one of {', '.join(CONVENTIONS)}, got {convention!r}")
    if convention == "paper" and area is not None:
        raise HyperdvrpError("a service area applies to the morning convention only")
    inst = load_instance(instance) if not isinstance(instance, Instance) else instance
    mask = known_at_start(inst, cutoff)
    demand = np.asarray(inst.demand, dtype=np.float64)[mask]
    if convention == "morning":
        return day_features(
            inst.coords[0],
            inst.capacity,
            inst.coords[mask],
            demand,
            area=area,
            random_state=random_state,
            k_max=k_max,
            n_refs=n_refs,
        )
    coords = np.asarray(inst.coords, dtype=np.float64)
    xy = _scaled(coords, coords.min(axis=0), coords.max(axis=0))[mask]
    return _table2(xy, demand, float(inst.capacity), random_state, k_max, n_refs)


def feature_table(
    instances: Iterable[Instance | str] = BENCHMARKS,
    cutoff: float = 0.5,
    random_state=0,
    *,
    convention: str = "morning",
    k_max: int | None = DEFAULT_K_MAX,
    n_refs: int = DEFAULT_N_REFS,
) -> dict[str, dict[str, float]]:
    """Features of many instances: ``{instance name: compute_features(...)}``.

    Every instance uses the same ``random_state``, so one instance's features
    do not depend on which other instances are in the table or in which order.
    The mapping has the shape :func:`hyperdvrp.core._reference.paper_table2` returns,
    so it can be passed straight to :func:`hyperdvrp.selection.fit_model`.
    """
    table: dict[str, dict[str, float]] = {}
    for item in instances:
        inst = load_instance(item) if not isinstance(item, Instance) else item
        table[inst.name] = compute_features(
            inst, cutoff=cutoff, random_state=random_state, convention=convention, k_max=k_max, n_refs=n_refs
        )
    return table
