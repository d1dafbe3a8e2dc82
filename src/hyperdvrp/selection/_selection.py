"""The hyper-heuristic's choice model: OLS on the features, R-style step-AIC, leave-one-out.

The paper (Section 4.2, Listing 1, Table 3) predicts ``ratio = avg(MEMSO) /
avg(2MPSO)`` of a benchmark from the features of its initially known requests
with an ordinary least squares model whose variables are chosen by R's
``step()``, and picks MEMSO when the predicted ratio is below 1.  Regressing
the *ratio* rather than classifying the winner weights the instances where
the two algorithms differ a lot, which is where choosing right matters.

This module reproduces that procedure:

* :func:`step_aic` is R's ``step()`` on an ``lm``: AIC = ``n log(RSS/n) + 2p``
  (R's ``extractAIC`` for ``lm``, ``p`` counting the intercept), at each step
  the candidate move with the lowest AIC is taken, and the search stops when
  no move lowers the AIC.  ``direction="backward"`` is what
  ``step(lm(ratio ~ ., d))`` does (with neither ``scope`` nor ``direction``
  given, R turns the forward moves off); ``direction="both"`` is
  ``step(..., direction = "both")``, whose upper scope is then the full
  model, so previously dropped terms can come back.  On the paper's tables
  both give the same model and the same leave-one-out choices.
* :func:`fit_model` fits the selected model with :mod:`statsmodels` and gives
  an R-like ``summary()``.
* :func:`leave_one_out` is the paper's Table 3 experiment.

Results tables come as plain mappings, ``{instance: {"memso_avg": ...,
"twompso_avg": ..., optional "memso_runs": [...], "twompso_runs": [...],
optional "significant": bool}}``, validated by :func:`results_from_mapping`;
:func:`paper_results` and :func:`read_results_csv` are two sources of such a
table, and any other (a results store) only needs to build the mapping.

Reproduction on the paper's own Tables 2 and 3 (rounded to two decimals as
printed): the leave-one-out "Chosen" column equals the paper's for all 21
benchmarks, with 67% accuracy overall and 82% on the 17 instances with a
significant difference.  Listing 1 is the model fitted on the 20 benchmarks
other than ``tai150d`` (its 12 residual degrees of freedom with 8
coefficients mean n = 20, and of the 21 possible 20-instance fits only that
one gives Listing 1): the same 7 variables are selected, four estimates agree
to all five printed decimals and the other four differ by 1e-5 to 7e-5.
Those differences are the size that rounding Table 3's averages to two
decimals makes (perturbing the averages by +-0.005 moves ``mu_s`` by 1e-4 in
the median), so the paper fitted its model on the *two-decimal* features of
Table 2: fitted on this package's unrounded moments, the same 20 instances
give another model (``skew_x`` is selected too) and the leave-one-out choice
flips for c50.  The fit is that sensitive: perturbing Table 2 by +-0.004
changes four of the 21 choices.  Fitting on all 21 selects the same 7
variables.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..algorithms._registry import column, label
from ..core._errors import HyperdvrpError, LocatedError

__all__ = [
    "CHOICES",
    "MEMSO",
    "TWOMPSO",
    "PAPER_MODEL_FEATURES",
    "PAPER_NOT_SIGNIFICANT",
    "PAPER_LISTING1_EXCLUDED",
    "TableFormatError",
    "FittedModel",
    "LooRow",
    "LooResult",
    "step_aic",
    "fit_model",
    "leave_one_out",
    "gain_percent",
    "results_from_mapping",
    "paper_results",
    "paper_features",
    "read_results_csv",
    "read_features_csv",
    "check_same_instances",
]

#: the model's candidate variables in the paper: the ten columns of Table 2
PAPER_MODEL_FEATURES: tuple[str, ...] = (
    "mu_x", "sd_x", "skew_x", "mu_y", "sd_y", "skew_y", "mu_s", "sd_s", "skew_s", "nc",
)

#: The benchmarks whose MEMSO/2MPSO difference is *not* significant in the paper.
#: Table 3 only prints averages; the paper's text says the difference was
#: significant (t-test) for 17 of the 21 benchmarks, and the table's shading
#: (no grey cell for either algorithm) identifies the other four.
PAPER_NOT_SIGNIFICANT: frozenset[str] = frozenset({"c100", "c100b", "tai75a", "tai150d"})

#: Listing 1 is fitted on 20 instances (12 residual df, 8 coefficients): all but this one.
PAPER_LISTING1_EXCLUDED = "tai150d"

#: the registry names of the two algorithms the model chooses between: the first where the predicted
#: ratio of their averages is below 1
CHOICES: tuple[str, str] = ("memso", "2mpso")
MEMSO, TWOMPSO = (label(a) for a in CHOICES)


class TableFormatError(LocatedError):
    """A malformed features or results table; the message names the file, the line and the problem."""


# --------------------------------------------------------------------------- step AIC


def _design(X: np.ndarray, cols: Sequence[int]) -> np.ndarray:
    return np.column_stack([np.ones(X.shape[0]), X[:, list(cols)]])


def _rss_rank(X: np.ndarray, y: np.ndarray, cols: Sequence[int]) -> tuple[float, int]:
    A = _design(X, cols)
    beta, _, rank, _ = np.linalg.lstsq(A, y, rcond=None)
    r = y - A @ beta
    return float(r @ r), int(rank)


def _aic(rss: float, n: int, edf: int, k: float) -> float:
    """R's ``extractAIC.lm``: ``n log(RSS/n) + k edf`` (``edf`` = coefficients, intercept included)."""
    if rss <= 0.0:
        return -math.inf
    return n * math.log(rss / n) + k * edf


@dataclass(frozen=True)
class StepRecord:
    """One move of :func:`step_aic`: ``"-"`` (drop) or ``"+"`` (add), the term, the AIC after."""

    action: str
    term: str
    aic: float


def step_aic(
    X,
    y,
    names: Sequence[str],
    direction: str = "backward",
    k: float = 2.0,
    steps: int = 1000,
) -> tuple[list[str], list[StepRecord]]:
    """Variable selection like R's ``step()`` on ``lm(y ~ <all names>)``.

    Starting from the full model, every step evaluates the AIC of each
    candidate move (``"backward"``: drop one current term; ``"both"``: also
    add back one dropped term, the upper scope being the full model) and makes
    the move with the lowest AIC if it is strictly lower than the current one;
    otherwise it stops.  Ties keep R's order: no move first, then drops in
    term order, then adds.  As R does, a term whose removal does not change
    the rank (aliased, zero degrees of freedom) is dropped before anything
    else, and a term whose addition would not change the rank is never added.

    Parameters
    ----------
    X
        ``(n, p)`` candidate variables, columns in the order of ``names``.
    y
        ``(n,)`` response.
    names
        Column names.
    direction
        ``"backward"`` (R's behaviour when neither ``scope`` nor ``direction``
        is given) or ``"both"``.
    k
        Penalty per coefficient (2 for AIC, ``log(n)`` for BIC).
    steps
        Maximum number of moves.

    Returns
    -------
    selected, trace
        The selected names, in the original column order, and the moves made.
    """
    if direction not in ("backward", "both"):
        raise ValueError(f"direction must be 'backward' or 'both', not {direction!r}")
    X = np.asarray(X, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    n, p = X.shape
    if len(names) != p:
        raise ValueError("names must name every column of X")
    current = list(range(p))
    rss, rank = _rss_rank(X, y, current)
    aic = _aic(rss, n, rank, k)
    trace: list[StepRecord] = []
    for _ in range(steps):
        # zero-df terms go first, the last one of them (R: rev(zdf)[1])
        zero_df = [j for j in current if _rss_rank(X, y, [c for c in current if c != j])[1] == rank]
        if zero_df:
            j = zero_df[-1]
            current.remove(j)
            rss, rank = _rss_rank(X, y, current)
            new_aic = _aic(rss, n, rank, k)
            trace.append(StepRecord("-", names[j], new_aic))
            if new_aic >= aic + 1e-7:
                break
            aic = new_aic
            continue
        candidates: list[tuple[float, str, int]] = []
        for j in current:
            r, q = _rss_rank(X, y, [c for c in current if c != j])
            candidates.append((_aic(r, n, q, k), "-", j))
        if direction == "both":
            for j in range(p):
                if j in current:
                    continue
                cols = sorted(current + [j])
                r, q = _rss_rank(X, y, cols)
                if q == rank:
                    continue  # zero df: aliased, R removes it from consideration
                candidates.append((_aic(r, n, q, k), "+", j))
        if not candidates:
            break
        # lowest AIC; on ties the earliest candidate (stable, like R's order())
        best = min(range(len(candidates)), key=lambda i: (candidates[i][0], i))
        best_aic, action, j = candidates[best]
        if not best_aic < aic:  # "<none>" is first in R's table, so it wins ties
            break
        current = [c for c in current if c != j] if action == "-" else sorted(current + [j])
        rss, rank = _rss_rank(X, y, current)
        aic = _aic(rss, n, rank, k)
        trace.append(StepRecord(action, names[j], aic))
    return [names[j] for j in sorted(current)], trace


# --------------------------------------------------------------------------- R-like formatting


def _r_format(values: Sequence[float], digits: int) -> list[str]:
    """Format numbers together the way R's ``format(x, digits=)`` does.

    Each number needs at most ``digits`` significant digits (trailing zeros
    dropped); the column uses the most decimals any element needs, in fixed
    notation unless scientific is narrower.
    """
    vals = [float(v) for v in values]
    finite = [v for v in vals if math.isfinite(v)]
    if not finite:
        return ["NA" if math.isnan(v) else ("Inf" if v > 0 else "-Inf") for v in vals]
    rgt = 0  # decimals in fixed notation
    left = 1
    sig_max = 1
    exp_wide = False
    neg = any(v < 0 for v in finite)
    for v in finite:
        if v == 0.0:
            continue
        mant = f"{abs(v):.{digits - 1}e}"
        m, e = mant.split("e")
        kp = int(e)
        nsig = len(m.replace(".", "").rstrip("0")) or 1
        sig_max = max(sig_max, nsig)
        rgt = max(rgt, nsig - kp - 1)
        left = max(left, kp + 1)
        exp_wide = exp_wide or abs(kp) >= 100
    fixed_width = neg + left + (1 if rgt > 0 else 0) + rgt
    sci_width = neg + (sig_max + 1 if sig_max > 1 else sig_max) + (5 if exp_wide else 4)
    out = []
    for v in vals:
        if not math.isfinite(v):
            out.append("NA" if math.isnan(v) else ("Inf" if v > 0 else "-Inf"))
        elif fixed_width <= sci_width:
            out.append(f"{v:.{rgt}f}")
        else:
            s = f"{v:.{sig_max - 1}e}"
            m, e = s.split("e")
            out.append(f"{m}e{int(e):+03d}")
    return out


def _format_pvalues(pv: Sequence[float], digits: int) -> list[str]:
    """R's ``format.pval``.

    p-values with exponent >= -3 (or -4 when ``digits > 1``) are formatted
    together in one group, the smaller ones together in another (so usually
    in scientific notation), and those below machine epsilon as ``< 2e-16``.
    """
    eps = float(np.finfo(float).eps)
    out = [""] * len(pv)
    ok = [i for i, p in enumerate(pv) if math.isfinite(p) and p >= eps]

    def expo(p: float) -> int:
        return math.floor(math.log10(p))

    fixed = [i for i in ok if expo(pv[i]) >= -3 or (expo(pv[i]) == -4 and digits > 1)]
    sci = [i for i in ok if i not in fixed]
    for group in (fixed, sci):
        if group:
            for i, s in zip(group, _r_format([pv[i] for i in group], digits)):
                out[i] = s
    width = max((len(out[i]) for i in ok), default=0)
    eps_s = f"{eps:.0e}"  # R: format(eps, digits = 1) = "2e-16"
    sep = "" if (max(1, digits - 2) == 1 and width <= 6 and ok) else " "
    for i, p in enumerate(pv):
        if math.isnan(p):
            out[i] = "NA"
        elif p < eps:
            out[i] = f"<{sep}{eps_s}"
    return out


def _stars(p: float) -> str:
    if p < 0.001:
        return "***"
    if p < 0.01:
        return "**"
    if p < 0.05:
        return "*"
    if p < 0.1:
        return "."
    return " "


def _format_g(x: float, digits: int) -> str:
    """R's ``formatC(x, digits=)``: C's ``%.{digits}g``."""
    return f"{x:.{digits}g}"


# --------------------------------------------------------------------------- the model


@dataclass
class FittedModel:
    """An OLS fit of the MEMSO/2MPSO ratio on the variables step-AIC selected.

    Attributes
    ----------
    selected
        The selected variables, in candidate order.
    features
        All candidate variables the selection started from.
    instances
        The training instances, in table order.
    params
        ``{"(Intercept)": b0, name: b, ...}``.
    result
        The :mod:`statsmodels` regression result (for anything else).
    trace
        The moves of the selection.
    aic
        R's ``extractAIC`` of the selected model.
    """

    selected: list[str]
    features: list[str]
    instances: list[str]
    params: dict[str, float]
    result: object = field(repr=False)
    trace: list[StepRecord] = field(default_factory=list, repr=False)
    aic: float = math.nan
    response: str = "ratio"
    convention: str = "paper"

    def predict(self, features_row: Mapping[str, float] | Sequence[float]) -> float:
        """Predicted ``avg(MEMSO) / avg(2MPSO)`` for one instance.

        ``features_row`` is a mapping with (at least) the selected variables, or
        a sequence of values in the order of :attr:`features`.
        """
        if isinstance(features_row, Mapping):
            missing = [f for f in self.selected if f not in features_row]
            if missing:
                raise HyperdvrpError(f"features row lacks {', '.join(missing)} (the model uses them)")
            row = {f: float(features_row[f]) for f in self.selected}
        else:
            vals = list(features_row)
            if len(vals) != len(self.features):
                raise HyperdvrpError(
                    f"features row has {len(vals)} values, expected {len(self.features)} "
                    f"({', '.join(self.features)})"
                )
            row = {f: float(v) for f, v in zip(self.features, vals) if f in self.selected}
        return self.params["(Intercept)"] + sum(self.params[f] * row[f] for f in self.selected)

    def choose(self, features_row) -> str:
        """``"MEMSO"`` when the predicted ratio is below 1, else ``"2MPSO"``."""
        return MEMSO if self.predict(features_row) < 1.0 else TWOMPSO

    def summary(self) -> str:
        """The fit as R's ``summary(lm)`` prints it (4 significant digits, signif. stars)."""
        r = self.result
        digits = 4
        formula = f"{self.response} ~ " + (" + ".join(self.selected) if self.selected else "1")
        lines = ["", "Call:", f"lm(formula = {formula})", ""]
        resid = np.asarray(r.resid, dtype=float)
        n = resid.size
        rdf = int(round(r.df_resid))
        lines.append("Residuals:")
        if n > 5:
            q = np.quantile(resid, [0, 0.25, 0.5, 0.75, 1])
            labels = ["Min", "1Q", "Median", "3Q", "Max"]
        else:
            q = resid
            labels = list(self.instances)
        cells = _r_format(list(q), digits)
        w = max(max(len(s) for s in cells), max(len(s) for s in labels))
        lines.append(" ".join(lab.rjust(w) for lab in labels))
        lines.append(" ".join(c.rjust(w) for c in cells))
        lines.append("")

        names = ["(Intercept)", *self.selected]
        est = np.asarray(r.params, dtype=float)
        se = np.asarray(r.bse, dtype=float)
        tv = np.asarray(r.tvalues, dtype=float)
        pv = np.asarray(r.pvalues, dtype=float)
        # R's printCoefmat: estimates and std. errors rounded together to the
        # decimals that give the smallest of them `digits` significant digits
        acs = np.abs(np.r_[est, se])
        acs = acs[np.isfinite(acs) & (acs != 0)]
        digmin = 1 + (math.floor(math.log10(acs.min())) if acs.size else 0)
        dec = max(1, digits - digmin)
        cs = _r_format(list(np.round(np.r_[est, se], dec)), digits)
        est_s, se_s = cs[: len(est)], cs[len(est):]
        dig_tst = max(1, min(5, digits - 1))
        t_s = _r_format(list(np.round(tv, dig_tst)), digits)
        p_s = _format_pvalues(list(pv), dig_tst)
        stars = [_stars(p) for p in pv]
        header = ["Estimate", "Std. Error", "t value", "Pr(>|t|)"]
        cols = [est_s, se_s, t_s, p_s]
        widths = [max(len(h), *(len(c) for c in col)) for h, col in zip(header, cols)]
        nw = max(len(s) for s in names)
        lines.append("Coefficients:")
        lines.append(" " * nw + " " + " ".join(h.rjust(wd) for h, wd in zip(header, widths)) + "    ")
        for i, name in enumerate(names):
            cells_i = [col[i].rjust(wd) for col, wd in zip(cols, widths)]
            lines.append(f"{name.ljust(nw)} " + " ".join(cells_i) + f" {stars[i]:<3}")
        lines.append("---")
        lines.append("Signif. codes:  0 '***' 0.001 '**' 0.01 '*' 0.05 '.' 0.1 ' ' 1")
        lines.append("")
        sigma = math.sqrt(float(r.ssr) / rdf) if rdf > 0 else math.nan
        lines.append(
            f"Residual standard error: {_r_format([float(f'{sigma:.{digits}g}')], 7)[0]} "
            f"on {rdf} degrees of freedom"
        )
        if self.selected:
            df_model = int(round(r.df_model))
            f_p = _format_pvalues([float(r.f_pvalue)], digits)[0]
            lines.append(
                f"Multiple R-squared:  {_format_g(float(r.rsquared), digits)},\t"
                f"Adjusted R-squared:  {_format_g(float(r.rsquared_adj), digits)}"
            )
            lines.append(
                f"F-statistic: {_format_g(float(r.fvalue), digits)} on {df_model} and {rdf} DF,  "
                f"p-value: {f_p}"
            )
        lines.append("")
        lines.append(
            f"Selected by step-AIC from {len(self.features)} candidates "
            f"({', '.join(self.features)}); AIC = {self.aic:.2f}; n = {n}."
        )
        return "\n".join(lines)


def _check_enough(n: int, p: int) -> None:
    if n < p + 2:
        raise HyperdvrpError(
            f"cannot fit the model: {n} instances for {p} candidate variables "
            f"(the full model needs at least {p + 2} to leave a residual degree of freedom)"
        )


def _matrix(features_table, instances, features) -> np.ndarray:
    X = np.empty((len(instances), len(features)))
    for i, name in enumerate(instances):
        row = features_table.get(name)
        if row is None:
            raise HyperdvrpError(f"instance {name!r} has results but no features")
        for j, f in enumerate(features):
            if f not in row:
                raise HyperdvrpError(f"features of {name!r} lack {f!r}")
            X[i, j] = float(row[f])
    if not np.all(np.isfinite(X)):
        bad = sorted({instances[i] for i in np.argwhere(~np.isfinite(X))[:, 0]})
        raise HyperdvrpError(f"non-finite feature values for {', '.join(bad)}")
    return X


def fit_model(
    features_table: Mapping[str, Mapping[str, float]],
    results_table: Mapping[str, Mapping[str, object]],
    features: Sequence[str] = PAPER_MODEL_FEATURES,
    *,
    direction: str = "backward",
    instances: Iterable[str] | None = None,
    convention: str = "paper",
) -> FittedModel:
    """Select variables by step-AIC and fit the OLS ratio model.

    Parameters
    ----------
    features_table
        ``{instance: {feature: value}}`` (e.g. :func:`hyperdvrp.selection._features.feature_table`
        or :func:`paper_features`).  Instances without results are ignored.
    results_table
        ``{instance: {"memso_avg", "twompso_avg", ...}}``; validated with
        :func:`results_from_mapping`.  Every instance in it is a training point
        (unless ``instances`` restricts them) and must have features.
    features
        The candidate variables, i.e. the full model; the paper's are
        :data:`PAPER_MODEL_FEATURES`.
    direction
        See :func:`step_aic`.
    instances
        Train on these instances only (in this order); default all with results.
    convention
        The convention ``features_table`` was computed in
        (:data:`hyperdvrp.selection._features.CONVENTIONS`); the model is applied only
        to features of the same convention.

    Returns
    -------
    FittedModel
    """
    import statsmodels.api as sm

    results = results_from_mapping(results_table)
    names = list(results) if instances is None else list(instances)
    for name in names:
        if name not in results:
            raise HyperdvrpError(f"instance {name!r} has no results")
    features = list(features)
    _check_enough(len(names), len(features))
    X = _matrix(features_table, names, features)
    y = np.array([results[n]["memso_avg"] / results[n]["twompso_avg"] for n in names])
    selected, trace = step_aic(X, y, features, direction=direction)
    cols = [features.index(f) for f in selected]
    res = sm.OLS(y, _design(X, cols)).fit()
    params = {"(Intercept)": float(res.params[0])}
    params.update({f: float(b) for f, b in zip(selected, res.params[1:])})
    aic = _aic(float(res.ssr), len(y), len(cols) + 1, 2.0)
    return FittedModel(
        selected=selected,
        features=features,
        instances=names,
        params=params,
        result=res,
        trace=trace,
        aic=aic,
        convention=convention,
    )


# --------------------------------------------------------------------------- leave-one-out


def gain_percent(chosen: str, memso_avg: float, twompso_avg: float) -> float:
    """The paper's gain of a choice, in percent.

    ``100 * (avg_other - avg_chosen) / max(avg_other, avg_chosen)``: the
    relative improvement over the worse algorithm when the choice is right
    (c50: ``(618.59 - 592.95) / 618.59 = 4.15%``), the relative loss against
    the chosen, worse one when it is wrong (f71: ``(294.85 - 319.01) / 319.01
    = -7.57%``).  This reproduces every Gain of the paper's Table 3.
    """
    mine, other = (memso_avg, twompso_avg) if chosen == MEMSO else (twompso_avg, memso_avg)
    return 100.0 * (other - mine) / max(other, mine)


@dataclass(frozen=True)
class LooRow:
    """One instance of the leave-one-out experiment (one row of Table 3's Hyper-heuristic part)."""

    instance: str
    prediction: float
    chosen: str
    correct: bool
    significant: bool | None
    gain: float  # percent, as in the paper
    selected: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, object]:
        return {
            "instance": self.instance,
            "prediction": self.prediction,
            "chosen": self.chosen,
            "correct": self.correct,
            "significant": self.significant,
            "gain": self.gain,
        }


@dataclass(frozen=True)
class LooResult:
    """The leave-one-out experiment: the rows and the accuracy figures.

    ``accuracy`` is the fraction of correct choices; ``accuracy_significant``
    the fraction among the instances whose difference is significant (``None``
    when significance is unknown for every instance or none is significant).
    """

    rows: tuple[LooRow, ...]
    accuracy: float
    accuracy_significant: float | None
    n_significant: int
    alpha: float = 0.05

    def to_dict(self) -> dict[str, object]:
        return {
            "rows": [r.to_dict() for r in self.rows],
            "accuracy": self.accuracy,
            "accuracy_significant": self.accuracy_significant,
        }

    def table(self) -> str:
        """A fixed-width text table, then the accuracy lines."""
        head = f"{'instance':<10} {'prediction':>10} {'chosen':>6} {'correct':>7} {'significant':>11} {'gain':>8}"
        lines = [head, "-" * len(head)]
        for r in self.rows:
            sig = "n/a" if r.significant is None else ("yes" if r.significant else "no")
            lines.append(
                f"{r.instance:<10} {r.prediction:>10.4f} {r.chosen:>6} "
                f"{('T' if r.correct else 'F'):>7} {sig:>11} {r.gain:>7.2f}%"
            )
        n = len(self.rows)
        n_ok = sum(r.correct for r in self.rows)
        lines.append("")
        lines.append(f"accuracy: {self.accuracy:.0%} ({n_ok} of {n})")
        if self.accuracy_significant is None:
            lines.append("accuracy on significant cases: n/a (significance unknown)")
        else:
            k = sum(r.correct for r in self.rows if r.significant)
            lines.append(
                f"accuracy on significant cases: {self.accuracy_significant:.0%} "
                f"({k} of {self.n_significant})"
            )
        return "\n".join(lines)


def _significance(entry: Mapping[str, object], alpha: float) -> bool | None:
    runs_m, runs_t = entry.get("memso_runs"), entry.get("twompso_runs")
    if runs_m is not None and runs_t is not None and len(runs_m) >= 2 and len(runs_t) >= 2:
        from scipy.stats import ttest_ind

        p = float(ttest_ind(runs_m, runs_t, equal_var=False).pvalue)
        return bool(p < alpha) if math.isfinite(p) else False
    sig = entry.get("significant")
    return None if sig is None else bool(sig)


def leave_one_out(
    features_table: Mapping[str, Mapping[str, float]],
    results_table: Mapping[str, Mapping[str, object]],
    features: Sequence[str] = PAPER_MODEL_FEATURES,
    *,
    direction: str = "backward",
    alpha: float = 0.05,
) -> LooResult:
    """The paper's leave-one-out experiment (Table 3).

    For each instance, the model is selected and fitted on all the others
    (:func:`fit_model`) and predicts the left-out ratio; MEMSO is chosen when
    the prediction is below 1.  A choice is *correct* when the chosen
    algorithm has the lower (or equal) average.  The difference is
    *significant* by Welch's t-test (``scipy.stats.ttest_ind(equal_var=False)``,
    ``p < alpha``) when both per-run lists are given, else by the entry's
    ``"significant"`` flag if any, else unknown (``None``).  The gain is
    :func:`gain_percent`.
    """
    results = results_from_mapping(results_table)
    names = list(results)
    _check_enough(len(names) - 1, len(features))
    rows = []
    for name in names:
        train = [n for n in names if n != name]
        model = fit_model(features_table, results, features, direction=direction, instances=train)
        row = features_table.get(name)
        if row is None:
            raise HyperdvrpError(f"instance {name!r} has results but no features")
        pred = model.predict(row)
        chosen = MEMSO if pred < 1.0 else TWOMPSO
        e = results[name]
        m_avg, t_avg = e["memso_avg"], e["twompso_avg"]
        correct = (m_avg <= t_avg) if chosen == MEMSO else (t_avg <= m_avg)
        rows.append(
            LooRow(
                instance=name,
                prediction=float(pred),
                chosen=chosen,
                correct=bool(correct),
                significant=_significance(e, alpha),
                gain=gain_percent(chosen, m_avg, t_avg),
                selected=tuple(model.selected),
            )
        )
    accuracy = sum(r.correct for r in rows) / len(rows)
    sig_rows = [r for r in rows if r.significant]
    known = any(r.significant is not None for r in rows)
    acc_sig = sum(r.correct for r in sig_rows) / len(sig_rows) if (known and sig_rows) else None
    return LooResult(
        rows=tuple(rows),
        accuracy=accuracy,
        accuracy_significant=acc_sig,
        n_significant=len(sig_rows),
        alpha=alpha,
    )


# --------------------------------------------------------------------------- tables


def _finite(value, source, line, what) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise TableFormatError(source, line, f"{what} is not a number: {value!r}") from None
    if not math.isfinite(x):
        raise TableFormatError(source, line, f"{what} is not finite: {value!r}")
    return x


def results_from_mapping(
    mapping: Mapping[str, Mapping[str, object]],
    source: str = "results",
    lines: Mapping[str, int] | None = None,
) -> dict[str, dict[str, object]]:
    """Validate and normalise a results table from any source.

    Parameters
    ----------
    mapping
        ``{instance: {"memso_avg": float, "twompso_avg": float,
        "memso_runs": [...] (optional), "twompso_runs": [...] (optional),
        "significant": bool (optional)}}``.  If only runs are given the
        averages are computed from them.
    source, lines
        For error messages: where the table came from and, per instance, the
        line it was read from.

    Returns
    -------
    dict
        A new ``{instance: entry}`` with float averages, runs as float lists
        (if given) and ``significant`` (if given).

    Raises
    ------
    TableFormatError
        On a missing or non-numeric or non-positive average.
    """
    out: dict[str, dict[str, object]] = {}
    lines = lines or {}
    for name, entry in mapping.items():
        line = lines.get(name)
        e: dict[str, object] = {}
        for alg in (column(a) for a in CHOICES):
            runs = entry.get(f"{alg}_runs")
            if runs is not None:
                runs = [_finite(v, source, line, f"{name}: a {alg} run") for v in runs]
                if not runs:
                    raise TableFormatError(source, line, f"{name}: {alg}_runs is empty")
                e[f"{alg}_runs"] = runs
            avg = entry.get(f"{alg}_avg")
            if avg is None:
                if runs is None:
                    raise TableFormatError(source, line, f"{name}: no {alg}_avg")
                avg = float(np.mean(runs))
            avg = _finite(avg, source, line, f"{name}: {alg}_avg")
            if avg <= 0:
                raise TableFormatError(source, line, f"{name}: {alg}_avg must be positive, got {avg:g}")
            e[f"{alg}_avg"] = avg
        if entry.get("significant") is not None:
            e["significant"] = bool(entry["significant"])
        out[str(name)] = e
    return out


def paper_results() -> dict[str, dict[str, object]]:
    """The paper's Table 3 averages, with the paper's significance flags.

    The table prints no per-run values, so a t-test cannot be redone; the
    ``significant`` flags are the paper's own (see :data:`PAPER_NOT_SIGNIFICANT`).
    """
    from ..core._reference import paper_table3

    return {
        name: {
            "memso_avg": row["memso_avg"],
            "twompso_avg": row["twompso_avg"],
            "significant": name not in PAPER_NOT_SIGNIFICANT,
        }
        for name, row in paper_table3().items()
    }


def paper_features() -> dict[str, dict[str, float]]:
    """The paper's Table 2 (two-decimal features: the ten model candidates)."""
    from ..core._reference import paper_table2

    return {name: dict(row) for name, row in paper_table2().items()}


def _read_csv(path: str | Path, required: Sequence[str], what: str):
    """Rows of a CSV as ``(line number, dict)``, after checking the header."""
    p = Path(path)
    try:
        fh = p.open(encoding="utf-8", newline="")
    except FileNotFoundError:
        raise TableFormatError(p, None, f"no such {what} file") from None
    except OSError as exc:
        raise TableFormatError(p, None, f"cannot read: {exc.strerror or exc}") from None
    with fh:
        try:
            reader = csv.reader(fh)
            header = next(reader, None)
            if header is None:
                raise TableFormatError(p, None, "empty file (expected a header line)")
            header = [h.strip() for h in header]
            missing = [c for c in required if c not in header]
            if missing:
                raise TableFormatError(p, 1, f"missing column(s) {', '.join(missing)} in the header")
            dup = sorted({h for h in header if header.count(h) > 1})
            if dup:
                raise TableFormatError(p, 1, f"duplicate column(s) {', '.join(dup)}")
            rows = []
            for cells in reader:
                line = reader.line_num
                if not cells or all(not c.strip() for c in cells):
                    continue
                if len(cells) != len(header):
                    raise TableFormatError(
                        p, line, f"{len(cells)} cells, the header has {len(header)}"
                    )
                rows.append((line, {h: c.strip() for h, c in zip(header, cells)}))
        except csv.Error as exc:
            raise TableFormatError(p, reader.line_num, f"bad CSV: {exc}") from None
        except UnicodeDecodeError:
            raise TableFormatError(p, None, "not UTF-8 text") from None
    if not rows:
        raise TableFormatError(p, None, "no data rows")
    return rows


def _instances(rows, p):
    seen: dict[str, int] = {}
    for line, row in rows:
        name = row["instance"]
        if not name:
            raise TableFormatError(p, line, "empty instance name")
        if name in seen:
            raise TableFormatError(p, line, f"instance {name!r} repeated (first on line {seen[name]})")
        seen[name] = line
    return seen


def read_results_csv(path: str | Path) -> tuple[dict[str, dict[str, object]], dict[str, int]]:
    """Read a results CSV: columns ``instance,memso_avg,twompso_avg`` (others ignored).

    Returns the validated table and ``{instance: line number}``.
    """
    rows = _read_csv(path, ("instance", "memso_avg", "twompso_avg"), "results")
    lines = _instances(rows, path)
    table = {}
    for line, row in rows:
        entry = {}
        for col in ("memso_avg", "twompso_avg"):
            entry[col] = _finite(row[col], path, line, f"column {col}")
        table[row["instance"]] = entry
    return results_from_mapping(table, str(path), lines), lines


def read_features_csv(
    path: str | Path, features: Sequence[str] = PAPER_MODEL_FEATURES
) -> tuple[dict[str, dict[str, float]], dict[str, int]]:
    """Read a features CSV: ``instance`` and (at least) the ``features`` columns.

    Other numeric columns (``m_v``, ``k_gap`` from ``hyperdvrp features``) are
    read too; other non-numeric columns are an error only if they are required.
    Returns the table and ``{instance: line number}``.
    """
    rows = _read_csv(path, ("instance", *features), "features")
    lines = _instances(rows, path)
    table = {}
    for line, row in rows:
        entry = {col: _finite(row[col], path, line, f"column {col}") for col in features}
        for col, val in row.items():
            if col != "instance" and col not in entry:
                try:
                    entry[col] = float(val)
                except ValueError:
                    pass
        table[row["instance"]] = entry
    return table, lines


def check_same_instances(
    features_table: Mapping[str, object],
    results_table: Mapping[str, object],
    features_source: str = "features",
    results_source: str = "results",
    features_lines: Mapping[str, int] | None = None,
    results_lines: Mapping[str, int] | None = None,
) -> None:
    """Raise :class:`TableFormatError` unless both tables hold the same instances.

    The message names the table (and line) of the first instance found in one
    table but not in the other.
    """
    features_lines = features_lines or {}
    results_lines = results_lines or {}
    for name in results_table:
        if name not in features_table:
            raise TableFormatError(
                results_source, results_lines.get(name),
                f"instance {name!r} is not in {features_source}",
            )
    for name in features_table:
        if name not in results_table:
            raise TableFormatError(
                features_source, features_lines.get(name),
                f"instance {name!r} is not in {results_source}",
            )
