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
    warnings.warn(msg, UserWarning, stacklevel=1)  # shows the count in pytest's summary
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


# ------------------------------------------------------------------- by hand, and every parameter reaches its use


def test_moments_by_hand():
    """Known requests at (4,0), (0,4), (4,4) in the frame [0, 8]^2 (depot at 0, an unknown request at
    (8, 8)): x = y = (1/2, 0, 1/2) scaled, mean 1/3, sd sqrt(1/12), g1 = -1/sqrt(2).  Demands 2, 3, 5
    of c = 10: mean 1/3, sd sqrt(21)/30, g1 = sqrt(450/7)/21; 10 of 10 is m_v = 1 vehicle."""
    inst = _instance(
        coords=[[0, 0], [4, 0], [0, 4], [4, 4], [8, 8]],
        demand=[0, 2, 3, 5, 7],
        available=[0, 0, 0, 60, 10],  # request 3 left from yesterday (60 > 0.5 T), request 4 arrives at 10
    )
    f = compute_features(inst, convention="paper", k_max=1)
    for axis in ("x", "y"):
        assert f[f"mu_{axis}"] == pytest.approx(1 / 3)
        assert f[f"sd_{axis}"] == pytest.approx(math.sqrt(1 / 12))
        assert f[f"skew_{axis}"] == pytest.approx(-1 / math.sqrt(2))
    assert f["mu_s"] == pytest.approx(1 / 3)
    assert f["sd_s"] == pytest.approx(math.sqrt(21) / 30)
    assert f["skew_s"] == pytest.approx(math.sqrt(450 / 7) / 21)
    assert (f["m_v"], f["k_gap"], f["nc"]) == (1, 1, 0.0)
    # the cut-off is a parameter: at 0.05 the request arriving at 10 is known too, the default is 0.5
    early = compute_features(inst, convention="paper", cutoff=0.05, k_max=1)
    assert early["mu_x"] == pytest.approx((0.5 + 0 + 0.5 + 1) / 4)
    default = compute_features(inst, convention="paper", k_max=1)
    assert default == compute_features(inst, convention="paper", cutoff=0.5, k_max=1)


def test_a_benchmark_by_name_or_as_an_instance():
    by_name = compute_features("c50", convention="paper", k_max=1)
    assert by_name == compute_features(load_instance("c50"), convention="paper", k_max=1)
    assert feature_table(["c50"], convention="paper", k_max=1) == {"c50": by_name}


def test_one_known_request_leaves_the_spread_undefined():
    inst = _instance(coords=[[0, 0], [1, 3], [4, 4]], demand=[0, 4, 4], available=[0, 0, 10])
    f = compute_features(inst, convention="paper")
    assert f["mu_x"] == 0.25 and f["mu_y"] == 0.75 and f["mu_s"] == 0.4 and f["m_v"] == 1
    undefined = ["sd_x", "skew_x", "sd_y", "skew_y", "sd_s", "skew_s", "k_gap", "nc"]
    assert all(math.isnan(f[k]) for k in undefined)
    assert list(f) == list(FEATURES)


def test_a_degenerate_axis_scales_to_zero():
    """Every location on y = 3: the y axis has no extent, so it maps to 0 rather than 0/0."""
    inst = _instance(coords=[[0, 3], [2, 3], [4, 3]], demand=[0, 1, 1], available=[0, 0, 0])
    f = compute_features(inst, convention="paper")
    assert (f["mu_y"], f["sd_y"], f["skew_y"]) == (0.0, 0.0, 0.0)
    assert f["mu_x"] == 0.75


def test_nc_of_two_clusters_and_one_vehicle():
    """Two tight clusters far apart, total demand one load: k_gap = 2, m_v = 1, nc = |1 - 1/2| = 1/2."""
    coords = [[0, 0], [0, 0], [1, 0], [0, 1], [99, 100], [100, 99], [100, 100]]
    inst = _instance(coords=coords, demand=[0, 1, 1, 1, 1, 1, 1], available=[0] * 7)
    f = compute_features(inst, convention="paper", k_max=4, n_refs=20)
    assert (f["m_v"], f["k_gap"], f["nc"]) == (1, 2, 0.5)
    # k_max = 2 is searched, not taken as 1
    assert compute_features(inst, convention="paper", k_max=2, n_refs=20)["k_gap"] == 2
    assert compute_features(inst, convention="paper", k_max=1)["k_gap"] == 1  # k_max reaches the gap statistic


# twelve uniform points whose cluster count depends on the seed with two reference sets:
# seed 0 gives 1, seed 1 gives 2; with the default 50 reference sets seed 1 gives 1
UNIFORM12 = np.random.default_rng(2).uniform(0, 1, (12, 2))


def test_the_seed_and_the_reference_sets_reach_the_gap_statistic():
    assert gap_statistic(UNIFORM12, n_refs=2, random_state=0) == 1
    assert gap_statistic(UNIFORM12, n_refs=2, random_state=1) == 2
    assert gap_statistic(UNIFORM12, n_refs=2) == 1  # the default seed is 0
    assert gap_statistic(UNIFORM12, random_state=1) == 1


def test_every_parameter_reaches_compute_features_and_feature_table():
    """The twelve points in the unit square framed by the depot at (0, 0) and an unknown request at
    (1, 1) scale to themselves, so their k_gap is the one above."""
    coords = [[0, 0], *UNIFORM12.tolist(), [1, 1]]
    inst = _instance(coords=coords, demand=[0] + [1] * 13, available=[0] * 13 + [10])
    assert compute_features(inst, convention="paper", random_state=1, n_refs=2)["k_gap"] == 2
    assert compute_features(inst, convention="paper", n_refs=2)["k_gap"] == 1
    assert compute_features(inst, convention="paper", random_state=1)["k_gap"] == 1
    assert compute_features(inst, convention="paper", random_state=1, n_refs=2, k_max=1)["k_gap"] == 1
    for kwargs in ({"random_state": 1, "n_refs": 2}, {"n_refs": 2}, {"random_state": 1, "n_refs": 2, "k_max": 1},
                   {"cutoff": 0.05}, {}):
        expected = {"toy": compute_features(inst, convention="paper", **kwargs)}
        assert feature_table([inst], convention="paper", **kwargs) == expected
    assert feature_table([inst], convention="paper", random_state=1, n_refs=2)["toy"]["k_gap"] == 2


@pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")
def test_identical_points_are_one_cluster():
    """W_k = 0 for every k, and the references (drawn in a zero-size box) too: Gap = 0 = Gap - s, k = 1."""
    assert gap_statistic(np.ones((6, 2)), k_max=4, n_refs=3) == 1


def test_gap_curve_follows_tibshirani():
    """Gap(k) = mean_b log W*_kb - log W_k, s(k) = sd_b(log W*_kb) (1/B) * sqrt(1 + 1/B), on the
    reference sets and k-means seeds the function draws; log W_1 by hand for 4 points."""
    from hyperdvrp.selection._features import _log_wk, _prepare

    square = np.array([[0, 0], [1, 0], [0, 0.5], [1, 0.5]])
    assert _log_wk(square, 1, 0) == pytest.approx(math.log(4 * (0.25 + 0.0625)))
    assert _log_wk(square, 2, 0) == pytest.approx(math.log(4 * 0.0625))  # {left}, {right}
    pts, k_max, refs, seeds = _prepare(UNIFORM12, 4, 5, 3)
    gap, s = gap_curve(UNIFORM12, k_max=4, n_refs=5, random_state=3)
    assert len(gap) == len(s) == k_max == 4
    for k in range(1, 5):
        ref = np.array([_log_wk(r, k, int(seeds[b + 1, k])) for b, r in enumerate(refs)])
        assert gap[k - 1] == pytest.approx(ref.mean() - _log_wk(pts, k, int(seeds[0, k])))
        assert s[k - 1] == pytest.approx(np.sqrt(np.mean((ref - ref.mean()) ** 2)) * math.sqrt(1 + 1 / 5))
    assert np.array_equal(gap_curve(UNIFORM12, k_max=4, n_refs=5)[0], gap_curve(UNIFORM12, 4, 5, 0)[0])
    assert len(gap_curve(UNIFORM12, k_max=None, n_refs=2)[0]) == 10  # the default 10 (12 points allow 11)
    assert np.all(gap_curve(UNIFORM12, k_max=3, n_refs=1)[1] == 0.0)  # one reference set: no spread


@pytest.mark.parametrize(
    "points,kwargs,match",
    [
        (np.zeros((1, 2)), {}, r"needs an \(n >= 2, d\) array of points, got shape \(1, 2\)"),
        (np.zeros(5), {}, r"got shape \(5,\)"),
        (np.zeros((5, 2)), {"n_refs": 0}, "n_refs must be at least 1"),
        (np.zeros((5, 2)), {"k_max": 0}, "k_max must be at least 1"),
    ],
)
def test_gap_statistic_errors_say_what_is_wrong(points, kwargs, match):
    with pytest.raises(ValueError, match=match):
        gap_statistic(points, **kwargs)
    assert gap_statistic(np.arange(10.0).reshape(5, 2), k_max=1, n_refs=1) == 1  # the smallest valid values


def test_every_parameter_reaches_the_morning_convention_and_day_features():
    """The twelve points of the test above framed by the declared area [0, 1]^2 scale to themselves in
    the morning convention too: the seed, the reference sets and k_max reach the gap statistic, and
    day_features' default seed is 0 (k_gap 1 with two reference sets, 2 with seed 1)."""
    from hyperdvrp.selection import day_features

    inst = _instance(coords=[[0, 0], *UNIFORM12.tolist()], demand=[0] + [1] * 12, available=[0] * 13)

    def k_gap(**kw):
        return compute_features(inst, convention="morning", area=(0, 0, 1, 1), **kw)["k_gap"]

    assert k_gap(random_state=1, n_refs=2) == 2
    assert (k_gap(n_refs=2), k_gap(random_state=1), k_gap(random_state=1, n_refs=2, k_max=1)) == (1, 1, 1)
    day = ((0.0, 0.0), 10.0, UNIFORM12, np.ones(12))
    assert day_features(*day, area=(0, 0, 1, 1), n_refs=2)["k_gap"] == 1
    assert day_features(*day, area=(0, 0, 1, 1), n_refs=2, random_state=1)["k_gap"] == 2
    assert day_features(*day, area=(0, 0, 1, 1), n_refs=2, random_state=1, k_max=1)["k_gap"] == 1


def test_the_morning_frame_is_the_bounding_box_axis_by_axis():
    """Depot at (0, 100), known requests at (10, 120) and (5, 110): the frame is [0, 10] x [100, 120],
    so x scales to 1 and 1/2, y to 1 and 1/2: mu_x = mu_y = 3/4 (the paper's frame, every location of
    the day, is the same box here).  feature_table's default convention is the morning one."""
    inst = _instance(coords=[[0, 100], [10, 120], [5, 110]], demand=[0, 1, 1], available=[0, 0, 0])
    f = compute_features(inst, k_max=1)
    assert (f["mu_x"], f["mu_y"]) == (0.75, 0.75)
    paper = compute_features(inst, convention="paper", k_max=1)
    assert (paper["mu_x"], paper["mu_y"]) == (0.75, 0.75)
    assert feature_table([inst], k_max=1) == {"toy": f}


def test_convention_and_area_errors_say_what_is_wrong():
    inst = _instance(coords=[[0, 0], [1, 1], [2, 2]], demand=[0, 1, 1], available=[0, 0, 0])
    with pytest.raises(HyperdvrpError, match="^convention must be one of morning, paper, got 'noon'$"):
        compute_features(inst, convention="noon")
    with pytest.raises(HyperdvrpError, match="^a service area applies to the morning convention only$"):
        compute_features(inst, convention="paper", area=(0, 0, 8, 8))
    for area in ((0, 5, 10, 5), (3, 0, 3, 10)):  # no extent in y, then in x
        with pytest.raises(HyperdvrpError, match=r"^area must be XMIN,YMIN,XMAX,YMAX with XMIN < XMAX and YMIN < YMAX"):
            compute_features(inst, area=area, k_max=1)
