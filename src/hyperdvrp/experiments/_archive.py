"""A results store's runs as a file to keep: every value of every run but its routes.

The store is an experiment's only state, and mostly routes: a 1,000-request
day's are about 85 kB of JSON, its key, scores and resources about 800 bytes.
An *archive* keeps the latter, one run a JSON line (the fields of
:class:`RunRecord` but ``routes``), sorted by key and gzipped without a time
stamp, so the same runs give the same bytes.  Imported into a store, its runs
count as done: ``experiment run`` goes on after them, and every report reads
them, since reports read the total distance and the rejected requests only.
Their routes were checked by the validator when the runs were made and are
not there to be drawn or checked again.
"""

from __future__ import annotations

import dataclasses
import gzip
import json
import math
import os
import zlib
from collections.abc import Collection
from pathlib import Path
from typing import Any

from ..core._errors import HyperdvrpError, shorten
from ._store import ResultsStore, RunRecord, config_hash

__all__ = ["ArchiveError", "export_runs", "read_archive", "import_runs"]

#: the fields of an archived run: a record's, but its routes
FIELDS = tuple(f.name for f in dataclasses.fields(RunRecord) if f.name != "routes")
_TEXT = ("instance", "algorithm", "config_hash", "version", "started_at", "finished_at", "host")
_COUNTS = ("seed", "vehicles", "evaluations")
_GZIP_MAGIC = b"\x1f\x8b"


class ArchiveError(HyperdvrpError):
    """An archive that cannot be read or written, with the file and line at fault."""


def export_runs(
    store: str | Path, path: str | Path, cells: Collection[tuple[str, str, str]] | None = None
) -> tuple[int, int]:
    """Write the readable runs of ``store`` to ``path`` (gzipped when it ends in ``.gz``); ``(runs, bad rows)``.

    ``cells`` keeps only the runs of these ``(instance, algorithm,
    config_hash)`` (every seed of each).  The file is written beside ``path``
    and moved into place, so an interrupted export leaves the previous
    archive whole.
    """
    with ResultsStore(store, create=False) as db:
        records = db.runs(rejections=True)  # in key order
        bad = len(db.bad_rows)
    if cells is not None:
        records = [r for r in records if (r.instance, r.algorithm, r.config_hash) in cells]
    text = "".join(json.dumps({k: getattr(r, k) for k in FIELDS}, sort_keys=True) + "\n" for r in records)
    data = text.encode("utf-8")
    target = Path(path)
    if target.name.endswith(".gz"):
        data = gzip.compress(data, compresslevel=9, mtime=0)
    tmp = target.with_name(f".{target.name}.new")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise ArchiveError(f"{shorten(target)}: cannot write the archive ({exc.strerror or exc})") from None
    return len(records), bad


def read_archive(path: str | Path) -> list[RunRecord]:
    """The runs of an archive (gzipped or not); :class:`ArchiveError` at its first bad line, naming it."""
    where = shorten(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise ArchiveError(f"{where}: cannot read the archive ({exc.strerror or exc})") from None
    if raw.startswith(_GZIP_MAGIC):
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError, zlib.error):
            raise ArchiveError(f"{where}: the gzipped archive is damaged or cut short") from None
    try:
        lines = raw.decode("utf-8").splitlines()
    except UnicodeDecodeError:
        raise ArchiveError(f"{where}: not an archive of runs (not UTF-8 text)") from None
    out: list[RunRecord] = []
    seen: dict[tuple, int] = {}
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            rec = _record(line)
        except ValueError as exc:
            raise ArchiveError(f"{where}, line {number}: {exc}") from None
        if rec.key in seen:
            raise ArchiveError(f"{where}, line {number}: the same run as line {seen[rec.key]} ({_named(rec)})")
        seen[rec.key] = number
        out.append(rec)
    if not out:
        raise ArchiveError(f"{where}: the archive holds no runs")
    return out


def import_runs(path: str | Path, store: str | Path) -> tuple[int, int]:
    """Add the runs of an archive to ``store`` (created if missing): ``(stored, already there)``.

    The whole file is checked before anything is written, and its runs are
    stored in one transaction: a bad archive leaves the store as it was.
    """
    records = read_archive(path)
    with ResultsStore(store) as db:
        added = db.add_without_routes(records)
    return added, len(records) - added


def _named(rec: RunRecord) -> str:
    return f"{rec.instance} {rec.algorithm} {rec.config_hash} seed {rec.seed}"


def _record(line: str) -> RunRecord:
    """One archived run from its line; ``ValueError`` saying what is wrong with it."""
    try:
        data = json.loads(line)
    except ValueError:
        raise ValueError("not a JSON object") from None
    if not isinstance(data, dict):
        raise ValueError("not a JSON object")
    missing = [k for k in FIELDS if k not in data]
    if missing:
        raise ValueError(f"the field {missing[0]!r} is missing")
    extra = sorted(set(data) - set(FIELDS))
    if extra:
        raise ValueError(f"{shorten(extra[0], 40)!r} is not a field of a run")
    for key in _TEXT:
        if not isinstance(data[key], str) or not data[key]:
            raise ValueError(f"{key} is not a non-empty string")
    for key in _COUNTS:
        if not _is_count(data[key]):
            raise ValueError(f"{key} is not a non-negative integer")
    for key in ("total_distance", "wall_time_s"):
        if not _is_finite(data[key]) or data[key] < 0:
            raise ValueError(f"{key} is not a non-negative number")
    for key in ("simulation", "params"):
        if not isinstance(data[key], dict):
            raise ValueError(f"{key} is not a JSON object")
    if not _is_count(data["simulation"].get("budget")):
        raise ValueError("simulation has no budget (a non-negative integer)")
    rejected = data["rejected"]
    if not isinstance(rejected, list) or not all(isinstance(r, dict) and _is_count(r.get("request")) for r in rejected):
        raise ValueError("rejected is not a list of requests ({'request': N, ...})")
    expected = config_hash(data["simulation"], data["params"])
    if data["config_hash"] != expected:
        raise ValueError(
            f"config_hash {shorten(data['config_hash'], 40)!r} is not its simulation and params' ({expected})"
        )
    values: dict[str, Any] = {k: data[k] for k in FIELDS}
    values.update(total_distance=float(data["total_distance"]), wall_time_s=float(data["wall_time_s"]), routes=None)
    return RunRecord(**values)


def _is_count(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _is_finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
