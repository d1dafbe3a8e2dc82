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

The modules of this subpackage: :mod:`._stepwise`, :mod:`._summary`, this one (the model),
:mod:`._loo` and :mod:`._tables`.  How this reproduces the paper's Listing 1 and Table 3 from
the paper's own tables, and how sensitive the fit is: ``docs/algorithms/selection.md``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core._errors import HyperdvrpError
from ._stepwise import StepRecord, _aic, _design, step_aic
from ._summary import _format_g, _format_pvalues, _r_format, _stars, _zapsmall
from ._tables import MEMSO, PAPER_MODEL_FEATURES, TWOMPSO, results_from_mapping

__all__ = [
    "FittedModel",
    "fit_model",
]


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
    result: Any = field(repr=False)  # statsmodels results: untyped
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
                    f"features row has {len(vals)} values, expected {len(self.features)} ({', '.join(self.features)})"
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
        resid = np.asarray(r.resid, dtype=np.float64)
        n = resid.size
        rdf = int(round(r.df_resid))
        lines.append("Residuals:")
        if rdf > 5:  # R's print.summary.lm: quantiles from 6 residual degrees of freedom, zapped
            q = _zapsmall(list(np.quantile(resid, [0, 0.25, 0.5, 0.75, 1])), digits + 1)
            labels = ["Min", "1Q", "Median", "3Q", "Max"]
        else:
            q = [float(v) for v in resid]
            labels = list(self.instances)
        cells = _r_format(q, digits)
        w = max(max(len(s) for s in cells), max(len(s) for s in labels))
        lines.append(" ".join(lab.rjust(w) for lab in labels))
        lines.append(" ".join(c.rjust(w) for c in cells))
        lines.append("")

        names = ["(Intercept)", *self.selected]
        est = np.asarray(r.params, dtype=np.float64)
        se = np.asarray(r.bse, dtype=np.float64)
        tv = np.asarray(r.tvalues, dtype=np.float64)
        pv = np.asarray(r.pvalues, dtype=np.float64)
        # R's printCoefmat: estimates and std. errors rounded together to the
        # decimals that give the smallest of them `digits` significant digits
        acs = np.abs(np.r_[est, se])
        acs = acs[np.isfinite(acs) & (acs != 0)]
        digmin = 1 + (math.floor(math.log10(acs.min())) if acs.size else 0)
        dec = max(1, digits - digmin)
        cs = _r_format(list(np.asarray(np.round(np.r_[est, se], dec))), digits)
        est_s, se_s = cs[: len(est)], cs[len(est) :]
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
            f"Residual standard error: {_r_format([float(f'{sigma:.{digits}g}')], 7)[0]} on {rdf} degrees of freedom"
        )
        if self.selected:
            df_model = int(round(r.df_model))
            f_p = _format_pvalues([float(r.f_pvalue)], digits)[0]
            lines.append(
                f"Multiple R-squared:  {_format_g(float(r.rsquared), digits)},\t"
                f"Adjusted R-squared:  {_format_g(float(r.rsquared_adj), digits)}"
            )
            lines.append(
                f"F-statistic: {_format_g(float(r.fvalue), digits)} on {df_model} and {rdf} DF,  p-value: {f_p}"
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
    results_table: Mapping[str, Mapping[str, Any]],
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
