"""The results and features tables the model is fitted on: from mappings, the paper's tables or CSV files."""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..algorithms._registry import column, label
from ..core._errors import LocatedError, printable
from ._features import MOMENTS

__all__ = [
    "PAPER_MODEL_FEATURES",
    "PAPER_NOT_SIGNIFICANT",
    "PAPER_LISTING1_EXCLUDED",
    "CHOICES",
    "MEMSO",
    "TWOMPSO",
    "TableFormatError",
    "results_from_mapping",
    "paper_results",
    "paper_features",
    "read_results_csv",
    "read_features_csv",
    "check_same_instances",
]

#: the model's candidate variables in the paper: the ten columns of Table 2
PAPER_MODEL_FEATURES: tuple[str, ...] = (*MOMENTS, "nc")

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


def _who(name: str, line: int | None) -> str:
    """An instance in a message: by its line when it comes from a file (whose content is never quoted)."""
    return "the instance on this line" if line is not None else printable(name)


def _instance(name: str, line: int | None) -> str:
    return "the instance on this line" if line is not None else f"instance {printable(name)}"


class TableFormatError(LocatedError):
    """A malformed features or results table; the message names the file, the line and the problem."""


def _finite(value, source, line, what) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise TableFormatError(source, line, f"{what} is not a number") from None
    if not math.isfinite(x):
        raise TableFormatError(source, line, f"{what} is not finite")
    return x


def results_from_mapping(
    mapping: Mapping[str, Mapping[str, Any]],
    source: str = "results",
    lines: Mapping[str, int] | None = None,
) -> dict[str, dict[str, Any]]:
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
    out: dict[str, dict[str, Any]] = {}
    lines = lines or {}
    for name, entry in mapping.items():
        line = lines.get(name)
        who = _who(name, line)
        e: dict[str, Any] = {}
        for alg in (column(a) for a in CHOICES):
            runs = entry.get(f"{alg}_runs")
            if runs is not None:
                runs = [_finite(v, source, line, f"{who}: a {alg} run") for v in runs]
                if not runs:
                    raise TableFormatError(source, line, f"{who}: {alg}_runs is empty")
                e[f"{alg}_runs"] = runs
            avg = entry.get(f"{alg}_avg")
            if avg is None:
                if runs is None:
                    raise TableFormatError(source, line, f"{who}: no {alg}_avg")
                avg = float(np.mean(runs))
            avg = _finite(avg, source, line, f"{who}: {alg}_avg")
            if avg <= 0:
                raise TableFormatError(source, line, f"{who}: {alg}_avg must be positive")
            e[f"{alg}_avg"] = avg
        if entry.get("significant") is not None:
            e["significant"] = bool(entry["significant"])
        out[str(name)] = e
    return out


def paper_results() -> dict[str, dict[str, Any]]:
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
                    raise TableFormatError(p, line, f"{len(cells)} cells, the header has {len(header)}")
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
            raise TableFormatError(p, line, f"the instance on this line is repeated (first on line {seen[name]})")
        seen[name] = line
    return seen


def read_results_csv(path: str | Path) -> tuple[dict[str, dict[str, Any]], dict[str, int]]:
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
                results_source,
                results_lines.get(name),
                f"{_instance(name, results_lines.get(name))} is not in {features_source}",
            )
    for name in features_table:
        if name not in results_table:
            raise TableFormatError(
                features_source,
                features_lines.get(name),
                f"{_instance(name, features_lines.get(name))} is not in {results_source}",
            )
