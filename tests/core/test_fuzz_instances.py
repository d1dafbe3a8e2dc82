"""Fuzzed instance files: exit 2 with one line, or a schedule the validator passes; never a traceback or a hang.

Each example mutates a shipped benchmark's text -- a number, a line, a
section name, a truncation, an encoding -- writes it to a file and runs
``hyperdvrp solve FILE -o OUT.json`` in-process, then, when it succeeds,
``hyperdvrp validate FILE OUT.json``.  An exception escaping ``main`` (a
traceback) fails the example.
"""

from __future__ import annotations

import math
import re
import time

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hyperdvrp.cli import main
from hyperdvrp.core._instance import shipped_path

BASE = shipped_path("c50").read_text(encoding="utf-8")
LINES = BASE.splitlines()
NUMBER = re.compile(r"-?\d+(?:\.\d+)?")
SECTIONS = [line for line in LINES if re.fullmatch(r"[A-Z_]+", line.strip())]
ODD_NUMBERS = ["nan", "inf", "-inf", "-1", "0", "1e400", "1e308", "-0", "1.5", "3e2", "x", "", "1_0",
               "99999999999999999999", "0x10", "٣", "351", "352", "1e-300", "160", "161"]


@st.composite
def mutated(draw: st.DrawFn) -> bytes:
    lines = list(LINES)
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["number", "number", "number", "drop", "duplicate", "section", "swap",
                                     "insert"]))
        k = draw(st.integers(0, len(lines) - 1))
        if kind == "number":
            spots = list(NUMBER.finditer(lines[k]))
            if spots:
                m = draw(st.sampled_from(spots))
                new = draw(st.one_of(st.sampled_from(ODD_NUMBERS), st.integers(-10**6, 10**6).map(str),
                                     st.floats(allow_nan=True, allow_infinity=True).map(repr)))
                lines[k] = lines[k][: m.start()] + new + lines[k][m.end():]
        elif kind == "drop":
            del lines[k]
        elif kind == "duplicate":
            lines.insert(k, lines[k])
        elif kind == "section":
            lines[k] = draw(st.sampled_from(SECTIONS + ["NODE_COORD_SECTION", "DEPOT_SECTION", "TYPE : CVRP",
                                                        "NAME: \x1b[2J", "EOF", "COMMENT: x"]))
        elif kind == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[k], lines[j] = lines[j], lines[k]
        else:
            lines.insert(k, draw(st.text(max_size=20)))
    text = "\n".join(lines) + "\n"
    data = text.encode("utf-8", errors="surrogatepass")
    ending = draw(st.sampled_from(["whole", "whole", "truncate", "utf-16", "latin-1", "bom", "nul", "crlf"]))
    if ending == "truncate":
        data = data[: draw(st.integers(0, len(data)))]
    elif ending == "utf-16":
        data = text.encode("utf-16", errors="surrogatepass")
    elif ending == "latin-1":
        data = text.replace("COMMENT: Converted", "COMMENT: Convérted").encode("latin-1", errors="replace")
    elif ending == "bom":
        data = b"\xef\xbb\xbf" + data
    elif ending == "nul":
        at = draw(st.integers(0, len(data)))
        data = data[:at] + b"\x00" + data[at:]
    elif ending == "crlf":
        data = data.replace(b"\n", b"\r\n")
    return data


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture])
@given(data=mutated())
def test_a_mutated_file_is_one_line_or_a_valid_schedule(data, tmp_path_factory, capsys):
    folder = tmp_path_factory.mktemp("fuzz")
    vrp, out = folder / "day.vrp", folder / "day.json"
    vrp.write_bytes(data)
    started = time.monotonic()
    rc = main(["solve", str(vrp), "--no-progress", "-o", str(out)])  # an exception here is a traceback
    _, err = capsys.readouterr()
    assert time.monotonic() - started < 20
    if rc == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("hyperdvrp: error: "), err
        assert "\x1b" not in err and "\x00" not in err
        assert not out.exists()
        return
    assert rc == 0, err
    assert main(["validate", str(vrp), str(out)]) == 0
    report = capsys.readouterr().out
    assert report.startswith("valid: total distance ")
    assert math.isfinite(float(report.split()[3].rstrip(",")))
