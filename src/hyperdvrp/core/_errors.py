"""The one base class of every error that a user, not a bug, can cause.

The command line prints such an error as one line and exits with status 2;
any other exception is a bug and keeps its traceback.  Messages quote what
the user typed (paths, option values), never the content of a file, and the
command line passes them through :func:`printable` so that a control
character in a path or an instance name cannot drive the terminal.
"""

from __future__ import annotations

import os
import unicodedata
from pathlib import Path

__all__ = ["HyperdvrpError", "LocatedError", "printable", "shorten", "path_exists", "path_is_file", "path_is_dir"]


class HyperdvrpError(Exception):
    """Base of the errors caused by input: files, names, options, stores."""


class LocatedError(HyperdvrpError, ValueError):
    """Bad content of an input file; the message names the file, the line and the problem."""

    def __init__(self, source: object, line: int | None, problem: str):
        self.source = str(source)
        self.line = line
        self.problem = problem
        where = f"{self.source}:{line}" if line is not None else self.source
        super().__init__(f"{where}: {problem}")


def printable(text: object) -> str:
    """``text`` with every control or format character escaped (``\\x1b``, ``\\n``, ``\\u202e``).

    What the terminal gets is then exactly what is shown: an ANSI sequence in
    a file's ``NAME`` or in a file name prints as ``\\x1b[31m``, not as colour.
    """
    s = str(text)
    if s.isprintable():
        return s
    return "".join(
        ch if ch.isprintable() or unicodedata.category(ch) == "Zs" else ch.encode("unicode_escape").decode("ascii")
        for ch in s
    )


def shorten(text: object, limit: int = 80) -> str:
    """:func:`printable` ``text``, cut to about ``limit`` characters with its length said."""
    s = printable(text)
    if len(s) <= limit:
        return s
    return f"{s[: limit - 20]}... ({len(s)} characters)"


def _stat_ok(path: str | os.PathLike[str], test: str) -> bool:
    """``Path.exists/is_file/is_dir`` that turn "name too long" and the like into a user error."""
    p = Path(path)
    try:
        return bool(getattr(p, test)())
    except OSError as exc:
        raise HyperdvrpError(f"{shorten(path)}: {exc.strerror or exc}") from None
    except ValueError as exc:  # an embedded NUL byte
        raise HyperdvrpError(f"{shorten(path)}: not a usable path ({exc})") from None


def path_exists(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` exists; a path the system cannot even look up is a :class:`HyperdvrpError`."""
    return _stat_ok(path, "exists")


def path_is_file(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a file; see :func:`path_exists`."""
    return _stat_ok(path, "is_file")


def path_is_dir(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a directory; see :func:`path_exists`."""
    return _stat_ok(path, "is_dir")
