import json

import pytest

from helpers import one_line_error, run_cli


@pytest.fixture(scope="module")
def c50_result(tmp_path_factory):
    from hyperdvrp import solve

    return solve("c50", "greedy").to_dict()


def _write(tmp_path, data, name="s.json"):
    p = tmp_path / name
    p.write_text(json.dumps(data))
    return str(p)


def test_our_own_schedule_is_valid_with_its_total(tmp_path, capsys, c50_result):
    rc, out, _ = run_cli(capsys, ["validate", "c50", _write(tmp_path, c50_result)])
    assert rc == 0
    assert out.strip() == (f"valid: total distance {c50_result['total_distance']:.2f}, "
                           f"{c50_result['vehicles']} vehicles, 50 requests served")


def test_another_tools_minimal_schedule(tmp_path, capsys):
    # one vehicle per request, leaving at 0 towards a request known at t = 0, straight back
    from hyperdvrp import load_instance
    from hyperdvrp.core import known_at_start

    inst = load_instance("c50")
    routes = []
    for r in range(1, 51):
        if not known_at_start(inst)[r]:
            continue
        d = float(inst.distance_matrix()[0, r])
        routes.append({"depart": 0, "return": 2 * d + float(inst.service[r]), "load": float(inst.demand[r]),
                       "distance": 2 * d, "stops": [{"request": r, "arrival": d, "start": d}]})
    doc = {"routes": routes, "config": {"slices": 25, "cutoff": 0.5}}
    rc, out, _ = run_cli(capsys, ["validate", "c50", _write(tmp_path, doc)])
    assert rc == 3
    lines = out.strip().splitlines()
    assert len(lines) == 1 and "23 requests are neither served nor rejected" in lines[0]


@pytest.mark.parametrize(
    "field,value,expected",
    [
        ("return", float("nan"), "route 0: its return time is NaN"),
        ("distance", float("inf"), "route 0: its distance is infinite"),
        ("load", -3, "route 0: its load is negative (-3)"),
        ("depart", "soon", "route 0: its departure is not a number (str)"),
    ],
)
def test_nan_infinite_negative_and_non_numbers_are_violations(tmp_path, capsys, c50_result, field, value, expected):
    doc = json.loads(json.dumps(c50_result))
    doc["routes"][0][field] = value
    rc, out, _ = run_cli(capsys, ["validate", "c50", _write(tmp_path, doc)])
    assert rc == 3
    assert expected in out.splitlines()


def test_a_nan_arrival_is_caught_though_every_comparison_with_it_is_false(tmp_path, capsys, c50_result):
    doc = json.loads(json.dumps(c50_result))
    stop = doc["routes"][1]["stops"][0]
    stop["arrival"] = stop["start"] = float("nan")
    rc, out, _ = run_cli(capsys, ["validate", "c50", _write(tmp_path, doc)])
    assert rc == 3
    assert f"route 1, request {stop['request']}: its arrival is NaN" in out


def test_rule_violations_one_per_line(tmp_path, capsys, c50_result):
    doc = json.loads(json.dumps(c50_result))
    doc["routes"][0]["stops"].append(dict(doc["routes"][1]["stops"][0]))  # served twice
    doc["total_distance"] += 1
    rc, out, _ = run_cli(capsys, ["validate", "c50", _write(tmp_path, doc)])
    assert rc == 3
    lines = out.strip().splitlines()
    assert any("is served twice" in line for line in lines)
    assert any(line.startswith("total_distance ") for line in lines)


@pytest.mark.parametrize(
    "doc,needle",
    [
        ("{not json", "not valid JSON"),
        ("[]", "the document is not a JSON object"),
        ({"config": {"slices": 25, "cutoff": 0.5}}, "the document has no 'routes'"),
        ({"routes": [{"depart": 0}], "config": {"slices": 25, "cutoff": 0.5}}, "routes[0] has no 'return'"),
        ({"routes": []}, "has no 'config' object"),
        ({"routes": [], "config": {"slices": 0, "cutoff": 0.5}}, "slices must be a positive integer"),
    ],
)
def test_a_document_of_another_shape_is_one_line(tmp_path, capsys, doc, needle):
    p = tmp_path / "s.json"
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    line = one_line_error(*run_cli(capsys, ["validate", "c50", str(p)])[::2])
    assert needle in line and "docs/format.md" in line or "not valid JSON" in line


def test_missing_schedule_file(tmp_path, capsys):
    line = one_line_error(*run_cli(capsys, ["validate", "c50", str(tmp_path / "none.json")])[::2])
    assert "no such file" in line


def _unservable_day(tmp_path):
    """c50 with visit 3's service taking most of the day: the simulator rejects it at its reveal."""
    from hyperdvrp.core._instance import shipped_path

    lines = shipped_path("c50").read_text().splitlines()
    k = lines.index("DURATION_SECTION")
    lines[k + 3] = "  3 340"
    p = tmp_path / "long3.vrp"
    p.write_text("\n".join(lines) + "\n")
    return p


def test_a_schedule_with_rejections_is_validated_with_them(tmp_path, capsys):
    vrp, out = _unservable_day(tmp_path), tmp_path / "r.json"
    rc, _, _ = run_cli(capsys, ["solve", str(vrp), "-o", str(out), "--no-progress"])
    assert rc == 0
    doc = json.loads(out.read_text())
    assert [r["request"] for r in doc["rejected"]] == [3]
    rc, stdout, _ = run_cli(capsys, ["validate", str(vrp), str(out)])
    assert rc == 0 and "49 requests served" in stdout
    doc["rejected"][0]["time"] = float("nan")
    rc, stdout, _ = run_cli(capsys, ["validate", str(vrp), _write(tmp_path, doc, "bad.json")])
    assert rc == 3 and "rejection 0: its time is NaN" in stdout.splitlines()
    doc["rejected"] = []
    rc, stdout, _ = run_cli(capsys, ["validate", str(vrp), _write(tmp_path, doc, "none.json")])
    assert rc == 3 and "neither served nor rejected: 3" in stdout
