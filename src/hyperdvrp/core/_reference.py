"""The paper's published numbers and the static best-known values, shipped as CSV."""

from __future__ import annotations

import csv
from functools import cache
from importlib import resources

__all__ = ["static_bks", "paper_table2", "paper_table3"]


def _read(name: str) -> list[dict[str, str]]:
    with (resources.files("hyperdvrp") / "data" / "reference" / name).open(encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


@cache
def static_bks() -> dict[str, float]:
    """Best-known value of each benchmark's static counterpart (a lower bound for the DVRP)."""
    return {row["instance"]: float(row["static_bks"]) for row in _read("static_bks.csv")}


@cache
def paper_table2() -> dict[str, dict[str, float]]:
    """The paper's Table 2: features of the requests known at the start of the day."""
    return {
        row["instance"]: {k: float(v) for k, v in row.items() if k != "instance"}
        for row in _read("paper_table2_features.csv")
    }


@cache
def paper_table3() -> dict[str, dict[str, object]]:
    """The paper's Table 3: 2MPSO and MEMSO min/avg, the choice, whether right, the gain."""
    out: dict[str, dict[str, object]] = {}
    for row in _read("paper_table3_results.csv"):
        out[row["instance"]] = {
            "twompso_min": float(row["twompso_min"]),
            "twompso_avg": float(row["twompso_avg"]),
            "memso_min": float(row["memso_min"]),
            "memso_avg": float(row["memso_avg"]),
            "chosen": row["chosen"],
            "correct": row["correct"] == "T",
            "gain_percent": float(row["gain_percent"]),
        }
    return out
