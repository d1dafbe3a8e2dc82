"""Step-AIC OLS choice model: synthetic cases, the paper's Listing 1 and Table 3."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from hyperdvrp.core import HyperdvrpError, paper_table3
from hyperdvrp.selection import (
    PAPER_LISTING1_EXCLUDED,
    PAPER_MODEL_FEATURES,
    PAPER_NOT_SIGNIFICANT,
    TableFormatError,
    _loo,
    _model,
    _stepwise,
    _summary,
    fit_model,
    gain_percent,
    leave_one_out,
    paper_features,
    paper_results,
    results_from_mapping,
    step_aic,
)

# ----------------------------------------------------------------- step AIC, known answers


def _aic(X, y, cols):
    """R's extractAIC for lm, computed independently through statsmodels' log-likelihood."""
    import statsmodels.api as sm

    n = len(y)
    res = sm.OLS(y, sm.add_constant(X[:, cols], has_constant="add")).fit()
    # statsmodels: -2 llf + 2 p with llf = -n/2 (log 2pi + log(RSS/n) + 1)
    return res.aic - n * (1 + math.log(2 * math.pi))


def test_step_aic_recovers_the_true_variables():
    rng = np.random.default_rng(0)
    n = 40
    X = rng.normal(size=(n, 6))
    y = 1.0 + 2.0 * X[:, 1] - 3.0 * X[:, 4] + 0.1 * rng.normal(size=n)
    names = [f"x{i}" for i in range(6)]
    for direction in ("backward", "both"):
        sel, trace = step_aic(X, y, names, direction=direction)
        assert sel == ["x1", "x4"]
        assert all(r.action == "-" for r in trace)
        assert len(trace) == 4
        # every move lowered the AIC, and the recorded AIC is R's
        aics = [r.aic for r in trace]
        assert aics == sorted(aics, reverse=True)
        assert aics[-1] == pytest.approx(_aic(X, y, [1, 4]))


# a data set (x0..x4, y) where re-adding a dropped term helps: backward stops at
# {x0, x2}; step(direction = "both") drops x4, x3, x1 and then adds x4 back
_BOTH = np.array([
    [1.053, 1.217, -2.553, -0.138, 1.014, -0.774],
    [1.352, 1.041, 1.497, 0.290, 0.551, 2.095],
    [0.179, 0.087, -0.847, 0.380, -0.580, -1.438],
    [1.272, 1.154, 1.799, -0.026, 1.384, 2.441],
    [-0.906, -0.525, 0.081, 0.281, -1.599, -1.240],
    [-1.731, -2.179, -0.862, 1.208, 0.395, -1.495],
    [0.307, 0.183, 0.895, -0.153, 1.086, -0.383],
    [-0.526, -0.171, -0.681, 0.598, 0.036, -0.540],
    [-0.862, -1.060, -0.364, -0.116, 0.394, -0.306],
    [1.748, 1.376, 0.703, 0.099, -1.464, 1.164],
    [0.792, 0.877, -0.240, -0.015, -1.501, 0.291],
    [-1.523, -1.610, 0.626, -0.470, 0.292, 0.718],
    [0.968, 1.218, 0.574, 1.448, -1.246, -0.218],
    [0.744, 0.468, 0.432, 0.203, -0.543, 2.306],
    [-1.077, -1.020, -0.410, 0.098, -0.908, -2.478],
])


def test_direction_both_can_re_add_a_dropped_term():
    X, y = _BOTH[:, :5], _BOTH[:, 5]
    names = [f"x{i}" for i in range(5)]
    back, _ = step_aic(X, y, names, direction="backward")
    both, trace = step_aic(X, y, names, direction="both")
    assert back == ["x0", "x2"]
    assert both == ["x0", "x2", "x4"]
    assert [(r.action, r.term) for r in trace] == [("-", "x4"), ("-", "x3"), ("-", "x1"), ("+", "x4")]
    # both end points are local optima of their move sets (brute force)
    cols = {n: i for i, n in enumerate(names)}
    a_back = _aic(X, y, [cols[n] for n in back])
    for drop in back:
        assert _aic(X, y, [cols[n] for n in back if n != drop]) >= a_back
    a_both = _aic(X, y, [cols[n] for n in both])
    assert a_both < a_back
    for drop in both:
        assert _aic(X, y, [cols[n] for n in both if n != drop]) >= a_both
    for add in set(names) - set(both):
        assert _aic(X, y, sorted(cols[n] for n in [*both, add])) >= a_both


def test_aliased_column_is_dropped_first():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(30, 3))
    X = np.column_stack([X, X[:, 0] + X[:, 1]])  # x3 = x0 + x1: zero df
    y = X[:, 0] - X[:, 1] + 0.1 * rng.normal(size=30)
    sel, trace = step_aic(X, y, ["x0", "x1", "x2", "x3"])
    assert trace[0].term == "x3"  # R drops the last zero-df term first
    assert sel == ["x0", "x1"]
    # dropping an aliased column changes neither the RSS nor the rank: the AIC stays that of x0 + x1 + x2
    assert (trace[0].action, trace[0].aic) == ("-", pytest.approx(_aic(X, y, [0, 1, 2]), abs=1e-9))


# ----------------------------------------------------------------- the paper

LISTING1 = {  # name: (Estimate, Std. Error, t value, Pr(>|t|))
    "(Intercept)": (1.42899, 0.15676, 9.116, 9.64e-07),
    "sd_x": (1.23119, 0.26551, 4.637, 0.000573),
    "mu_y": (-1.11031, 0.16881, -6.577, 2.62e-05),
    "sd_y": (-1.56756, 0.28836, -5.436, 0.000151),
    "skew_y": (-0.04576, 0.02481, -1.844, 0.089977),
    "mu_s": (2.72795, 1.25435, 2.175, 0.050362),
    "sd_s": (-3.39358, 0.71918, -4.719, 0.000498),
    "skew_s": (0.21507, 0.04592, 4.683, 0.000529),
}


@pytest.fixture(scope="module")
def paper_tables():
    return paper_features(), paper_results()


@pytest.fixture(scope="module")
def listing1(paper_tables):
    F, R = paper_tables
    return fit_model(F, R, instances=[n for n in R if n != PAPER_LISTING1_EXCLUDED])


def test_listing1_selected_variables(listing1):
    assert listing1.selected == ["sd_x", "mu_y", "sd_y", "skew_y", "mu_s", "sd_s", "skew_s"]
    assert listing1.features == list(PAPER_MODEL_FEATURES)


def test_listing1_coefficients(listing1):
    r = listing1.result
    names = ["(Intercept)", *listing1.selected]
    est = dict(zip(names, r.params))
    se = dict(zip(names, r.bse))
    tv = dict(zip(names, r.tvalues))
    pv = dict(zip(names, r.pvalues))
    exact = set()
    for name, (e, s, t, p) in LISTING1.items():
        # the paper's features are printed with two decimals; fitted on those the
        # estimates agree to the printed 5 decimals up to 7e-5 (mu_s), the std.
        # errors up to 7e-5 (mu_s), the t values up to 1e-3 (skew_s)
        assert est[name] == pytest.approx(e, abs=1e-4), name
        assert se[name] == pytest.approx(s, abs=1e-4), name
        assert tv[name] == pytest.approx(t, abs=1.5e-3), name
        assert pv[name] == pytest.approx(p, rel=2e-3), name
        if round(est[name], 5) == e:
            exact.add(name)
    # to all five printed decimals: four of the eight estimates; the others differ by
    # 1e-5 (mu_y, skew_s), 2e-5 (sd_s) and 7e-5 (mu_s)
    assert exact == {"(Intercept)", "sd_x", "sd_y", "skew_y"}


def test_listing1_fit_statistics(listing1):
    r = listing1.result
    assert int(r.df_resid) == 12 and int(r.df_model) == 7
    assert math.sqrt(r.ssr / r.df_resid) == pytest.approx(0.03915, abs=1e-5)
    assert r.rsquared_adj == pytest.approx(0.7764, abs=1e-4)
    # the listing prints "Multiple R-squared: 0.86"; its adjusted 0.7764 on 19 and 12 df implies 0.8588
    assert round(r.rsquared, 2) == 0.86
    assert r.rsquared == pytest.approx(1 - (1 - 0.7764) * 12 / 19, abs=1e-4)
    assert round(r.fvalue, 2) == 10.43
    assert r.f_pvalue == pytest.approx(0.000286, rel=2e-3)


# Four numbers of Listing 1 as the paper prints them (the independent reference): the
# intercept's and sd_x's standard errors, skew_y's p-value and the residual standard error.
LISTING1_PRINTED = {"se_intercept": 0.15676, "se_sd_x": 0.26551, "p_skew_y": 0.089977, "rse": 0.03915}
# REGRESSION values: what our summary() prints for them, from a run of our own code on the
# paper's Tables 2 and 3 as printed.  They differ from Listing 1 in the last printed digit
# because both tables are rounded to two decimals (the features and the averages the ratio is
# taken of), while the paper fitted on the unrounded values: the residual standard error comes
# out 0.039144 instead of 0.03915, and the standard errors and p-values, which scale with it,
# follow.  The estimates and t values agree to the printed digits (test_listing1_coefficients).
REGRESSION_LISTING1 = {"se_intercept": 0.15675, "se_sd_x": 0.26549, "p_skew_y": 0.089957, "rse": 0.03914}


def test_listing1_summary_looks_like_r(listing1):
    s = listing1.summary()
    assert "lm(formula = ratio ~ sd_x + mu_y + sd_y + skew_y + mu_s + sd_s + skew_s)" in s
    assert "            Estimate Std. Error t value Pr(>|t|)    " in s
    reg = REGRESSION_LISTING1
    assert f"(Intercept)  1.42899    {reg['se_intercept']:.5f}   9.116 9.64e-07 ***" in s
    assert f"sd_x         1.23119    {reg['se_sd_x']:.5f}   4.637 0.000573 ***" in s
    assert f"skew_y      -0.04576    0.02481  -1.844 {reg['p_skew_y']:.6f} .  " in s
    assert f"Residual standard error: {reg['rse']:.5f} on 12 degrees of freedom" in s
    assert "F-statistic: 10.43 on 7 and 12 DF,  p-value: 0.0002862" in s
    assert "Signif. codes:  0 '***' 0.001 '**' 0.01 '*' 0.05 '.' 0.1 ' ' 1" in s
    # and the fit itself is within the rounding's reach of the paper's printed values: 3 parts in 10^4
    r = listing1.result
    fitted = {"se_intercept": r.bse[0], "se_sd_x": r.bse[1], "p_skew_y": r.pvalues[4], "rse": math.sqrt(r.scale)}
    for key, paper in LISTING1_PRINTED.items():
        assert fitted[key] == pytest.approx(paper, rel=3e-4), key  # 1.5e-4 at most (rse)


def test_full_21_fit_selects_the_listing1_variables(paper_tables):
    F, R = paper_tables
    for direction in ("backward", "both"):
        m = fit_model(F, R, direction=direction)
        assert m.selected == ["sd_x", "mu_y", "sd_y", "skew_y", "mu_s", "sd_s", "skew_s"]
        assert len(m.instances) == 21
        # predict() takes a mapping or the candidate-ordered values, and agrees with statsmodels
        row = F["c50"]
        fitted = float(m.result.fittedvalues[0])
        assert m.predict(row) == pytest.approx(fitted)
        assert m.predict([row[f] for f in PAPER_MODEL_FEATURES]) == pytest.approx(fitted)


@pytest.fixture(scope="module", params=["backward", "both"])
def paper_loo(request, paper_tables):
    F, R = paper_tables
    return leave_one_out(F, R, direction=request.param)


def test_loo_chosen_column_equals_the_paper(paper_loo):
    paper = paper_table3()
    chosen = {r.instance: r.chosen for r in paper_loo.rows}
    assert chosen == {n: row["chosen"] for n, row in paper.items()}  # all 21


def test_loo_correct_and_gain_columns_equal_the_paper(paper_loo):
    paper = paper_table3()
    for r in paper_loo.rows:
        assert r.correct == paper[r.instance]["correct"], r.instance
        # the table's averages are rounded, so e.g. c50 gives 4.145 (paper 4.15)
        assert r.gain == pytest.approx(paper[r.instance]["gain_percent"], abs=0.011), r.instance
        assert (r.prediction < 1) == (r.chosen == "MEMSO")


def test_loo_accuracy_figures(paper_loo):
    assert paper_loo.accuracy == pytest.approx(14 / 21)  # the paper's 67%
    assert paper_loo.n_significant == 17
    assert paper_loo.accuracy_significant == pytest.approx(14 / 17)  # the paper's 82%
    assert {r.instance for r in paper_loo.rows if r.significant is False} == PAPER_NOT_SIGNIFICANT
    d = paper_loo.to_dict()
    assert set(d) == {"rows", "accuracy", "accuracy_significant"}
    assert set(d["rows"][0]) == {"instance", "prediction", "chosen", "correct", "significant", "gain"}


def test_gain_formula_reproduces_every_paper_row():
    for name, row in paper_table3().items():
        g = gain_percent(row["chosen"], row["memso_avg"], row["twompso_avg"])
        assert g == pytest.approx(row["gain_percent"], abs=0.011), name
    assert gain_percent("MEMSO", 592.95, 618.59) == pytest.approx(100 * (618.59 - 592.95) / 618.59)
    assert gain_percent("2MPSO", 294.85, 319.01) == pytest.approx(-7.573, abs=1e-3)


# ----------------------------------------------------------------- significance and validation


def test_welch_t_test_decides_significance_when_runs_are_given(paper_tables):
    F, _ = paper_tables
    rng = np.random.default_rng(5)
    R = {}
    for i, (name, row) in enumerate(paper_table3().items()):
        far = i % 2 == 0  # every other instance: clearly different means
        m = rng.normal(row["memso_avg"], 1.0, 30)
        t = rng.normal(row["memso_avg"] * (1.1 if far else 1.0), 1.0, 20)
        R[name] = {"memso_runs": list(m), "twompso_runs": list(t)}
    res = leave_one_out(F, R)
    from scipy.stats import ttest_ind

    for r in res.rows:
        p = ttest_ind(R[r.instance]["memso_runs"], R[r.instance]["twompso_runs"], equal_var=False).pvalue
        assert r.significant == (p < 0.05)
    assert sum(r.significant for r in res.rows) >= 11  # the 11 far ones at least
    sig = [r for r in res.rows if r.significant]
    assert res.accuracy_significant == pytest.approx(sum(r.correct for r in sig) / len(sig))


def test_significance_unknown_without_runs_or_flags(paper_tables):
    F, _ = paper_tables
    R = {n: {"memso_avg": r["memso_avg"], "twompso_avg": r["twompso_avg"]} for n, r in paper_table3().items()}
    res = leave_one_out(F, R)
    assert all(r.significant is None for r in res.rows)
    assert res.accuracy_significant is None
    assert res.accuracy == pytest.approx(14 / 21)


def test_results_validation():
    with pytest.raises(TableFormatError, match="c50: no memso_avg"):
        results_from_mapping({"c50": {"twompso_avg": 1.0}})
    with pytest.raises(TableFormatError, match="not a number"):
        results_from_mapping({"c50": {"memso_avg": "x", "twompso_avg": 1.0}})
    with pytest.raises(TableFormatError, match="positive"):
        results_from_mapping({"c50": {"memso_avg": 0.0, "twompso_avg": 1.0}})
    ok = results_from_mapping({"c50": {"memso_runs": [1, 3], "twompso_avg": 2}})
    assert ok["c50"]["memso_avg"] == 2.0


def test_too_few_instances_is_a_user_error(paper_tables):
    F, R = paper_tables
    few = dict(list(R.items())[:8])
    with pytest.raises(HyperdvrpError, match="cannot fit"):
        fit_model(F, few)


# ----------------------------------------------------------------- boundaries and messages (from the mutation run)


def test_listing1_aic_is_rs_extract_aic(paper_tables):
    """extractAIC.lm: n log(RSS/n) + 2 edf, with 8 coefficients and n = 20 instances.

    Fitted here rather than through the module's ``listing1`` fixture: mutmut credits a
    shared fixture's calls to the first test that builds it, and would not run this one."""
    F, R = paper_tables
    model = fit_model(F, R, instances=[n for n in R if n != PAPER_LISTING1_EXCLUDED])
    assert model.aic == pytest.approx(20 * math.log(model.result.ssr / 20) + 2 * 8)
    assert [t.action for t in model.trace] == ["-"] * 3  # mu_x, skew_x and nc dropped, one by one
    assert sorted(t.term for t in model.trace) == ["mu_x", "nc", "skew_x"]


def test_aic_of_a_perfect_fit_is_minus_infinity():
    assert _stepwise._aic(0.0, 10, 3, 2.0) == -math.inf
    assert _stepwise._aic(10.0, 10, 3, 2.0) == pytest.approx(6.0)  # 10 log 1 + 2 * 3


def test_enough_instances_for_the_full_model():
    """p candidates need p + 2 instances (p + 1 coefficients and one residual degree of freedom)."""
    _model._check_enough(12, 10)
    with pytest.raises(HyperdvrpError, match="11 instances for 10 candidate variables .*needs at least 12"):
        _model._check_enough(11, 10)


@pytest.mark.filterwarnings("ignore:Precision loss:RuntimeWarning")
def test_significance_by_welch_with_two_runs_each_else_the_flag():
    """Two runs per algorithm are enough for Welch's test (p < alpha, not <=); fewer fall back to the flag."""
    from scipy.stats import ttest_ind

    m, t = [100.0, 101.0], [110.0, 112.0]
    p = ttest_ind(m, t, equal_var=False).pvalue
    assert 0.02 < p < 0.05 and ttest_ind(m, t).pvalue < 0.02  # Welch's 0.027, Student's 0.011
    assert _loo._significance({"memso_runs": m, "twompso_runs": t, "significant": False}, 0.05) is True
    assert _loo._significance({"memso_runs": m, "twompso_runs": t}, p) is False  # p < alpha, strictly
    assert _loo._significance({"memso_runs": m, "twompso_runs": t}, 0.02) is False  # Student's would say yes
    assert _loo._significance({"memso_runs": m[:1], "twompso_runs": t, "significant": True}, 0.05) is True
    assert _loo._significance({"memso_runs": m, "twompso_runs": t[:1], "significant": False}, 0.05) is False
    assert _loo._significance({"memso_runs": m}, 0.05) is None
    assert _loo._significance({"significant": 1}, 0.05) is True
    same = [5.0, 5.0]  # zero variance: the test is undefined, taken as not significant
    assert _loo._significance({"memso_runs": same, "twompso_runs": same}, 0.05) is False


@pytest.mark.parametrize(
    "entry,message",
    [
        (
            {"memso_runs": [1.0, "x"], "twompso_avg": 1.0},
            "results:7: the instance on this line: a memso run is not a number",
        ),
        ({"memso_runs": [], "twompso_avg": 1.0}, "results:7: the instance on this line: memso_runs is empty"),
        ({"twompso_avg": 1.0}, "results:7: the instance on this line: no memso_avg"),
        (
            {"memso_avg": float("inf"), "twompso_avg": 1.0},
            "results:7: the instance on this line: memso_avg is not finite",
        ),
        ({"memso_avg": 1.0, "twompso_avg": 0.0}, "results:7: the instance on this line: twompso_avg must be positive"),
    ],
)
def test_results_errors_name_the_source_line_and_problem(entry, message):
    with pytest.raises(TableFormatError) as err:
        results_from_mapping({"day": entry}, lines={"day": 7})
    assert str(err.value) == message


def test_results_from_runs_and_flags():
    out = results_from_mapping({"day": {"memso_runs": [1, 3], "twompso_avg": 0.5, "significant": 0}})
    assert out == {"day": {"memso_runs": [1.0, 3.0], "memso_avg": 2.0, "twompso_avg": 0.5, "significant": False}}
    with pytest.raises(TableFormatError, match="^results: day: no twompso_avg$"):
        results_from_mapping({"day": {"memso_avg": 1.0}})


def test_fit_errors_name_the_instance(paper_tables):
    F, R = paper_tables
    with pytest.raises(HyperdvrpError, match="instance 'nowhere' has results but no features"):
        fit_model(F, {**R, "nowhere": R["c50"]})
    with pytest.raises(HyperdvrpError, match="features of 'c50' lack 'sd_x'"):
        fit_model({**F, "c50": {k: v for k, v in F["c50"].items() if k != "sd_x"}}, R)
    bad = {**F, "c75": {**F["c75"], "mu_y": math.nan}, "c50": {**F["c50"], "nc": math.inf}}
    with pytest.raises(HyperdvrpError, match="^non-finite feature values for c50, c75$"):
        fit_model(bad, R)
    with pytest.raises(HyperdvrpError, match="instance 'nowhere' has no results"):
        fit_model(F, R, instances=["c50", "nowhere"])


def test_predict_errors_say_what_is_missing(listing1):
    with pytest.raises(HyperdvrpError, match=r"^features row lacks sd_x, mu_y \(the model uses them\)$"):
        listing1.predict({k: 0.0 for k in PAPER_MODEL_FEATURES if k not in ("sd_x", "mu_y")})
    with pytest.raises(HyperdvrpError, match=r"features row has 2 values, expected 10 \(mu_x, sd_x, skew_x, "):
        listing1.predict([0.0, 0.0])


def test_step_aic_input_errors():
    X, y = np.eye(4), np.arange(4.0)
    with pytest.raises(ValueError, match="^direction must be 'backward' or 'both', not 'forward'$"):
        step_aic(X, y, list("abcd"), direction="forward")
    with pytest.raises(ValueError, match="^names must name every column of X$"):
        step_aic(X, y, list("abc"))


@pytest.mark.parametrize(
    "values,digits,expected",
    [
        ([3.14159], 3, ["3.14"]),
        ([1.5, 2.25], 3, ["1.50", "2.25"]),  # one number of decimals for the column
        ([10.0, 2.5], 3, ["10.0", "2.5"]),  # (R pads to a common width; we do not)
        ([0.000123], 3, ["0.000123"]),  # fixed is as narrow as 1.23e-04: fixed wins
        ([0.0000123], 3, ["1.23e-05"]),
        ([100000.0], 7, ["1e+05"]),
        ([123456.0], 7, ["123456"]),
        ([-2.5], 3, ["-2.5"]),
        ([1e-300], 3, ["1e-300"]),
        ([0.0, 1.0], 3, ["0", "1"]),
        ([math.inf, -math.inf, 1.0], 3, ["Inf", "-Inf", "1"]),
        ([math.inf, -math.inf], 3, ["Inf", "-Inf"]),
    ],
)
def test_numbers_print_as_r_formats_them(values, digits, expected):
    """R's ``format(x, digits=)`` on the same vectors (print(100000) is R's well-known 1e+05)."""
    assert _summary._r_format(values, digits) == expected


@pytest.mark.parametrize("p,stars", [(0.0005, "***"), (0.005, "**"), (0.02, "*"), (0.07, "."), (0.5, " ")])
def test_significance_stars(p, stars):
    assert _summary._stars(p) == stars


def test_significance_stars_on_the_cutpoints_as_r():
    """R's printCoefmat uses symnum(cutpoints = c(0, .001, .01, .05, .1, 1)): right-closed intervals."""
    assert [_summary._stars(p) for p in (0.001, 0.01, 0.05, 0.1)] == ["***", "**", "*", "."]


# ----------------------------------------------------------------- printing, exactly (issue 17)


def _shape(line: str) -> str:
    return re.sub(r"\d", "9", line)


def test_listing1_coefficients_are_laid_out_as_the_paper_prints_them(listing1):
    """Listing 1's coefficient block, every column where R puts it: the paper's lines with each
    digit replaced by 9 (the digits themselves are checked against the paper's in
    test_listing1_coefficients; ours differ in the last place for the reason given above)."""
    paper = [
        "            Estimate Std. Error t value Pr(>|t|)    ",
        "(Intercept)  1.42899    0.15676   9.116 9.64e-07 ***",
        "sd_x         1.23119    0.26551   4.637 0.000573 ***",
        "mu_y        -1.11031    0.16881  -6.577 2.62e-05 ***",
        "sd_y        -1.56756    0.28836  -5.436 0.000151 ***",
        "skew_y      -0.04576    0.02481  -1.844 0.089977 .  ",
        "mu_s         2.72795    1.25435   2.175 0.050362 .  ",
        "sd_s        -3.39358    0.71918  -4.719 0.000498 ***",
        "skew_s       0.21507    0.04592   4.683 0.000529 ***",
        "---",
    ]
    lines = listing1.summary().splitlines()
    start = lines.index("Coefficients:") + 1
    assert [_shape(s) for s in lines[start : start + len(paper)]] == [_shape(s) for s in paper]


# REGRESSION value: the whole summary() of Listing 1's fit, from a run of our own code; the
# coefficient block's layout is the paper's (above), the rest is R's summary.lm layout.
REGRESSION_LISTING1_SUMMARY = "\n".join([
    '',
    'Call:',
    'lm(formula = ratio ~ sd_x + mu_y + sd_y + skew_y + mu_s + sd_s + skew_s)',
    '',
    'Residuals:',
    '      Min        1Q    Median        3Q       Max',
    '-0.056461 -0.016690 -0.004099  0.024201  0.067159',
    '',
    'Coefficients:',
    '            Estimate Std. Error t value Pr(>|t|)    ',
    '(Intercept)  1.42899    0.15675   9.116 9.64e-07 ***',
    'sd_x         1.23119    0.26549   4.637 0.000573 ***',
    'mu_y        -1.11030    0.16880  -6.577 2.62e-05 ***',
    'sd_y        -1.56756    0.28834  -5.436 0.000151 ***',
    'skew_y      -0.04576    0.02481  -1.844 0.089957 .  ',
    'mu_s         2.72788    1.25428   2.175 0.050355 .  ',
    'sd_s        -3.39356    0.71913  -4.719 0.000498 ***',
    'skew_s       0.21506    0.04592   4.684 0.000529 ***',
    '---',
    "Signif. codes:  0 '***' 0.001 '**' 0.01 '*' 0.05 '.' 0.1 ' ' 1",
    '',
    'Residual standard error: 0.03914 on 12 degrees of freedom',
    'Multiple R-squared:  0.8588,\tAdjusted R-squared:  0.7765',
    'F-statistic: 10.43 on 7 and 12 DF,  p-value: 0.0002862',
    '',
    'Selected by step-AIC from 10 candidates (mu_x, sd_x, skew_x, mu_y, sd_y, skew_y, mu_s, sd_s, skew_s, nc); '
    'AIC = -123.84; n = 20.',
])


def test_listing1_summary_as_a_whole(paper_tables):
    """Fitted here, not through the ``listing1`` fixture (see docs/mutation.md, the pitfall)."""
    F, R = paper_tables
    model = fit_model(F, R, instances=[n for n in R if n != PAPER_LISTING1_EXCLUDED])
    assert model.summary() == REGRESSION_LISTING1_SUMMARY


def test_summary_of_an_intercept_only_fit_on_three_instances():
    """y = 1, 2, 4 on the intercept alone, by hand: mean 7/3, residuals -4/3, -1/3, 5/3 (printed by
    instance with at most 5 residual df, as R does), s = sqrt(42/9 / 2) = sqrt(7/3) = 1.5275,
    se = s / sqrt(3) = 0.8819, t = sqrt(7) = 2.646 and, with 2 df, p = 1 - sqrt(7)/3 = 0.118; no R-squared lines."""
    import statsmodels.api as sm

    from hyperdvrp.selection._model import FittedModel

    y = np.array([1.0, 2.0, 4.0])
    res = sm.OLS(y, np.ones((3, 1))).fit()
    model = FittedModel(selected=[], features=["a"], instances=["i1", "i2", "i3"],
                        params={"(Intercept)": 7 / 3}, result=res, aic=1.5)
    assert model.summary().splitlines() == [
        "", "Call:", "lm(formula = ratio ~ 1)", "",
        "Residuals:",
        "     i1      i2      i3",
        "-1.3333 -0.3333  1.6667",
        "",
        "Coefficients:",
        "            Estimate Std. Error t value Pr(>|t|)    ",
        "(Intercept)   2.3333     0.8819   2.646    0.118    ",
        "---",
        "Signif. codes:  0 '***' 0.001 '**' 0.01 '*' 0.05 '.' 0.1 ' ' 1",
        "",
        "Residual standard error: 1.528 on 2 degrees of freedom",
        "",
        "Selected by step-AIC from 1 candidates (a); AIC = 1.50; n = 3.",
    ]


def test_loo_table_by_hand():
    from hyperdvrp.selection import LooResult, LooRow

    rows = (LooRow("c50", 0.95123, "MEMSO", True, True, 4.1449), LooRow("f71", 1.02, "2MPSO", False, False, -7.5735),
            LooRow("tai75a", 1.1, "2MPSO", True, None, 0.5))
    table = LooResult(rows, accuracy=2 / 3, accuracy_significant=1.0, n_significant=1).table()
    assert table.splitlines() == [
        "instance   prediction chosen correct significant     gain",
        "-" * 57,
        "c50            0.9512  MEMSO       T         yes    4.14%",
        "f71            1.0200  2MPSO       F          no   -7.57%",
        "tai75a         1.1000  2MPSO       T         n/a    0.50%",
        "",
        "accuracy: 67% (2 of 3)",
        "accuracy on significant cases: 100% (1 of 1)",
    ]
    unknown = LooResult(rows[2:], accuracy=1.0, accuracy_significant=None, n_significant=0).table()
    assert unknown.splitlines()[-2:] == [
        "accuracy: 100% (1 of 1)", "accuracy on significant cases: n/a (significance unknown)"]


@pytest.mark.parametrize(
    "pv,digits,expected",
    [
        ([0.5, 1e-20], 3, ["0.5", "<2e-16"]),  # R: digits - 2 = 1 and a width of 3: no space
        ([math.nan, 0.5], 3, ["NA", "0.5"]),
        ([0.5, 0.25], 3, ["0.50", "0.25"]),  # one group, formatted together
        ([2e-5, 0.5], 3, ["2e-05", "0.5"]),  # exponent -5: a group of its own
        ([0.005, 0.5], 3, ["0.005", "0.500"]),  # exponent -3 is in the fixed group: formatted together
        ([0.0005, 0.5], 1, ["5e-04", "0.5"]),  # exponent -4 with digits 1: a group of its own
        # exponent -4 with digits 2: one group; fixed 0.0005 0.5000 is 6 wide, 5e-04 5e-01 5: scientific
        ([0.0005, 0.5], 2, ["5e-04", "5e-01"]),
    ],
)
def test_p_values_print_as_r_format_pval(pv, digits, expected):
    assert _summary._format_pvalues(pv, digits) == expected


@pytest.mark.parametrize(
    "pv,digits,expected",
    [
        ([1e-20], 4, ["< 2.2e-16"]),  # summary.lm's F-test of a perfect fit: eps to digits - 2 = 2, a space
        ([1e-20], 3, ["<2e-16"]),  # alone, digits - 2 = 1: no space
        ([0.5, 1e-20], 4, ["0.5", "<2e-16"]),  # the others are narrow (width 3 < 2 + 6): eps to 1 digit
        # 0.123456789 needs 9 of the 10 digits, width 11; 8 digits wanted, 11 - 7 = 4: 2.220 -> 2.22
        ([0.123456789, 1e-20], 10, ["0.123456789", "< 2.22e-16"]),
        ([2.220446049250313e-16], 3, ["2.22e-16"]),  # eps itself is a p-value, not "< eps"
        ([0.001234, 1e-20], 4, ["0.001234", "< 2.2e-16"]),  # nc = 8 = 2 + 6, not above: eps keeps 2 digits
        ([0.0012345, 1e-20], 6, ["0.0012345", "< 2.2e-16"]),  # 4 digits, 4 + 6 > nc = 9: 9 - 7 = 2
        ([0.001234, 1e-20], 3, ["0.00123", "< 2e-16"]),  # 1 digit but nc = 7 > 6: a space
        ([0.0123, 1e-20], 3, ["0.0123", "<2e-16"]),  # 1 digit and nc = 6: no space
    ],
)
def test_p_values_below_eps_print_as_r(pv, digits, expected):
    """R's format.pval: ``< format(eps, digits = max(1, digits - 2))``, fewer digits when the other
    p-values are narrow (``digits + 6 > nc``: ``nc - 7``), no space for one digit and ``nc <= 6``.
    The first is R's well-known 'p-value: < 2.2e-16'; the earlier code printed '< 2e-16' for all."""
    assert _summary._format_pvalues(pv, digits) == expected


@pytest.mark.parametrize(
    "values,digits,expected",
    [
        ([10000.0], 3, ["10000"]),  # fixed 5 wide, scientific 1e+04 as wide: fixed (print(1e5) is 1e+05)
        ([1000.0, 0.5], 3, ["1e+03", "5e-01"]),  # fixed 1000.0 is 6 wide, 1e+03 5: scientific
        ([0.00015], 3, ["0.00015"]),  # 7 and 1.5e-04 7: fixed
        ([0.0, 1.5], 3, ["0.0", "1.5"]),
        ([math.nan, 1.0], 3, ["NA", "1"]),
        ([math.nan], 3, ["NA"]),
    ],
)
def test_more_numbers_print_as_r_formats_them(values, digits, expected):
    """R's formatReal: fixed unless scientific is narrower (widths worked out in the comments)."""
    assert _summary._r_format(values, digits) == expected


# ----------------------------------------------------------------- the CSV tables, message by message (issue 17)

_RESULTS_HEAD = "instance,memso_avg,twompso_avg\n"


@pytest.mark.parametrize(
    "text,line,problem",
    [
        ("", None, "empty file (expected a header line)"),
        ("instance,memso_avg\n", 1, "missing column(s) twompso_avg in the header"),
        ("instance\n", 1, "missing column(s) memso_avg, twompso_avg in the header"),
        ("instance,x,memso_avg,twompso_avg,x,memso_avg\n", 1, "duplicate column(s) memso_avg, x"),
        (_RESULTS_HEAD, None, "no data rows"),
        (_RESULTS_HEAD + "\n,,\n", None, "no data rows"),  # blank rows are skipped
        (_RESULTS_HEAD + "c50,1,2\nc75,1\n", 3, "2 cells, the header has 3"),
        (_RESULTS_HEAD + "c50,1," + "9" * 200_000 + "\n", 2, "bad CSV: field larger than field limit (131072)"),
        (_RESULTS_HEAD + ",1,2\n", 2, "empty instance name"),
        (_RESULTS_HEAD + "c50,1,2\n\nc50,1,2\n", 4, "the instance on this line is repeated (first on line 2)"),
        (_RESULTS_HEAD + "c50,x,2\n", 2, "column memso_avg is not a number"),
        (_RESULTS_HEAD + "c50,1,inf\n", 2, "column twompso_avg is not finite"),
        (_RESULTS_HEAD + "c50,1,0\n", 2, "the instance on this line: twompso_avg must be positive"),
    ],
)
def test_each_results_csv_rule_has_its_line_and_message(tmp_path, text, line, problem):
    from hyperdvrp.selection import read_results_csv

    p = tmp_path / "r.csv"
    p.write_text(text)
    with pytest.raises(TableFormatError) as err:
        read_results_csv(p)
    assert (err.value.source, err.value.line, err.value.problem) == (str(p), line, problem)


def test_a_csv_that_cannot_be_read(tmp_path):
    from hyperdvrp.selection import read_features_csv, read_results_csv

    cases = [(tmp_path / "none.csv", "no such results file"), (tmp_path, "cannot read: Is a directory")]
    for path, problem in cases:
        with pytest.raises(TableFormatError) as err:
            read_results_csv(path)
        assert str(err.value) == f"{path}: {problem}"
    with pytest.raises(TableFormatError) as err:
        read_features_csv(tmp_path / "none.csv")
    assert err.value.problem == "no such features file"
    p = tmp_path / "x.csv"
    p.write_bytes(b"instance,memso_avg,twompso_avg\n\xff,1,2\n")
    with pytest.raises(TableFormatError) as err:
        read_results_csv(p)
    assert str(err.value) == f"{p}: not UTF-8 text"


def test_csv_tables_read_with_their_lines(tmp_path):
    from hyperdvrp.selection import read_features_csv, read_results_csv

    p = tmp_path / "r.csv"
    p.write_text(" instance , memso_avg ,twompso_avg,note\nc50, 1.5 ,2,x\n\nc75,3,4,y\n")
    table, lines = read_results_csv(p)
    assert table == {"c50": {"memso_avg": 1.5, "twompso_avg": 2.0}, "c75": {"memso_avg": 3.0, "twompso_avg": 4.0}}
    assert lines == {"c50": 2, "c75": 4}
    p.write_text("instance,a,b,m_v,note\nc50,1,2,3,x\n")
    table, lines = read_features_csv(p, features=("a", "b"))
    assert table == {"c50": {"a": 1.0, "b": 2.0, "m_v": 3.0}} and lines == {"c50": 2}
    p.write_text("instance,a,b\nc50,1,x\n")
    with pytest.raises(TableFormatError) as err:
        read_features_csv(p, features=("a", "b"))
    assert str(err.value) == f"{p}:2: column b is not a number"


def test_both_tables_must_hold_the_same_instances():
    from hyperdvrp.selection import check_same_instances

    check_same_instances({"a": 1, "b": 2}, {"b": 2, "a": 1})
    cases = [
        (({"a": 1}, {"a": 1, "b": 2}), {}, "results: instance b is not in features"),
        (({"a": 1}, {"a": 1, "b": 2}), {"results_lines": {"b": 3}},
         "results:3: the instance on this line is not in features"),
        (({"a": 1, "c": 2}, {"a": 1}), {"features_source": "f.csv", "results_source": "r.csv"},
         "f.csv: instance c is not in r.csv"),
        (({"a": 1, "c": 2}, {"a": 1}), {"features_lines": {"c": 7}},
         "features:7: the instance on this line is not in results"),
    ]
    for tables, kwargs, message in cases:
        with pytest.raises(TableFormatError) as err:
            check_same_instances(*tables, **kwargs)
        assert str(err.value) == message


def _line_tables():
    """ratio = 0.5 + 0.25 a exactly (MEMSO 2 + a, 2MPSO 4) for a = 0..3: each instance left out is
    predicted by the line through the other three, 0.5, 0.75, 1.0 and 1.25 (up to rounding)."""
    F = {f"i{a}": {"a": float(a)} for a in range(4)}
    R = {f"i{a}": {"memso_avg": 2.0 + a, "twompso_avg": 4.0, "significant": False} for a in range(4)}
    return F, R


def test_leave_one_out_on_a_line_by_hand():
    F, R = _line_tables()
    res = leave_one_out(F, R, ("a",), alpha=0.01)
    assert [r.prediction for r in res.rows] == pytest.approx([0.5, 0.75, 1.0, 1.25], abs=1e-12)
    # MEMSO below 1; the gains 100 (4 - 2) / 4, 100 (4 - 3) / 4, 0 (a tie) and 100 (5 - 4) / 5
    assert [(r.chosen, r.correct, r.gain, r.selected) for r in res.rows] == [
        ("MEMSO", True, 50.0, ("a",)), ("MEMSO", True, 25.0, ("a",)), ("2MPSO", True, 0.0, ("a",)),
        ("2MPSO", True, 20.0, ("a",))]
    # significance known (every flag False) but nothing significant: no accuracy on significant cases
    assert (res.accuracy, res.accuracy_significant, res.n_significant, res.alpha) == (1.0, None, 0, 0.01)
    with pytest.raises(HyperdvrpError) as err:
        leave_one_out({k: v for k, v in F.items() if k != "i0"}, R, ("a",))
    assert str(err.value) == "instance 'i0' has results but no features"
    assert fit_model(F, R, ("a",)).convention == "paper"
    assert fit_model(F, R, ("a",), convention="yours").convention == "yours"


@pytest.mark.parametrize("prediction,chosen", [(1.0, "2MPSO"), (0.99, "MEMSO")])
def test_a_tie_is_a_correct_choice_either_way(monkeypatch, prediction, chosen):
    """A prediction of exactly 1 chooses 2MPSO (MEMSO only below 1); equal averages make either choice correct."""
    F, R = _line_tables()
    monkeypatch.setattr(_model.FittedModel, "predict", lambda self, row: prediction)
    tie = leave_one_out(F, R, ("a",)).rows[2]  # i2: 4 and 4
    assert (tie.chosen, tie.correct, tie.gain) == (chosen, True, 0.0)


def test_the_model_chooses_memso_below_one_only():
    from hyperdvrp.selection._model import FittedModel

    def model(intercept):
        return FittedModel(selected=[], features=["a"], instances=[], params={"(Intercept)": intercept}, result=None)

    assert [model(b).choose([0.0]) for b in (0.99, 1.0, 1.01)] == ["MEMSO", "2MPSO", "2MPSO"]


def test_a_quoted_instance_name_keeps_its_line_break(tmp_path):
    """The CSV is opened with newline="" (what the csv module asks for): a CRLF inside quotes is data."""
    from hyperdvrp.selection import read_results_csv

    p = tmp_path / "r.csv"
    p.write_bytes(b'instance,memso_avg,twompso_avg\r\n"a\r\nb",1,2\r\nc,3,4\r\n')
    table, lines = read_results_csv(p)
    assert list(table) == ["a\r\nb", "c"] and lines == {"a\r\nb": 3, "c": 4}


def test_step_aic_can_drop_every_variable():
    """x = 0, 1, 1, 0 says nothing of y = 1, 1, 3, 3 (mean 2 at either x): RSS 4 with or without it,
    so the AIC falls from 4 log(1) + 2 * 2 = 4 to 4 log(1) + 2 = 2 and nothing is left to drop."""
    sel, trace = step_aic(np.array([[0.0], [1.0], [1.0], [0.0]]), np.array([1.0, 1.0, 3.0, 3.0]), ["x"])
    assert sel == [] and [(t.action, t.term) for t in trace] == [("-", "x")]
    assert trace[0].aic == pytest.approx(2.0, abs=1e-12)


def test_summary_with_one_residual_degree_of_freedom():
    """y = 1, 3 on the intercept: residuals -1, 1, s = sqrt(2 / 1) = 1.414, se = s / sqrt(2) = 1,
    t = 2 and, with 1 df, p = 1 - (2/pi) atan(2) = 0.295."""
    import statsmodels.api as sm

    from hyperdvrp.selection._model import FittedModel

    res = sm.OLS(np.array([1.0, 3.0]), np.ones((2, 1))).fit()
    lines = FittedModel(selected=[], features=["a"], instances=["i1", "i2"], params={"(Intercept)": 2.0},
                        result=res, aic=0.0).summary().splitlines()
    assert lines[5:7] == ["i1 i2", "-1  1"]
    assert "(Intercept)        2          1       2    0.295    " in lines
    assert "Residual standard error: 1.414 on 1 degrees of freedom" in lines


def _intercept_only(y, names):
    import statsmodels.api as sm

    from hyperdvrp.selection._model import FittedModel

    res = sm.OLS(np.array(y, dtype=np.float64), np.ones((len(y), 1))).fit()
    return FittedModel(selected=[], features=["a"], instances=names, params={"(Intercept)": float(np.mean(y))},
                       result=res, aic=0.0).summary().splitlines()


def test_residuals_print_by_instance_up_to_5_residual_df_then_as_quantiles():
    """R's print.summary.lm prints the residuals themselves when rdf <= 5 and their quantiles, zapped
    to digits + 1 = 5 significant digits of the largest, when rdf > 5.  On the intercept alone rdf =
    n - 1: y = 1..6 (rdf 5) prints the residuals -2.5 .. 2.5 by instance; y = 1..7 (rdf 6) the
    quantiles of -3 .. 3: -3, -1.5, 0, 1.5, 3, printed by R as -3.0 -1.5 0.0 1.5 3.0 under names
    as wide as the widest ("Median")."""
    lines = _intercept_only([1, 2, 3, 4, 5, 6], list("abcdef"))
    assert lines[4:6] == ["Residuals:", "   a    b    c    d    e    f"]
    assert [float(v) for v in lines[6].split()] == pytest.approx([-2.5, -1.5, -0.5, 0.5, 1.5, 2.5], abs=1e-12)
    lines = _intercept_only([1, 2, 3, 4, 5, 6, 7], list("abcdefg"))
    assert lines[4:7] == ["Residuals:", "   Min     1Q Median     3Q    Max", "  -3.0   -1.5    0.0    1.5    3.0"]


def test_residual_quantiles_are_zapped_to_zero_not_minus_zero():
    """y = 1.1 k + 0.1 for k = 1..7: residuals -3.3 .. 3.3 in steps of 1.1, quantiles -3.3, -1.65, 0,
    1.65, 3.3; the fit's median residual comes out as -8.9e-16, which zapsmall rounds to 0 (R prints
    0.00, never -0.00).  y = 0 seven times: every quantile is exactly 0, no magnitude to scale by."""
    lines = _intercept_only([1.1 * k + 0.1 for k in range(1, 8)], list("abcdefg"))
    assert lines[5:7] == ["   Min     1Q Median     3Q    Max", " -3.30  -1.65   0.00   1.65   3.30"]
    lines = _intercept_only([0.0] * 7, list("abcdefg"))
    assert lines[5:7] == ["   Min     1Q Median     3Q    Max", "     0      0      0      0      0"]


def test_summary_of_a_fit_that_is_zero_everywhere():
    """y = 0, 0 on the intercept: estimate and standard error exactly 0, so printCoefmat has no
    nonzero magnitude to take its decimals from (R falls back to digits); both print as 0."""
    lines = _intercept_only([0, 0], ["i1", "i2"])
    assert lines[10].startswith("(Intercept)        0          0 ")


def test_a_bad_direction_is_refused_through_fit_model_and_leave_one_out():
    """fit_model and leave_one_out pass their direction on to step_aic, which names the two it knows."""
    F, R = _line_tables()
    for call in (lambda: fit_model(F, R, ["a"], direction="sideways"),
                 lambda: leave_one_out(F, R, ["a"], direction="sideways")):
        with pytest.raises(ValueError, match="^direction must be 'backward' or 'both', not 'sideways'$"):
            call()


def test_an_exact_aic_tie_keeps_the_current_model():
    """x = 0, 1, 1, 0 says nothing of y = 1, 1, 3, 3: RSS 4 with or without it (exactly, in floating
    point too).  With k = 0 the penalty is gone, so dropping x ties the AIC: R's "<none>" row comes first
    and wins the tie, x stays and no move is made."""
    sel, trace = step_aic(np.array([[0.0], [1.0], [1.0], [0.0]]), np.array([1.0, 1.0, 3.0, 3.0]), ["x"], k=0.0)
    assert sel == ["x"] and trace == []


def test_features_csv_with_numeric_instance_names(tmp_path):
    """Instances named 101 and 102: the name is the key, never a feature of its own, though it reads as a
    number; a repeated name is refused with the file and both lines."""
    from hyperdvrp.selection import read_features_csv

    p = tmp_path / "f.csv"
    p.write_text("instance,a,m_v\n101,1,5\n102,2,6\n")
    table, lines = read_features_csv(p, features=("a",))
    assert table == {"101": {"a": 1.0, "m_v": 5.0}, "102": {"a": 2.0, "m_v": 6.0}} and lines == {"101": 2, "102": 3}
    p.write_text("instance,a\n101,1\n101,2\n")
    with pytest.raises(TableFormatError) as err:
        read_features_csv(p, features=("a",))
    assert str(err.value) == f"{p}:3: the instance on this line is repeated (first on line 2)"


def test_the_coefficient_headings_are_right_justified_over_wider_cells():
    """y = -1234.5678 -+ 0.001 on the intercept: estimate -1234.5678, std. error 0.001, rounded together
    to the 3 decimals the error's 4 digits need, so the estimate prints as -1234.568, 9 wide, and t =
    -1234568, 8 wide: R's printCoefmat right-justifies "Estimate" and "t value" over them."""
    lines = _intercept_only([-1234.5678 - 0.001, -1234.5678 + 0.001], ["i1", "i2"])
    assert lines[9] == "             Estimate Std. Error  t value Pr(>|t|)    "
    assert lines[10].startswith("(Intercept) -1234.568      0.001 -1234568 ")


def test_an_aliased_addition_is_passed_over_not_the_end_of_the_additions():
    """The table of the test above with c, a copy of x0, put between x2 and x3: c is aliased, so it is
    dropped first (zero df) and, whenever it is a candidate addition, passed over; the path is then
    the same as above, ending with x4's addition, which comes after c in the column order."""
    X = np.column_stack([_BOTH[:, :3], _BOTH[:, 0], _BOTH[:, 3:5]])
    names = ["x0", "x1", "x2", "c", "x3", "x4"]
    both, trace = step_aic(X, _BOTH[:, 5], names, direction="both")
    assert both == ["x0", "x2", "x4"]
    assert [(r.action, r.term) for r in trace] == [("-", "c"), ("-", "x4"), ("-", "x3"), ("-", "x1"), ("+", "x4")]


def test_coefficients_round_to_the_decimals_of_the_smallest_before_formatting():
    """y = 123.449 -+ 200 on the intercept: estimate 123.449, std. error 200.  printCoefmat rounds both
    to max(1, 4 - digmin) decimals, digmin = 1 + floor(log10(200)) = 3: one decimal, 123.4 and 200.0
    (rounding to two first would give 123.45, then 123.5 at 4 digits)."""
    lines = _intercept_only([123.449 - 200.0, 123.449 + 200.0], ["i1", "i2"])
    assert lines[10].startswith("(Intercept)    123.4      200.0 ")


def test_large_residual_quantiles_are_zapped_to_whole_numbers():
    """Residuals -123457.46, -1, -0.5, 0, 0.5, 1, 123457.46 (mean 0): quantiles -123457.46, -0.75, 0,
    0.75, 123457.46; zapsmall to 5 digits of the largest (6 before the point) rounds to 0 decimals:
    -123457, -1, 0, 1, 123457, all 7 wide or less."""
    r = [-123457.46, -1.0, -0.5, 0.0, 0.5, 1.0, 123457.46]
    lines = _intercept_only(r, list("abcdefg"))
    assert lines[5:7] == ["    Min      1Q  Median      3Q     Max", "-123457      -1       0       1  123457"]


def test_a_csv_is_read_as_utf8_whatever_the_locale(tmp_path):
    """A results table naming "Łódź" read by a Python whose locale is plain ASCII (C locale, UTF-8
    mode and locale coercion off): the name comes back whole, since the reader says its encoding
    rather than take the locale's (which would fail on the first non-ASCII byte)."""
    import json
    import os
    import subprocess
    import sys

    p = tmp_path / "r.csv"
    p.write_bytes("instance,memso_avg,twompso_avg\nŁódź,1,2\n".encode())
    env = {**os.environ, "LC_ALL": "C", "LANG": "C", "PYTHONUTF8": "0", "PYTHONCOERCECLOCALE": "0"}
    code = (
        "import json, locale, sys; from hyperdvrp.selection import read_results_csv; "
        f"t, _ = read_results_csv({str(p)!r}); "
        "print(json.dumps([locale.getpreferredencoding(False), list(t)]))"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    encoding, names = json.loads(out.stdout)
    assert encoding.lower() in {"ansi_x3.4-1968", "ascii", "us-ascii"}  # the locale really is ASCII
    assert names == ["Łódź"]
