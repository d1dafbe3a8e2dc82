"""R's ``step()`` on an ``lm``: step-wise selection of the model's variables by AIC."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["StepRecord", "step_aic"]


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
