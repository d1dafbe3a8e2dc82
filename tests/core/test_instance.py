import re

import numpy as np
import pytest

from hyperdvrp.cli import main
from hyperdvrp.core import BENCHMARKS, InstanceFormatError, UnknownInstanceError, load_instance, read_instance

# n, capacity, T, service from the benchmark's SOURCE.md
FACTS = {
    "c50": (50, 160, 351, 15), "c75": (75, 140, 346, 16), "c100": (100, 200, 399, 12),
    "c100b": (100, 200, 468, 12), "c120": (120, 200, 794, 13), "c150": (150, 200, 399, 10),
    "c199": (199, 200, 399, 9), "f71": (71, 30000, 211, 5), "f134": (134, 2210, 11741, 13),
    "tai75a": (75, 1445, 769, 32), "tai100d": (100, 1297, 782, 23), "tai150d": (150, 1874, 1025, 26),
}


@pytest.mark.parametrize("name", BENCHMARKS)
def test_every_benchmark_loads(name):
    inst = load_instance(name)
    assert inst.name == name
    assert inst.coords.shape == (inst.n_requests + 1, 2)
    assert np.all(inst.demand[1:] > 0) and inst.demand[0] == 0
    assert np.all(inst.demand <= inst.capacity)
    if name in FACTS:
        n, q, t, s = FACTS[name]
        assert (inst.n_requests, inst.capacity, inst.day_length) == (n, q, t)
        assert np.all(inst.service[1:] == s)


def test_distances_are_euclidean():
    inst = load_instance("c50")
    xy = inst.coords
    ref = np.sqrt(((xy[:, None, :] - xy[None, :, :]) ** 2).sum(-1))
    np.testing.assert_allclose(inst.distance_matrix(), ref)


def test_arrays_are_read_only():
    inst = load_instance("c50")
    with pytest.raises(ValueError):
        inst.demand[1] = 0


def test_path_and_name_load_the_same(tmp_path, c50_text):
    p = tmp_path / "mine.vrp"
    p.write_text(c50_text)
    a, b = load_instance(str(p)), load_instance("c50")
    np.testing.assert_array_equal(a.coords, b.coords)
    assert a.name == "c50"  # from the NAME header


def test_unknown_names():
    with pytest.raises(UnknownInstanceError, match="c51"):
        load_instance("c51")
    with pytest.raises(UnknownInstanceError, match="no such file"):
        load_instance("missing/c50D.vrp")


def _line_of(text: str, pattern: str) -> int:
    for k, line in enumerate(text.splitlines(), 1):
        if re.fullmatch(pattern, line):
            return k
    raise AssertionError(pattern)


def _replace_line(text: str, pattern: str, new: str | None) -> tuple[str, int]:
    lines = text.splitlines()
    k = _line_of(text, pattern)
    if new is None:
        del lines[k - 1]
    else:
        lines[k - 1] = new
    return "\n".join(lines) + "\n", k


def _cases(text: str):
    """(label, broken text, expected line or None, message regex)."""
    out = []
    # missing section: drop the DURATION_SECTION and its rows
    lines = text.splitlines()
    k = _line_of(text, "DURATION_SECTION")
    j = _line_of(text, "DEPOT_TIME_WINDOW_SECTION")
    missing = "\n".join(lines[: k - 1] + lines[j - 1 :]) + "\n"
    out.append(("missing section", missing, None, "missing section DURATION_SECTION"))
    # repeated section
    k = _line_of(text, "DEPOT_TIME_WINDOW_SECTION")
    dup = lines[: k + 1] + ["DEPOT_TIME_WINDOW_SECTION", lines[k]] + lines[k + 1 :]
    out.append(("repeated section", "\n".join(dup) + "\n", k + 2, "section DEPOT_TIME_WINDOW_SECTION is repeated"))
    # wrong count of rows: delete one demand row
    broken, k = _replace_line(text, r"  50 -\d+", None)
    out.append(("row count", broken, k - 1, "DEMAND_SECTION has 49 rows, expected 50"))
    # non-numeric field
    broken, k = _replace_line(text, r"  7 -19", "  7 -1x9")
    out.append(("non-numeric", broken, k, "demand of visit 7 is not a number"))
    # unknown visit id in TIME_AVAIL_SECTION
    lines = text.splitlines()
    start = _line_of(text, "TIME_AVAIL_SECTION")
    lines[start] = "  77 " + lines[start].split()[1]
    out.append(("unknown id", "\n".join(lines) + "\n", start + 1, "unknown visit id 77"))
    # repeated visit id in DURATION_SECTION
    lines = text.splitlines()
    start = _line_of(text, "DURATION_SECTION")
    lines[start + 1] = "  1 15"
    out.append(("repeated id", "\n".join(lines) + "\n", start + 2, "visit id 1 is repeated"))
    # negative service time
    lines = text.splitlines()
    start = _line_of(text, "DURATION_SECTION")
    lines[start + 4] = "  5 -15"
    out.append(("negative service", "\n".join(lines) + "\n", start + 5, "service time -15 of visit 5 is negative"))
    # empty working day
    broken, k = _replace_line(text, r"  0 0 351", "  0 0 0")
    out.append(("empty day", broken, k, r"working day \[0, 0\] is empty or non-positive"))
    broken, k = _replace_line(text, r"  0 0 351", "  0 0 -5")
    out.append(("negative day", broken, k, "is empty or non-positive"))
    # truncated file
    lines = text.splitlines()
    cut = _line_of(text, "TIME_AVAIL_SECTION") + 10
    out.append(("truncated", "\n".join(lines[:cut]) + "\n", cut, "truncated: it ends inside TIME_AVAIL_SECTION"))
    return out


def test_each_malformed_case_is_rejected(tmp_path, c50_text):
    cases = _cases(c50_text)
    assert len(cases) == 10
    for label, text, line, message in cases:
        p = tmp_path / f"{label.replace(' ', '_')}.vrp"
        p.write_text(text)
        with pytest.raises(InstanceFormatError) as err:
            read_instance(p)
        e = err.value
        assert str(p) in str(e), label
        assert re.search(message, str(e)), (label, str(e))
        assert e.line == line, (label, e.line, str(e))
        if line is not None:
            assert f"{p}:{line}:" in str(e)


def test_cli_rejects_a_bad_file_in_one_line(tmp_path, c50_text, capsys):
    p = tmp_path / "bad.vrp"
    lines = c50_text.splitlines()
    start = _line_of(c50_text, "DURATION_SECTION")
    lines[start + 4] = "  5 -15"
    p.write_text("\n".join(lines) + "\n")
    assert main(["solve", str(p), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"bad.vrp:{start + 5}" in err[0] and "service time -15 of visit 5 is negative" in err[0]
    assert "Traceback" not in err[0]


def test_a_request_over_the_capacity_is_rejected_at_its_reveal_and_the_day_goes_on(tmp_path, c50_text, capsys):
    p = tmp_path / "big.vrp"
    p.write_text(c50_text.replace("  7 -19", "  7 -161"))
    assert main(["solve", str(p), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "rejected        1 request: 7 (its demand 161 exceeds the vehicle capacity 160)" in out


def test_a_day_where_every_demand_exceeds_the_capacity_is_a_file_error(tmp_path, c50_text):
    text = c50_text.replace("CAPACITIES: 160", "CAPACITIES: 1")
    p = tmp_path / "tiny.vrp"
    p.write_text(text)
    with pytest.raises(InstanceFormatError, match="every demand exceeds the capacity"):
        read_instance(p)


def test_not_a_text_file(tmp_path):
    p = tmp_path / "x.vrp"
    p.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(InstanceFormatError, match="not a UTF-8 text file"):
        read_instance(p)


# ------------------------------------------------------------------ data checks, names, other formats

from hyperdvrp.core._instance import (  # noqa: E402
    AmbiguousInstanceError,
    Instance,
    InstanceDataError,
    instance_key,
    load_key,
)


def _toy(**changes):
    data = dict(
        name="toy", capacity=10.0, day_length=100.0,
        coords=np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]),
        demand=np.array([0.0, 1.0, 2.0]), service=np.zeros(3), available=np.array([0.0, 0.0, 10.0]),
    )
    data.update(changes)
    return Instance(**data)


@pytest.mark.parametrize(
    "changes,error,match",
    [
        (
            {"coords": np.array([[0.0, 0.0], [np.nan, 1.0], [2.0, 2.0]])},
            InstanceDataError,
            "coords of node 1 is not a finite",
        ),
        ({"coords": np.array([[0.0, 0.0], [np.inf, 1.0], [2.0, 2.0]])}, InstanceDataError, "not a finite"),
        ({"demand": np.array([0.0, -1.0, 2.0])}, InstanceDataError, "demand of node 1 is negative"),
        ({"service": np.array([0.0, 0.0, -3.0])}, InstanceDataError, "service of node 2 is negative"),
        ({"available": np.array([0.0, 0.0, 101.0])}, InstanceDataError, "after the end of the day"),
        ({"available": np.array([0.0, np.nan, 1.0])}, InstanceDataError, "available of node 1"),
        ({"demand": np.array([0.0, 1.0])}, InstanceDataError, r"demand has shape \(2,\), expected \(3,\)"),
        ({"capacity": float("nan")}, InstanceDataError, "capacity must be a positive finite number"),
        ({"capacity": True}, TypeError, "capacity must be a number"),
        ({"day_length": -1}, InstanceDataError, "day_length must be a positive"),
        ({"coords": "abc"}, TypeError, "coords must be an array of numbers"),
        ({"coords": np.zeros((1, 2)), "demand": np.zeros(1), "service": np.zeros(1), "available": np.zeros(1)},
         InstanceDataError, "at least one request"),
        ({"name": 5}, TypeError, "name must be a string"),
    ],
)
def test_an_instance_checks_its_own_data(changes, error, match):
    with pytest.raises(error, match=match):
        _toy(**changes)


def test_an_instance_copies_its_arrays_read_only():
    coords = [[0, 0], [1, 1], [2, 2]]
    inst = _toy(coords=coords, demand=[0, 1, 2])
    assert inst.coords.dtype == np.float64 and not inst.coords.flags.writeable
    mine = np.array([0.0, 1.0, 2.0])
    _toy(demand=mine)
    assert mine.flags.writeable  # the caller's array is left alone


def test_solve_refuses_a_nan_instance_before_running():
    import hyperdvrp

    with pytest.raises(ValueError, match="not a finite number"):
        hyperdvrp.solve(_toy(coords=[[0, 0], [np.nan, 1], [2, 2]]))


def test_too_many_visits_are_refused_before_any_matrix(tmp_path, c50_text, monkeypatch):
    text = c50_text.replace("NUM_VISITS: 50", "NUM_VISITS: 50000")
    p = tmp_path / "big.vrp"
    p.write_text(text)
    with pytest.raises(InstanceFormatError) as err:
        read_instance(p)
    assert err.value.line == _line_of(text, "NUM_VISITS: 50000")
    assert "50000 visits are more than the 10000 supported" in str(err.value)
    assert "18.6 GiB" in str(err.value) and "HYPERDVRP_MAX_VISITS" in str(err.value)
    monkeypatch.setenv("HYPERDVRP_MAX_VISITS", "20")
    with pytest.raises(InstanceFormatError, match="50 visits are more than the 20 supported"):
        load_instance("c50")
    with pytest.raises(InstanceDataError, match="more than the 20 supported"):
        _toy(coords=np.zeros((30, 2)), demand=np.zeros(30), service=np.zeros(30), available=np.zeros(30))


def _set_section(text: str, section: str, value: str) -> str:
    """Every row of ``section`` gets ``value`` as its last field."""
    out, inside = [], False
    for line in text.splitlines():
        if line.strip() == section:
            inside = True
        elif inside and line.strip() and not line.strip()[0].isdigit():
            inside = False
        elif inside and line.strip():
            line = line.rsplit(maxsplit=1)[0] + " " + value
        out.append(line)
    return "\n".join(out) + "\n"


def test_a_meaningless_day_is_one_file_error(tmp_path, c50_text):
    p = tmp_path / "long.vrp"
    p.write_text(_set_section(c50_text, "DURATION_SECTION", "351"))
    with pytest.raises(InstanceFormatError, match="every service time is at least the length of the day"):
        read_instance(p)
    p.write_text(_set_section(c50_text, "DURATION_SECTION", "347"))
    with pytest.raises(InstanceFormatError, match=r"no request can be served within the day \[0, 351\]"):
        read_instance(p)


CVRPLIB = """NAME : A-n32-k5
COMMENT : (Augerat et al, No of trucks: 5, Optimal value: 784)
TYPE : CVRP
DIMENSION : 32
EDGE_WEIGHT_TYPE : EUC_2D
CAPACITY : 100
NODE_COORD_SECTION
 1 82 76
 2 96 44
DEMAND_SECTION
1 0
2 19
DEPOT_SECTION
 1
 -1
EOF
"""


def test_a_cvrplib_file_is_told_which_format_is_expected(tmp_path):
    p = tmp_path / "A-n32-k5.vrp"
    p.write_text(CVRPLIB)
    with pytest.raises(InstanceFormatError) as err:
        read_instance(p)
    msg = str(err.value)
    assert "TSPLIB/CVRPLIB" in msg and "Kilby/VRPTEST" in msg and "docs/format.md" in msg
    assert err.value.line == 3


def test_errors_never_quote_the_file(tmp_path, c50_text):
    secret = "root:$6$S3CR3T:19000:0:99999:7:::"
    p = tmp_path / "shadow"
    p.write_text(secret + "\n")
    with pytest.raises(InstanceFormatError) as err:
        load_instance(str(p))
    assert "S3CR3T" not in str(err.value) and "root:" not in str(err.value)
    p.write_text(c50_text.replace("  7 -19", "  7 -S3CR3T"))
    with pytest.raises(InstanceFormatError) as err:
        load_instance(str(p))
    assert "S3CR3T" not in str(err.value) and "demand of visit 7" in str(err.value)


def test_a_bom_and_control_characters_in_the_name(tmp_path, c50_text):
    p = tmp_path / "bom.vrp"
    p.write_bytes(b"\xef\xbb\xbf" + c50_text.replace("NAME: c50", "NAME: \x1b[31mred\x1b[0m").encode())
    inst = read_instance(p)
    assert inst.name == "\\x1b[31mred\\x1b[0m" and "\x1b" not in inst.name


def _shipped_text(name: str) -> str:
    from hyperdvrp.core._instance import shipped_path

    return shipped_path(name).read_text()


def test_a_bare_benchmark_name_that_is_also_a_local_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c50").write_text(_shipped_text("c75"))
    with pytest.raises(AmbiguousInstanceError, match=r"write ./c50 for the file or benchmark:c50"):
        load_instance("c50")
    with pytest.raises(AmbiguousInstanceError):
        instance_key("c50")
    assert load_instance("./c50").n_requests == 75
    assert load_instance("benchmark:c50").n_requests == 50
    assert instance_key("benchmark:c50") == "c50"
    assert instance_key("./c50") == str(tmp_path / "c50")
    assert load_key("c50").n_requests == 50  # a stored key is never ambiguous


def test_names_the_system_cannot_look_up_are_one_line(capsys):
    from hyperdvrp.core import HyperdvrpError

    with pytest.raises(HyperdvrpError, match="File name too long"):
        load_instance("x" * 5000 + ".vrp")
    rc = main(["solve", "y" * 5000])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "characters)" in err[0] and len(err[0]) < 300


def test_the_cli_never_takes_a_local_file_for_a_benchmark(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c50").write_text(_shipped_text("c75"))
    for argv in (["solve", "c50"], ["experiment", "run", "--instances", "c50", "--algorithms", "greedy",
                                    "--runs", "1", "--store", "s.sqlite"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "write ./c50 for the file or benchmark:c50 for the benchmark" in err[0]
    assert not (tmp_path / "s.sqlite").exists()
    assert main(["experiment", "run", "--instances", "./c50,benchmark:c50", "--algorithms", "greedy", "--runs", "1",
                 "--budget", "0", "--workers", "1", "--no-progress", "--store", "s.sqlite"]) == 0
    capsys.readouterr()
    from hyperdvrp.experiments import ResultsStore

    with ResultsStore(tmp_path / "s.sqlite", create=False) as db:
        assert {k.instance for k in db.keys()} == {"c50", str(tmp_path / "c50")}
        totals = db.totals()
    assert totals[("c50", "greedy")] != totals[(str(tmp_path / "c50"), "greedy")]  # c50's day, and c75's


# ------------------------------------------------------------------ the reader, line by line (issue 17)
# A hand-built day small enough to number its lines: the depot at location 0, (1, 1); visit 1 at
# location 2, (7, 9), 10 from the depot; visit 2 at location 1, (4, 5), 5 from the depot (3-4-5
# triangles).  Each case below edits some lines and expects one exact message at one line: the
# messages are the reader's wording (docs/format.md describes the rules they name).

TINY = """VRPTEST 1.0
NAME: tiny
NUM_DEPOTS: 1
NUM_VISITS: 2
NUM_LOCATIONS: 3
CAPACITIES: 10
DATA_SECTION
DEPOTS
  0
DEMAND_SECTION
  1 -4
  2 -6
LOCATION_COORD_SECTION
  0 1 1
  1 4 5
  2 7 9
DEPOT_LOCATION_SECTION
  0 0
VISIT_LOCATION_SECTION
  1 2
  2 1
DURATION_SECTION
  1 5
  2 5
DEPOT_TIME_WINDOW_SECTION
  0 0 100
TIME_AVAIL_SECTION
  1 0
  2 50
EOF
"""
_KILBY = "hyperdvrp reads the Kilby/VRPTEST format with availability times, described in docs/format.md"


def _edit(edits: dict, text: str = TINY) -> str:
    """``text`` with line k (1-based) replaced by ``edits[k]`` (deleted for ``None``); key k + 0.5 inserts after k."""
    out = []
    for k, line in enumerate(text.splitlines(), 1):
        if k not in edits:
            out.append(line)
        elif edits[k] is not None:
            out.append(edits[k])
        if k + 0.5 in edits:
            out.append(edits[k + 0.5])
    return "\n".join(out) + "\n"


def test_the_tiny_day_reads_as_built_by_hand(tmp_path):
    p = tmp_path / "tiny.vrp"
    p.write_text(TINY.replace("DATA_SECTION\n", "DATA_SECTION\n\n   \n") + "anything after EOF is not read\n")
    inst = read_instance(p)
    assert (inst.name, inst.source, inst.capacity, inst.day_length) == ("tiny", str(p), 10.0, 100.0)
    assert type(inst.capacity) is float and type(inst.day_length) is float
    np.testing.assert_array_equal(inst.coords, [[1, 1], [7, 9], [4, 5]])  # visit 1 at location 2
    np.testing.assert_array_equal(inst.demand, [0, 4, 6])  # deliveries: the size is |demand|
    np.testing.assert_array_equal(inst.service, [0, 5, 5])
    np.testing.assert_array_equal(inst.available, [0, 0, 50])
    np.testing.assert_allclose(inst.distance_matrix()[0], [0, 10, 5])


ONE = """NAME: one
NUM_VISITS: 1
NUM_LOCATIONS: 1
CAPACITIES: 5
DEPOTS
  0
DEMAND_SECTION
  1 5
LOCATION_COORD_SECTION
  0 2 3
DEPOT_LOCATION_SECTION
  0 0
VISIT_LOCATION_SECTION
  1 0
DURATION_SECTION
  1 0
DEPOT_TIME_WINDOW_SECTION
  0 0 1
TIME_AVAIL_SECTION
  1 1
EOF
"""


def test_every_bound_of_the_reader_is_inclusive(tmp_path):
    """One visit, one location (the depot's), a demand exactly at the capacity, no service, a day of
    length 1 and the request revealed exactly at its end; no ``VRPTEST`` line, no ``NUM_DEPOTS`` (1 by
    default), no ``DATA_SECTION``.  Every bound is inclusive, so the day is valid."""
    p = tmp_path / "x.vrp"
    p.write_text(ONE)
    inst = read_instance(p)
    assert (inst.name, inst.n_requests, inst.capacity, inst.day_length) == ("one", 1, 5.0, 1.0)
    np.testing.assert_array_equal(inst.coords, [[2, 3], [2, 3]])
    np.testing.assert_array_equal(inst.demand, [0, 5])
    np.testing.assert_array_equal(inst.available, [0, 1])


@pytest.mark.parametrize(
    "edits",
    [
        {26: "  0 0 15", 29: "  2 15"},  # visit 2's trip, 2 * 5 + 5 = 15, exactly the day
        {11: "  1 -10", 12: "  2 -11"},  # visit 1 exactly at the capacity, visit 2 over it (rejected later)
        {16: "  3 7 9", 20: "  1 3"},  # location ids up to NUM_LOCATIONS + depot id
        {9: "  1", 16: "  4 7 9", 20: "  1 4"},  # the same with depot id 1
        {3: None},  # NUM_DEPOTS is 1 by default
        {2.5: "COMMENT: a comment is skipped anywhere", 12.5: "COMMENT: even inside a section"},
    ],
)
def test_days_on_the_edge_of_the_rules_are_read(tmp_path, edits):
    p = tmp_path / "x.vrp"
    p.write_text(_edit(edits))
    inst = read_instance(p)
    np.testing.assert_array_equal(inst.coords, [[1, 1], [7, 9], [4, 5]])


def test_the_name_falls_back_on_the_file_stem(tmp_path):
    p = tmp_path / "stem.vrp"
    p.write_text(_edit({2: None}))
    assert read_instance(p).name == "stem"
    p.write_text(_edit({2: "NAME:"}))
    assert read_instance(p).name == "stem"
    assert read_instance(p, name="given").name == "given"


_UNKNOWN_SECTION = (
    "unknown section (the format's sections are DEPOTS, DEMAND_SECTION, LOCATION_COORD_SECTION, "
    "DEPOT_LOCATION_SECTION, VISIT_LOCATION_SECTION, DURATION_SECTION, DEPOT_TIME_WINDOW_SECTION, "
    f"TIME_AVAIL_SECTION); {_KILBY}"
)
_STRAY = f"a line that is neither a header, a section name nor a row of a section; {_KILBY}"

READER_ERRORS = [
    # (edits, line, message)
    ({6.5: "NUM_VISITS: 2"}, 7, "header NUM_VISITS is repeated (first on line 4)"),
    ({6.5: "TYPE : CVRP"}, 7, f"this looks like a TSPLIB/CVRPLIB file (TYPE); {_KILBY}"),
    ({7: "NODE_COORD_SECTION"}, 7, f"this looks like a TSPLIB/CVRPLIB file (NODE_COORD_SECTION); {_KILBY}"),
    ({1.5: "CUSTOMER  XCOORD.  YCOORD."}, 2, f"this looks like a Solomon file (CUSTOMER); {_KILBY}"),
    ({7: "FOO_SECTION"}, 7, _UNKNOWN_SECTION),
    ({6.5: "hello world"}, 7, _STRAY),
    ({6.5: "  5 5"}, 7, _STRAY),  # a row right after a header
    ({7.5: "  5 5"}, 8, _STRAY),  # a row right after DATA_SECTION
    ({1: "COMMENT: first", 1.5: "VRPTEST 1.0"}, 2, _STRAY),  # VRPTEST is skipped on line 1 only
    ({k: None for k in range(7, 31)}, 6, "file is truncated: it ends without the EOF line"),
    ({11.5: "DEMAND_SECTION"}, 12, "section DEMAND_SECTION is repeated (first on line 10)"),
    ({6: None}, None, f"missing header CAPACITIES; {_KILBY}"),
    ({4: "NUM_VISITS: 2.5"}, 4, "NUM_VISITS is not an integer"),
    ({4: "NUM_VISITS: 0"}, 4, "NUM_VISITS must be at least 1"),
    ({5: "NUM_LOCATIONS: x"}, 5, "NUM_LOCATIONS is not a number"),
    ({5: "NUM_LOCATIONS: 0"}, 5, "NUM_LOCATIONS must be at least 1"),
    ({3: "NUM_DEPOTS: 1.5"}, 3, "NUM_DEPOTS is not an integer"),
    ({3: "NUM_DEPOTS: 2"}, 3, "NUM_DEPOTS is 2; only one depot is supported"),
    ({6: "CAPACITIES: 10 20"}, 6, "CAPACITIES must hold one value, got 2"),
    ({6: "CAPACITIES: 0"}, 6, "CAPACITIES must be positive, got 0"),
    ({6: "CAPACITIES: x"}, 6, "CAPACITIES is not a number"),
    ({6: "CAPACITIES: 1_0"}, 6, "CAPACITIES is not a finite number"),
    ({6: "CAPACITIES: inf"}, 6, "CAPACITIES is not a finite number"),
    ({12: None}, 11, "section DEMAND_SECTION has 1 rows, expected 2 (NUM_VISITS)"),
    ({11: None, 12: None}, 10, "section DEMAND_SECTION has 0 rows, expected 2 (NUM_VISITS)"),
    ({14: "  0 1"}, 14, "section LOCATION_COORD_SECTION: expected 3 fields, got 2"),
    ({9: "  x"}, 9, "depot id is not a number"),
    ({9: "  -1"}, 9, "depot id -1 is negative"),
    ({16: "  4 7 9"}, 16, "LOCATION_COORD_SECTION: unknown location id 4"),
    ({16: "  1 7 9"}, 16, "LOCATION_COORD_SECTION: location id 1 is repeated (first on line 15)"),
    ({15: "  1 a 5"}, 15, "x of location 1 is not a number"),
    ({15: "  1 4 a"}, 15, "y of location 1 is not a number"),
    ({18: "  0 x"}, 18, "depot location is not a number"),
    ({18: "  0 7"}, 18, "depot location 7 is not in LOCATION_COORD_SECTION"),
    ({11: "  1.5 -4"}, 11, "DEMAND_SECTION id is not an integer"),
    ({12: "  1 -6"}, 12, "DEMAND_SECTION: visit id 1 is repeated (first on line 11)"),
    ({21: "  3 1"}, 21, "VISIT_LOCATION_SECTION: unknown visit id 3"),
    ({20: "  0 2"}, 20, "VISIT_LOCATION_SECTION: unknown visit id 0"),
    ({20: "  1 7"}, 20, "visit 1 refers to unknown location 7"),
    ({20: "  1 1.5"}, 20, "location of visit 1 is not an integer"),
    ({23: "  1 x"}, 23, "service time of visit 1 is not a number"),
    ({26: "  0 x 100"}, 26, "depot opening time is not a number"),
    ({26: "  0 0 y"}, 26, "depot closing time is not a number"),
    ({26: "  0 5 100"}, 26, "depot must open at time 0, opens at 5"),
    ({26: "  0 5 5"}, 26, "working day [5, 5] is empty or non-positive"),
    ({26: "  0 -10 -5"}, 26, "working day [-10, -5] is empty or non-positive"),
    ({26: "  0 -1 0"}, 26, "working day [-1, 0] is empty or non-positive"),
    ({28: "  1 x"}, 28, "availability time of visit 1 is not a number"),
    ({28: "  1 101"}, 28, "availability time 101 of visit 1 is outside the day [0, 100]"),
    ({28: "  1 -1"}, 28, "availability time -1 of visit 1 is outside the day [0, 100]"),
    ({15: "  1 1e151 5"}, None, "coordinates are too large for distances to be finite"),
    # 1e150 passes the size check; no trip of 2e150 fits in the day
    ({15: "  1 1e150 5", 16: "  2 1e150 9"}, None,
     "no request can be served within the day [0, 100]: even the nearest (visit 1) needs 2e+150 to drive "
     "there from the depot, be served and drive back"),
    ({11: "  1 -11", 12: "  2 -11"}, None, "every demand exceeds the capacity (10): no request can be served"),
    ({23: "  1 100", 24: "  2 100"}, None,
     "every service time is at least the length of the day (100): no request can be served"),
    # visit 2 is the nearest: 5 there, 5 of service, 5 back
    ({26: "  0 0 14", 29: "  2 14"}, None,
     "no request can be served within the day [0, 14]: even the nearest (visit 2) needs 15 to drive "
     "there from the depot, be served and drive back"),
]


@pytest.mark.parametrize("edits,line,message", READER_ERRORS, ids=[m[:40] for _, _, m in READER_ERRORS])
def test_each_reader_rule_has_its_line_and_message(tmp_path, edits, line, message):
    p = tmp_path / "x.vrp"
    p.write_text(_edit(edits))
    with pytest.raises(InstanceFormatError) as err:
        read_instance(p)
    assert (err.value.path, err.value.line, err.value.problem) == (str(p), line, message)
    assert str(err.value) == (f"{p}:{line}: {message}" if line is not None else f"{p}: {message}")


def test_the_file_itself_cannot_be_read(tmp_path):
    with pytest.raises(UnknownInstanceError) as err:
        read_instance(tmp_path / "none.vrp")
    assert str(err.value) == f"{tmp_path / 'none.vrp'}: no such file"
    with pytest.raises(InstanceFormatError) as err:
        read_instance(tmp_path)
    assert str(err.value) == f"{tmp_path}: Is a directory"
    p = tmp_path / "x.vrp"
    p.write_bytes(b"NAME: \xff\n")
    with pytest.raises(InstanceFormatError) as err:
        read_instance(p)
    assert str(err.value) == f"{p}: not a UTF-8 text file (invalid start byte); {_KILBY}"


def test_the_size_of_the_matrix_that_is_refused(tmp_path, monkeypatch):
    """10,032 visits: 10,033^2 * 8 bytes = 0.74998 GiB, printed 0.7; 10,034: 10,035^2 * 8 = 0.75029, 0.8."""
    p = tmp_path / "x.vrp"
    for n, gib in ((10_032, "0.7"), (10_034, "0.8")):
        p.write_text(_edit({4: f"NUM_VISITS: {n}"}))
        with pytest.raises(InstanceFormatError) as err:
            read_instance(p)
        assert (err.value.path, err.value.line) == (str(p), 4)
        assert err.value.problem == (
            f"{n} visits are more than the 10000 supported (the distance matrix alone would take {gib} GiB); "
            "split the day into smaller instances, or set HYPERDVRP_MAX_VISITS if the machine has the memory"
        )
    monkeypatch.setenv("HYPERDVRP_MAX_VISITS", "2")
    p.write_text(TINY)
    assert read_instance(p).n_requests == 2  # exactly at the limit
    monkeypatch.setenv("HYPERDVRP_MAX_VISITS", "1")
    p.write_text(ONE)
    assert read_instance(p).n_requests == 1
    monkeypatch.setenv("HYPERDVRP_MAX_VISITS", "abc")
    with pytest.raises(InstanceDataError) as err:
        _toy()
    assert str(err.value) == "HYPERDVRP_MAX_VISITS=abc is not an integer"
    monkeypatch.setenv("HYPERDVRP_MAX_VISITS", "0")
    with pytest.raises(InstanceDataError) as err:
        _toy()
    assert str(err.value) == "HYPERDVRP_MAX_VISITS=0 must be at least 1"


def test_an_instance_on_the_edge_of_its_own_checks(monkeypatch):
    """One request (two nodes) is the least; a request revealed exactly at T is in the day; a capacity
    below 1 is positive; capacity and T are floats whatever number type was given."""
    one = _toy(coords=[[0, 0], [1, 1]], demand=[0, 1], service=[0, 0], available=[0, 100], capacity=np.int64(1),
               day_length=np.float32(100.0))
    assert one.n_requests == 1 and type(one.capacity) is float and type(one.day_length) is float
    assert _toy(capacity=0.5).capacity == 0.5
    monkeypatch.setenv("HYPERDVRP_MAX_VISITS", "2")
    assert _toy().n_requests == 2  # exactly at the limit
    with pytest.raises(InstanceDataError, match="3 visits are more than the 2 supported"):
        _toy(coords=np.zeros((4, 2)), demand=np.zeros(4), service=np.zeros(4), available=np.zeros(4))


@pytest.mark.parametrize(
    "changes,error,message",
    [
        ({"name": 5}, TypeError, "name must be a string, got int"),
        ({"source": 5}, TypeError, "source must be a string, got int"),
        ({"capacity": True}, TypeError, "capacity must be a number, got bool"),
        ({"capacity": 0}, InstanceDataError, "capacity must be a positive finite number, got 0.0"),
        ({"coords": [[0, 0], ["a", 1], [2, 2]]}, TypeError, "coords must be an array of numbers"),
        ({"coords": np.zeros((3, 3))}, InstanceDataError,
         "coords has shape (3, 3), expected (N+1, 2) with the depot and at least one request"),
        ({"coords": np.zeros((0, 2))}, InstanceDataError,
         "coords has shape (0, 2), expected (N+1, 2) with the depot and at least one request"),
        ({"coords": np.zeros(0)}, InstanceDataError,
         "coords has shape (0,), expected (N+1, 2) with the depot and at least one request"),
    ],
)
def test_an_instance_says_what_is_wrong_exactly(changes, error, message):
    with pytest.raises(error) as err:
        _toy(**changes)
    assert str(err.value) == message


def test_names_and_paths_are_told_apart():
    from hyperdvrp.core._instance import _looks_like_path, benchmark_name, shipped_path

    names = ("c50", "c50D", "benchmark:c50", "benchmark:c50D", "c50d", "zzD", "D")
    assert [benchmark_name(t) for t in names] == ["c50", "c50", "c50", "c50", None, None, None]
    assert [_looks_like_path(t) for t in ("a/b", ".x", "~x", "x.vrp", "c50", "c50D")] == [
        True, True, True, True, False, False]
    assert shipped_path("c50D").name == "c50D.vrp"
    with pytest.raises(UnknownInstanceError) as err:
        shipped_path("zz")
    assert str(err.value) == (
        "unknown instance 'zz': not a file and not one of the shipped benchmarks (" + ", ".join(BENCHMARKS) + ")")


def test_resolve_instance_says_what_it_found(tmp_path, monkeypatch):
    from pathlib import Path

    from hyperdvrp.core._instance import resolve_instance, shipped_path

    monkeypatch.chdir(tmp_path)
    (tmp_path / "day.vrp").write_text(TINY)
    assert resolve_instance(Path("day.vrp")) == ("file", Path("day.vrp"))
    assert resolve_instance("day.vrp") == ("file", Path("day.vrp"))
    assert resolve_instance("c50") == ("benchmark", shipped_path("c50"))
    assert resolve_instance("benchmark:c50") == ("benchmark", shipped_path("c50"))
    (tmp_path / "folder").mkdir()
    unknown = "unknown instance 'zz': not a file and not one of the shipped benchmarks (" + ", ".join(BENCHMARKS) + ")"
    cases = [(Path("none.vrp"), "none.vrp: no such file"), ("folder", "folder: is not a file"),
             ("a/none", "a/none: no such file"), ("zz", unknown)]
    for arg, message in cases:
        with pytest.raises(UnknownInstanceError) as err:
            resolve_instance(arg)
        assert str(err.value) == message
    with pytest.raises(TypeError) as err:
        resolve_instance(5)
    assert str(err.value) == "an instance is an Instance, a benchmark name or a path, got int"


def test_a_stored_key_of_a_file_loads_that_file(tmp_path):
    p = tmp_path / "day.vrp"
    p.write_text(TINY)
    key = instance_key(p)
    assert key == str(p.resolve())
    assert load_key(key).name == "tiny" and load_key(key).source == key
    assert load_key("c50").name == "c50" and load_instance("c50D").name == "c50"
