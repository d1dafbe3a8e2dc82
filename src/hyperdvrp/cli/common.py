"""Pieces the sub-commands share: simulation options, progress bars, output files."""

from __future__ import annotations

import argparse
import json
import math
import os
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from ..core._errors import HyperdvrpError, path_exists, path_is_dir, printable, shorten
from ..core._limits import MAX_CONNECT_TIMEOUT, MAX_SLICES, LimitError, as_count, check_budget, check_seed, check_slices

if TYPE_CHECKING:
    from matplotlib.figure import Figure


class OutputError(HyperdvrpError):
    """An output file that cannot be written."""


class UsageError(HyperdvrpError):
    """A command line argparse refuses: an unknown option, a value of the wrong kind."""


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are :class:`UsageError`: one line and exit 2, like every user error."""

    def error(self, message: str) -> NoReturn:
        command = self.prog.removeprefix("hyperdvrp").strip()
        raise UsageError(f"{command + ': ' if command else ''}{message} (see '{self.prog} --help')")


def _number_text(text: str) -> int | float:
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {shorten(text)!r}") from None


def _arg_type(check: Callable[[Any], Any], name: str) -> Callable[[str], Any]:
    """An argparse ``type=`` that reads a number and applies ``check`` (a :mod:`hyperdvrp.core._limits` check)."""

    def convert(text: str) -> Any:
        try:
            return check(_number_text(text))
        except (LimitError, TypeError) as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = name  # argparse names the type in its messages
    return convert


seed_arg = _arg_type(check_seed, "seed")
budget_arg = _arg_type(check_budget, "budget")
slices_arg = _arg_type(check_slices, "slices")
positive_int_arg = _arg_type(lambda v: as_count(v, "the value", minimum=1), "positive integer")


def _timeout(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError("the timeout must be a number of seconds")
    x = float(value)
    if not math.isfinite(x) or x <= 0 or x > MAX_CONNECT_TIMEOUT:
        raise LimitError(f"the timeout must be a number of seconds in (0, {MAX_CONNECT_TIMEOUT:g}], got {x!r}")
    return x


timeout_arg = _arg_type(_timeout, "seconds")


def add_simulation_options(p: argparse.ArgumentParser) -> None:
    """``--seed --budget --slices --cutoff --advance --dispatch``; unset ones keep the algorithm's defaults."""
    g = p.add_argument_group("simulation (unset options keep the algorithm's published defaults)")
    g.add_argument(
        "--seed",
        type=seed_arg,
        default=1,
        help="random seed, a non-negative integer; the same seed gives the same result (default 1)",
    )
    g.add_argument(
        "--budget",
        type=budget_arg,
        help="fitness evaluations for the whole day, split evenly over the slices; 1e6 is 1000000 (default 1000000)",
    )
    g.add_argument(
        "--slices",
        type=slices_arg,
        help=f"number of time slices n_ts, at most {MAX_SLICES} (2MPSO 40, MEMSO and greedy 25)",
    )
    g.add_argument("--cutoff", type=float, help="cut-off ratio T_co: no new requests after cutoff*T (default 0.5)")
    g.add_argument("--advance", type=float, help="advance-commitment ratio T_ac (2MPSO 0.04, others 0)")
    g.add_argument(
        "--dispatch",
        choices=("early", "late"),
        help="when a vehicle leaves the depot: as soon as it has stops (early) or as late as its route allows (late)",
    )


def simulation_overrides(args: argparse.Namespace) -> dict:
    return {k: getattr(args, k) for k in ("budget", "slices", "cutoff", "advance", "dispatch")}


#: the first bytes of a file of each figure format, to tell a previous figure from any other file
_FIGURE_MAGIC: dict[str, tuple[bytes, ...]] = {
    "png": (b"\x89PNG",),
    "pdf": (b"%PDF",),
    "jpg": (b"\xff\xd8",),
    "jpeg": (b"\xff\xd8",),
    "tif": (b"II*\x00", b"MM\x00*"),
    "tiff": (b"II*\x00", b"MM\x00*"),
    "webp": (b"RIFF",),
    "eps": (b"%!PS",),
    "ps": (b"%!PS",),
    "svgz": (b"\x1f\x8b",),
}


def figure_formats() -> dict[str, str]:
    """The figure formats matplotlib can write here: suffix -> description."""
    from matplotlib.figure import Figure

    return dict(Figure().canvas.get_supported_filetypes())


def _head(path: Path, n: int = 512) -> bytes:
    try:
        with path.open("rb") as fh:
            return fh.read(n)
    except OSError:
        return b""


def _is_result_json(path: Path) -> bool:
    """Whether ``path`` holds a result this package wrote (a JSON object with ``routes``)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and "routes" in data and "total_distance" in data


def _is_figure(path: Path, fmt: str) -> bool:
    head = _head(path)
    if fmt == "svg":
        return b"<svg" in head or head.lstrip().startswith(b"<?xml")
    if fmt == "pgf":
        return head.startswith(b"%%")
    return any(head.startswith(m) for m in _FIGURE_MAGIC.get(fmt, ()))


@dataclass(frozen=True)
class Output:
    """A checked output file: where, what it holds, and whether it replaces a previous one."""

    option: str
    path: Path
    kind: str
    replaces: bool

    def __str__(self) -> str:
        return printable(self.path)

    def line(self, what: str) -> str:
        """The summary line that names the file, saying when it replaced an older one."""
        note = " (replaced the previous one)" if self.replaces else ""
        return f"{what:<15} {printable(self.path)}{note}"


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
        return a.resolve() == b.resolve()
    except (OSError, ValueError):
        return False


class Outputs:
    """The output files of one command, checked together before any work.

    * an output never replaces an input (``solve x.vrp -o x.vrp``);
    * two outputs never share a path (``-o out.png --plot out.png``);
    * an existing file is replaced only by output of its own kind (a result
      JSON by a result JSON, a PNG by a PNG), and the command says so;
    * a figure's format is its suffix, which must be one matplotlib writes.

    Parameters
    ----------
    inputs
        The files the command reads (``None`` entries are ignored).
    """

    def __init__(self, inputs: Iterable[str | Path | None] = ()):
        self.inputs = [Path(p) for p in inputs if p is not None]
        self.outputs: list[Output] = []

    def _check(self, option: str, text: str) -> Path:
        p = Path(text)
        if path_is_dir(p):
            raise OutputError(f"{option} {shorten(text)}: is a directory, expected a file name")
        if not path_is_dir(p.parent if str(p.parent) else Path(".")):
            raise OutputError(f"{option} {shorten(text)}: directory {shorten(p.parent)} does not exist")
        for source in self.inputs:
            if _same_file(p, source):
                raise OutputError(
                    f"{option} {shorten(text)}: is an input of this command; it would be replaced "
                    "by the output, choose another name"
                )
        for other in self.outputs:
            if _same_file(p, other.path):
                raise OutputError(
                    f"{option} {shorten(text)}: is also the file of {other.option}; give each output its own name"
                )
        return p

    def result(self, option: str, text: str | None) -> Output | None:
        """A result JSON file (``--output``)."""
        if text is None:
            return None
        return self._claim(option, text, "result", _is_result_json, "a result of hyperdvrp")

    def figure(self, option: str, text: str | None) -> Output | None:
        """A figure file (``--plot``); its suffix names the format."""
        if text is None:
            return None
        p = Path(text)
        fmt = p.suffix.lstrip(".").lower()
        formats = figure_formats()
        if not fmt:
            raise OutputError(
                f"{option} {shorten(text)}: the file name needs a suffix that names the format, "
                f"like {shorten(text)}.png (one of .{', .'.join(sorted(formats))})"
            )
        if fmt not in formats:
            raise OutputError(
                f"{option} {shorten(text)}: .{printable(fmt)} is not a figure format; use one of "
                f".{', .'.join(sorted(formats))}"
            )
        return self._claim(option, text, f"figure:{fmt}", lambda q: _is_figure(q, fmt), f"a .{fmt} figure")

    def page(self, option: str, text: str | None) -> Output | None:
        """An HTML page (``--html``): its suffix must be ``.html``, an existing file must be a page."""
        if text is None:
            return None
        p = Path(text)
        if p.suffix.lower() not in (".html", ".htm"):
            raise OutputError(f"{option} {shorten(text)}: a page's file name ends in .html")
        return self._claim(
            option, text, "page", lambda q: _head(q).lstrip().lower().startswith(b"<!doctype html"), "an HTML page"
        )

    def instance(self, option: str, text: str | None) -> Output | None:
        """An instance file in the Kilby format (``instances generate --output``): an existing file must be one."""
        if text is None:
            return None
        return self._claim(
            option,
            text,
            "instance",
            lambda q: _head(q).lstrip(b"\xef\xbb\xbf").startswith(b"VRPTEST"),
            "a Kilby-format instance",
        )

    def _claim(self, option: str, text: str, kind: str, is_kind: Callable[[Path], bool], what: str) -> Output:
        """Check ``text`` as an output of ``kind``; an existing file is replaced only if ``is_kind`` says it is one."""
        p = self._check(option, text)
        replaces = path_exists(p)
        if replaces and not is_kind(p):
            raise OutputError(
                f"{option} {shorten(text)}: exists and is not {what}; it is left as it is: "
                "remove it or choose another name"
            )
        out = Output(option, p, kind, replaces)
        self.outputs.append(out)
        return out


def writable(path: str | None) -> Path | None:
    """Check before any work that ``path`` can be created, so a long run is not lost at the end."""
    if path is None:
        return None
    p = Path(path)
    if path_is_dir(p):
        raise OutputError(f"{shorten(p)}: is a directory, expected a file name")
    if not path_is_dir(p.parent if str(p.parent) else Path(".")):
        raise OutputError(f"{shorten(p)}: directory {shorten(p.parent)} does not exist")
    return p


def _atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    """Write through a temporary file next to ``path``: a failed write leaves the old file whole."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(f"{shorten(path)}: cannot write ({exc.strerror or exc})") from None
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path: Path | Output, text: str) -> None:
    """Write ``text`` to ``path`` atomically (UTF-8)."""
    target = path.path if isinstance(path, Output) else path

    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    _atomic_write(target, write)


def write_json(path: Path | Output, data: object) -> None:
    target = path.path if isinstance(path, Output) else path
    text = json.dumps(data, indent=2) + "\n"

    def write(tmp: Path) -> None:
        tmp.write_text(text, encoding="utf-8")

    _atomic_write(target, write)


def save_figure(figure: Figure, path: Path | Output, **kwargs: Any) -> None:
    """Save ``figure`` in the format of ``path``'s suffix, atomically."""
    target = path.path if isinstance(path, Output) else path
    fmt = target.suffix.lstrip(".").lower()
    _atomic_write(target, lambda tmp: figure.savefig(tmp, format=fmt, **kwargs))


@contextmanager
def progress_bar(
    label: str, total: int | None = None, enabled: bool = True, unit: str = "slices"
) -> Iterator[Callable[[int, int], None]]:
    """A rich progress bar on stderr fed by ``update(done, total)`` callbacks; silent when disabled.

    ``total`` (the number of time slices) is shown from the start, and the two
    times are labelled: ``elapsed`` and ``left`` (the estimate).
    """
    if not enabled:
        yield lambda done, total: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    with Progress(
        TextColumn("{task.description}", markup=False),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn(unit),
        TextColumn("elapsed"),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        transient=True,
        console=Console(stderr=True),
    ) as prog:
        task = prog.add_task(printable(label), total=total)

        def update(done: int, total: int) -> None:
            prog.update(task, completed=done, total=total)

        yield update
