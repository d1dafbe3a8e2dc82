"""Numbers printed the way R prints them, for the model's ``summary()``."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = []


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
    # R's formatReal, less what never decides: the minus sign widens both notations alike, a zero
    # needs what the starting values give, and a 3-digit exponent only where fixed is far wider
    rgt = 0  # decimals in fixed notation
    left = 1
    sig_max = 1
    for v in finite:
        m, e = f"{abs(v):.{digits - 1}e}".split("e")
        kp = int(e)
        nsig = len(m.replace(".", "").rstrip("0"))  # at least the leading digit, but 0 for a zero
        sig_max = max(sig_max, nsig)
        rgt = max(rgt, nsig - kp - 1)
        left = max(left, kp + 1)
    fixed_width = left + (1 if rgt > 0 else 0) + rgt
    sci_width = (sig_max + 1 if sig_max > 1 else sig_max) + 4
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
    # R: "< eps" with eps formatted to digits - 2, fewer if the other p-values are narrow
    eps_digits = max(1, digits - 2)
    if ok:
        width = max(len(out[i]) for i in ok)
        if eps_digits > 1 and eps_digits + 6 > width:
            eps_digits = max(1, width - 7)
        sep = "" if eps_digits == 1 and width <= 6 else " "
    else:
        sep = "" if eps_digits == 1 else " "
    eps_s = _r_format([eps], eps_digits)[0]  # 2e-16, 2.2e-16, ...
    for i, p in enumerate(pv):
        if math.isnan(p):
            out[i] = "NA"
        elif p < eps:
            out[i] = f"<{sep}{eps_s}"
    return out


def _zapsmall(values: Sequence[float], digits: int) -> list[float]:
    """R's ``zapsmall``: round to ``digits`` significant digits of the largest magnitude (``-0`` as ``0``)."""
    mx = max(abs(v) for v in values)
    d = max(0, digits - math.ceil(math.log10(mx))) if mx > 0 else digits
    return [round(v, d) + 0.0 for v in values]


def _stars(p: float) -> str:
    """R's significance codes: ``symnum`` cuts at 0.001, 0.01, 0.05, 0.1 with right-closed intervals."""
    if p <= 0.001:
        return "***"
    if p <= 0.01:
        return "**"
    if p <= 0.05:
        return "*"
    if p <= 0.1:
        return "."
    return " "


def _format_g(x: float, digits: int) -> str:
    """R's ``formatC(x, digits=)``: C's ``%.{digits}g``."""
    return f"{x:.{digits}g}"
