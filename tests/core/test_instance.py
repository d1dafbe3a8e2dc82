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
    out.append(("missing section", "\n".join(lines[: k - 1] + lines[j - 1 :]) + "\n", None, "missing section DURATION_SECTION"))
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
        ({"coords": np.array([[0.0, 0.0], [np.nan, 1.0], [2.0, 2.0]])}, InstanceDataError, "coords of node 1 is not a finite"),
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
