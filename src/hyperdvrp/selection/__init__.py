"""The choice of algorithm: features of the morning's requests, step-wise AIC, the model and leave-one-out.

:mod:`._features` computes the features, :mod:`._tables` reads the results and
features tables, :mod:`._stepwise` selects the variables as R's ``step()``,
:mod:`._model` fits the model (with :mod:`._summary`'s R-style printout), and
:mod:`._loo` runs the paper's leave-one-out experiment; :mod:`._morning` and
:mod:`._choice` choose among N arms.
"""

from ._choice import SELECTORS, ForestSelector, RatioSelector, Selector, grouped_choices
from ._features import (
    CONVENTIONS,
    DEFAULT_K_MAX,
    DEFAULT_N_REFS,
    FEATURES,
    MOMENTS,
    compute_features,
    day_features,
    feature_table,
    gap_curve,
    gap_statistic,
)
from ._inday import IN_DAY_FEATURES, SliceChoice, rest_of_day
from ._loo import LooResult, LooRow, gain_percent, leave_one_out
from ._model import FittedModel, fit_model
from ._morning import EXTRA_FEATURES, PORTFOLIO_FEATURES, morning_features
from ._stepwise import StepRecord, step_aic
from ._tables import (
    CHOICES,
    MEMSO,
    PAPER_LISTING1_EXCLUDED,
    PAPER_MODEL_FEATURES,
    PAPER_NOT_SIGNIFICANT,
    TWOMPSO,
    TableFormatError,
    check_same_instances,
    paper_features,
    paper_results,
    read_features_csv,
    read_results_csv,
    results_from_mapping,
)

__all__ = [
    "IN_DAY_FEATURES",
    "SliceChoice",
    "rest_of_day",
    "EXTRA_FEATURES",
    "ForestSelector",
    "grouped_choices",
    "morning_features",
    "PORTFOLIO_FEATURES",
    "RatioSelector",
    "Selector",
    "SELECTORS",
    "check_same_instances",
    "CHOICES",
    "compute_features",
    "CONVENTIONS",
    "day_features",
    "DEFAULT_K_MAX",
    "DEFAULT_N_REFS",
    "feature_table",
    "FEATURES",
    "fit_model",
    "FittedModel",
    "gain_percent",
    "gap_curve",
    "gap_statistic",
    "leave_one_out",
    "LooResult",
    "LooRow",
    "MEMSO",
    "MOMENTS",
    "paper_features",
    "PAPER_LISTING1_EXCLUDED",
    "PAPER_MODEL_FEATURES",
    "PAPER_NOT_SIGNIFICANT",
    "paper_results",
    "read_features_csv",
    "read_results_csv",
    "results_from_mapping",
    "step_aic",
    "StepRecord",
    "TableFormatError",
    "TWOMPSO",
]
