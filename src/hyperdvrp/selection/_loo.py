"""Leave-one-out: the paper's Table 3 experiment, each instance predicted by a model fitted on the others."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..core._errors import HyperdvrpError
from ._model import _check_enough, fit_model
from ._tables import MEMSO, PAPER_MODEL_FEATURES, TWOMPSO, results_from_mapping

__all__ = ["LooRow", "LooResult", "gain_percent", "leave_one_out"]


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
                f"accuracy on significant cases: {self.accuracy_significant:.0%} ({k} of {self.n_significant})"
            )
        return "\n".join(lines)


def _significance(entry: Mapping[str, Any], alpha: float) -> bool | None:
    runs_m, runs_t = entry.get("memso_runs"), entry.get("twompso_runs")
    if runs_m is not None and runs_t is not None and len(runs_m) >= 2 and len(runs_t) >= 2:
        from scipy.stats import ttest_ind

        p = float(ttest_ind(runs_m, runs_t, equal_var=False).pvalue)
        return bool(p < alpha) if math.isfinite(p) else False
    sig = entry.get("significant")
    return None if sig is None else bool(sig)


def leave_one_out(
    features_table: Mapping[str, Mapping[str, float]],
    results_table: Mapping[str, Mapping[str, Any]],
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
