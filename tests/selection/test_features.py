"""Features of the initially known requests against the paper's Table 2."""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
import pytest
from scipy.stats import skew

from hyperdvrp.core import BENCHMARKS, HyperdvrpError, Instance, known_at_start, load_instance, paper_table2
from hyperdvrp.selection import (
    FEATURES,
    MOMENTS,
    compute_features,
    feature_table,
    gap_curve,
    gap_statistic,
)

TOL = 0.005 + 1e-9  # "equal to two decimals"


@pytest.fixture(scope="module")
def table():
    t0 = time.perf_counter()
    tab = feature_table(BENCHMARKS, random_state=0, convention="paper")
    return tab, time.perf_counter() - t0


def test_column_order():
    assert FEATURES == (
        "mu_x", "sd_x", "skew_x", "mu_y", "sd_y", "skew_y",
        "mu_s", "sd_s", "skew_s", "m_v", "k_gap", "nc",
    )


def test_nine_moments_equal_paper_table2(table):
    tab, _ = table
    paper = paper_table2()
    assert list(tab) == list(BENCHMARKS)
    bad = [
        (name, f, round(tab[name][f], 4), paper[name][f])
        for name in BENCHMARKS
        for f in MOMENTS
        if abs(tab[name][f] - paper[name][f]) > TOL
    ]
    assert bad == []  # all 21 x 9 = 189 values


def test_nc_matches_most_of_paper_table2(table):
    tab, _ = table
    paper = paper_table2()
    match = [n for n in BENCHMARKS if abs(tab[n]["nc"] - paper[n]["nc"]) <= TOL]
    msg = (
        f"nc equals the paper's Table 2 (two decimals) for {len(match)} of 21 benchmarks "
        f"(seed 0); differing: {sorted(set(BENCHMARKS) - set(match))}"
    )
    print(msg)
    warnings.warn(msg, UserWarning)  # shows the count in pytest's summary
    # the gap statistic is random; seed 0 gives 14 of 21 (seeds 0-3 gave 12-16)
    assert len(match) >= 12, msg


def test_all_21_take_a_few_seconds(table):
    _, seconds = table
    assert seconds < 15.0  # ~2.5 s alone on one core; generous for a shared machine


def test_definitions_on_c50(table):
    tab, _ = table
    inst = load_instance("c50")
    known = known_at_start(inst, 0.5)
    c = inst.coords
    xy = (c - c.min(0)) / (c.max(0) - c.min(0))  # depot included in the scaling
    x = xy[known, 0]
    assert tab["c50"]["mu_x"] == pytest.approx(x.mean())
    assert tab["c50"]["sd_x"] == pytest.approx(x.std(ddof=1))
    assert tab["c50"]["skew_x"] == pytest.approx(skew(x))
    load = inst.demand[known] / inst.capacity
    assert tab["c50"]["sd_s"] == pytest.approx(load.std(ddof=1))
    assert tab["c50"]["m_v"] == math.ceil(inst.demand[known].sum() / inst.capacity)
    row = tab["c50"]
    assert row["nc"] == pytest.approx(abs(1 - row["m_v"] / row["k_gap"]))
    assert isinstance(row["m_v"], int) and isinstance(row["k_gap"], int)


def _instance(coords, demand, available, capacity=10.0):
    n = len(coords)
    return Instance(
        name="toy",
        capacity=capacity,
        day_length=100.0,
        coords=np.asarray(coords, float),
        demand=np.asarray(demand, float),
        service=np.zeros(n),
        available=np.asarray(available, float),
    )


def test_scaling_uses_all_locations_and_only_known_requests():
    # depot at (0, 0) and an unknown request at (10, 10) fix the frame; the known
    # requests sit at 0.2 and 0.4 of it
    inst = _instance(
        coords=[[0, 0], [2, 4], [4, 2], [10, 10]],
        demand=[0, 5, 5, 7],
        available=[0, 60, 0, 10],  # request 3 arrives during the day (10 <= 0.5 T)
    )
    f = compute_features(inst, cutoff=0.5, random_state=0, convention="paper")
    assert f["mu_x"] == pytest.approx(0.3)
    assert f["mu_y"] == pytest.approx(0.3)
    assert f["sd_x"] == pytest.approx(np.std([0.2, 0.4], ddof=1))
    assert f["mu_s"] == pytest.approx(0.5)
    assert f["sd_s"] == 0.0 and f["skew_s"] == 0.0  # constant sample: symmetric, no NaN
    assert f["m_v"] == 1  # 10 / 10 exactly is one vehicle, not two
    assert f["k_gap"] == 1  # two points: only k = 1 is possible (k_max capped at n - 1)


def test_gap_statistic_finds_separated_clusters():
    rng = np.random.default_rng(1)
    centres = np.array([[0.1, 0.1], [0.9, 0.2], [0.5, 0.9]])
    pts = np.concatenate([c + 0.02 * rng.standard_normal((30, 2)) for c in centres])
    assert gap_statistic(pts, k_max=8, n_refs=20, random_state=0) == 3
    uniform = rng.random((80, 2))
    assert gap_statistic(uniform, k_max=8, n_refs=20, random_state=0) == 1


def test_gap_statistic_early_stop_equals_full_curve_rule():
    rng = np.random.default_rng(2)
    pts = np.concatenate([rng.normal(0, 0.05, (25, 2)), rng.normal(1, 0.05, (25, 2)), rng.random((10, 2))])
    for seed in range(3):
        gap, s = gap_curve(pts, k_max=6, n_refs=15, random_state=seed)
        rule = next((k + 1 for k in range(len(gap) - 1) if gap[k] >= gap[k + 1] - s[k + 1]), len(gap))
        assert gap_statistic(pts, k_max=6, n_refs=15, random_state=seed) == rule


def test_gap_statistic_is_seedable():
    pts = np.random.default_rng(3).random((60, 2))
    a = [gap_curve(pts, k_max=5, n_refs=10, random_state=7)[0] for _ in range(2)]
    np.testing.assert_array_equal(a[0], a[1])


def test_gap_statistic_rejects_bad_input():
    with pytest.raises(ValueError):
        gap_statistic(np.zeros((1, 2)), k_max=3, n_refs=5, random_state=0)
    with pytest.raises(ValueError):
        gap_statistic(np.zeros((5, 2)), k_max=3, n_refs=0, random_state=0)


def test_morning_convention_scales_over_what_the_morning_knows():
    """Depot (0, 0), known requests (2, 4) and (4, 2): the frame is [0, 4] on both axes.

    The unknown request at (10, 10) is not part of the morning, so x scales to
    0.5 and 1.0 (mean 0.75), where the paper's whole-day frame gives 0.3.
    """
    inst = _instance(
        coords=[[0, 0], [2, 4], [4, 2], [10, 10]],
        demand=[0, 5, 5, 7],
        available=[0, 60, 0, 10],
    )
    f = compute_features(inst, cutoff=0.5, random_state=0)
    assert f["mu_x"] == pytest.approx(0.75) and f["mu_y"] == pytest.approx(0.75)
    moved = _instance(coords=[[0, 0], [2, 4], [4, 2], [-50, 80]], demand=[0, 5, 5, 1], available=[0, 60, 0, 10])
    assert compute_features(moved, cutoff=0.5, random_state=0) == f  # the later request does not enter
    assert compute_features(moved, cutoff=0.5, random_state=0, convention="paper") != compute_features(
        inst, cutoff=0.5, random_state=0, convention="paper"
    )


def test_a_declared_area_is_the_frame():
    """Area [0, 8] x [0, 8]: the known requests at x = 2 and 4 scale to 0.25 and 0.5."""
    inst = _instance(coords=[[0, 0], [2, 4], [4, 2], [10, 10]], demand=[0, 5, 5, 7], available=[0, 60, 0, 10])
    f = compute_features(inst, cutoff=0.5, random_state=0, area=(0, 0, 8, 8))
    assert f["mu_x"] == pytest.approx(0.375) and f["mu_y"] == pytest.approx(0.375)
    with pytest.raises(HyperdvrpError, match="area must be"):
        compute_features(inst, area=(0, 0, 0, 8))
    with pytest.raises(HyperdvrpError, match="morning convention only"):
        compute_features(inst, convention="paper", area=(0, 0, 8, 8))
