"""The dispatch service: the API's answers, its refusals, its durability, and replay == solve."""

from __future__ import annotations

import json
import math

import pytest
from fastapi.testclient import TestClient

from helpers import live_server
from hyperdvrp.algorithms import solve
from hyperdvrp.cli import main
from hyperdvrp.core import Schedule, SimulationConfig, check_schedule, load_instance
from hyperdvrp.service.app import create_app
from hyperdvrp.service.client import Replay, replay


def same_result(a: dict, b: dict) -> None:
    """Everything but the wall time: routes, times, totals, rejections, settings."""
    assert a.keys() == b.keys()
    for key in a:
        if key != "wall_time_s":
            assert a[key] == b[key], key


# --------------------------------------------------------------------------- replay == solve


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    with live_server(tmp_path_factory.mktemp("srv") / "store.sqlite") as url:
        yield url


@pytest.mark.parametrize(
    "instance, algorithm, seed, budget",
    [("c50", "greedy", 1, None), ("c75", "2mpso", 3, 8000), ("tai75a", "memso", 2, 6000), ("c100", "2mpso", 5, 4000),
     ("c50", "hgs", 3, 2000)],
)
def test_replay_with_the_manual_clock_equals_solve(server, instance, algorithm, seed, budget):
    offline = solve(instance, algorithm, seed=seed, budget=budget).to_dict()
    online = replay(instance, server, algorithm=algorithm, seed=seed, settings={"budget": budget})
    same_result(online, offline)


def test_replay_equals_solve_with_the_day_in_a_planner_process(tmp_path):
    """What ``serve`` does: each day's simulation in a process of its own; the result is still solve's."""
    offline = solve("tai75a", "2mpso", seed=4, budget=5000).to_dict()
    with live_server(tmp_path / "s.sqlite", planner="process") as url:
        same_result(replay("tai75a", url, algorithm="2mpso", seed=4, settings={"budget": 5000}), offline)


def test_replay_cli_writes_the_json_of_solve_cli(server, tmp_path):
    a, b = tmp_path / "solve.json", tmp_path / "replay.json"
    assert main(["solve", "c50", "-a", "memso", "--seed", "4", "--budget", "3000", "--cutoff", "0.7",
                 "--no-progress", "--output", str(a)]) == 0
    assert main(["replay", "c50", "--url", server, "-a", "memso", "--seed", "4", "--budget", "3000",
                 "--cutoff", "0.7", "--output", str(b)]) == 0
    same_result(json.loads(b.read_text()), json.loads(a.read_text()))


# --------------------------------------------------------------------------- the API




def req(i: int, x: float = 10.0, y: float = 10.0, demand: float = 5.0, service: float = 2.0) -> dict:
    return {"id": i, "x": x, "y": y, "demand": demand, "service": service}


def day_body(**kw) -> dict:
    body = {"name": "test", "depot": {"x": 30.0, "y": 40.0}, "capacity": 100.0, "day_length": 200.0,
            "settings": {"slices": 10}, "algorithm": "greedy", "seed": 1, "clock": {"mode": "manual"},
            "requests": [req(1, 20, 30), req(2, 40, 50), req(3, 35, 25)]}
    body.update(kw)
    return body


@pytest.fixture
def client(tmp_path):
    with TestClient(create_app(tmp_path / "s.sqlite")) as c:
        yield c


def test_a_day_from_creation_to_result(client):
    r = client.post("/days", json=day_body())
    assert r.status_code == 201
    made = r.json()
    assert made["algorithm"] == "greedy" and made["choice"] is None
    assert made["admissions"] == [{"request": i, "status": "accepted", "slice": 0} for i in (1, 2, 3)]
    day = made["id"]
    assert [d["id"] for d in client.get("/days").json()] == [day]
    st = client.get(f"/days/{day}").json()
    assert (st["time"], st["day_length"], st["slice"], st["n_slices"], st["closed"]) == (0.0, 200.0, 0, 10, False)
    assert {r["state"] for r in client.get(f"/days/{day}/requests").json()} == {"known"}
    assert client.get(f"/days/{day}/result").status_code == 409

    # a request at clock 30 is revealed at the boundary 40 (slice 2): slices 0 and 1 are planned
    assert client.post(f"/days/{day}/clock", json={"time": 30}).json()["slice"] == 2
    a = client.post(f"/days/{day}/requests", json=req(4, 60, 60)).json()["admissions"]
    assert a == [{"request": 4, "status": "accepted", "slice": 2}]
    states = {r["id"]: r["state"] for r in client.get(f"/days/{day}/requests").json()}
    assert states[4] == "known" and all(states[i] in ("pending", "committed", "served") for i in (1, 2, 3))

    # the clock reads exactly a boundary: a request posted now is revealed at that boundary
    client.post(f"/days/{day}/clock", json={"time": 60})
    assert client.get(f"/days/{day}").json()["slice"] == 3
    assert client.post(f"/days/{day}/requests", json=req(5, 25, 45)).json()["admissions"][0]["slice"] == 3

    plan = client.get(f"/days/{day}/plan").json()
    assert plan["time"] == 60 and plan["depot"] == {"x": 30.0, "y": 40.0}
    planned = {s["request"] for v in plan["vehicles"] for s in v["committed"]} | {
        r for v in plan["vehicles"] for r in v["tentative"]}
    assert planned == {1, 2, 3, 4}  # 5 is known, not planned yet

    st = client.post(f"/days/{day}/clock", json={"time": 500}).json()
    assert st["closed"] and st["slice"] == 10 and st["counts"]["served"] == 5
    res = client.get(f"/days/{day}/result").json()
    assert sorted(s["request"] for r in res["routes"] for s in r["stops"]) == [1, 2, 3, 4, 5]
    assert math.isclose(st["distance_committed"] + sum(
        math.dist(_xy(client, day, r["stops"][-1]["request"]), (30, 40)) for r in res["routes"]), res["total_distance"])
    check_schedule(_instance_of(client, day), Schedule.from_list(res["routes"], res["rejected"]),
                   SimulationConfig(**res["config"]))
    # every vehicle is back at the depot at the end of the day, and its route is its committed stops
    end = client.get(f"/days/{day}/plan").json()
    for v, route in zip(end["vehicles"], res["routes"]):
        assert v["position"] == {"x": 30.0, "y": 40.0} and v["tentative"] == []
        assert [s["request"] for s in v["committed"]] == [s["request"] for s in route["stops"]]
        assert [s["arrival"] for s in v["committed"]] == [s["arrival"] for s in route["stops"]]
    one = client.get(f"/days/{day}/vehicles/0").json()
    assert one == end["vehicles"][0]
    assert client.get(f"/days/{day}/vehicles/{len(end['vehicles'])}").status_code == 404

    # closed: nothing changes any more
    assert client.post(f"/days/{day}/requests", json=req(9)).status_code == 409
    assert client.post(f"/days/{day}/clock", json={"time": 600}).status_code == 409
    assert client.post(f"/days/{day}/requests", json=req(5, 25, 45)).json()["admissions"][0]["slice"] == 3


def _xy(client, day, rid):
    r = next(r for r in client.get(f"/days/{day}/requests").json() if r["id"] == rid)
    return (r["x"], r["y"])


def _instance_of(client, day):
    import numpy as np

    from hyperdvrp.core import Instance

    rows = sorted(client.get(f"/days/{day}/requests").json(), key=lambda r: r["id"])
    n = max(r["id"] for r in rows)
    coords, demand, service, avail = np.zeros((n + 1, 2)), np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1)
    coords[0] = (30, 40)
    for r in rows:
        coords[r["id"]] = (r["x"], r["y"])
        demand[r["id"]], service[r["id"]], avail[r["id"]] = r["demand"], r["service"], r["posted"]
    return Instance("t", 100.0, 200.0, coords, demand, service, avail)


def test_refusals_are_one_sentence_and_change_nothing(client):
    day = client.post("/days", json=day_body()).json()["id"]
    before = client.get(f"/days/{day}/requests").json()
    bad = [
        req(7, demand=-1),
        {"id": 7, "x": 1.0, "y": 2.0},  # no demand
        {**req(7), "colour": "red"},
        {"id": "seven", "x": 1, "y": 1, "demand": 1},
        {"requests": []},
    ]
    for body in bad:
        r = client.post(f"/days/{day}/requests", json=body)
        assert r.status_code == 422, body
        detail = r.json()["detail"]
        assert isinstance(detail, str) and detail.count(". ") == 0 and "\n" not in detail
    r = client.post(f"/days/{day}/requests", content=b'{"id": 7, "x": NaN, "y": 1, "demand": 1}',
                    headers={"content-type": "application/json"})
    assert r.status_code == 422
    assert client.post("/days", json=day_body(capacity=-5)).status_code == 422
    assert client.post("/days", json=day_body(settings={"cutoff": 1.5})).status_code == 422
    assert client.post("/days", json=day_body(settings={"slices": 2, "cutoff": 0.9})).status_code == 422
    assert client.post("/days", json=day_body(algorithm="nope")).status_code == 422
    assert client.post("/days", json=day_body(requests=[req(1), req(1)])).status_code == 422
    assert client.post("/days", json=day_body(clock={"mode": "real", "speed": 0})).status_code == 422
    assert client.get("/days/nope").status_code == 404
    assert client.post("/days/nope/requests", json=req(1)).status_code == 404
    assert client.post(f"/days/{day}/clock", json={"time": -1}).status_code == 422
    assert client.get(f"/days/{day}/requests").json() == before
    assert len(client.get("/days").json()) == 1


def test_admission_reasons_and_idempotency(client):
    day = client.post("/days", json=day_body()).json()["id"]
    out = client.post(f"/days/{day}/requests", json={"requests": [
        req(10, demand=150),  # over the capacity 100
        req(11, x=30, y=139),  # 99 from the depot: 198 of a 200 day, +2 service: just fits
        req(12, x=30, y=141),  # 101 from the depot: cannot be back by the end of the day
    ]}).json()["admissions"]
    assert out[0]["status"] == "rejected" and "capacity" in out[0]["reason"]
    assert out[1] == {"request": 11, "status": "accepted", "slice": 0}
    assert out[2]["status"] == "rejected" and "end of the day" in out[2]["reason"]
    # the same id with the same content: the same answer, nothing new
    again = client.post(f"/days/{day}/requests", json=req(10, demand=150)).json()["admissions"]
    assert again == [out[0]]
    assert client.post(f"/days/{day}/requests", json=req(11, x=30, y=139)).json()["admissions"] == [out[1]]
    r = client.post(f"/days/{day}/requests", json=req(11, x=31, y=139))
    assert r.status_code == 409 and "other content" in r.json()["detail"]
    # after the cut-off (0.5 of 200 for greedy)
    client.post(f"/days/{day}/clock", json={"time": 101})
    late = client.post(f"/days/{day}/requests", json=req(20)).json()["admissions"][0]
    assert late["status"] == "rejected" and "cut-off" in late["reason"]
    assert client.post(f"/days/{day}/clock", json={"time": 50}).status_code == 409  # no going back
    st = client.get(f"/days/{day}").json()
    assert st["counts"]["rejected"] == 3


def test_a_day_holds_at_most_the_visits_an_instance_may_hold(client, monkeypatch):
    """With HYPERDVRP_MAX_VISITS=4: the morning's 3 requests and one more fill the day.

    A fifth is refused (409) with nothing stored, however the post is made; a
    request already held may be posted again; a new day with 5 is refused (422).
    """
    monkeypatch.setenv("HYPERDVRP_MAX_VISITS", "4")
    day = client.post("/days", json=day_body()).json()["id"]
    r = client.post(f"/days/{day}/requests", json={"requests": [req(4), req(5)]})
    assert r.status_code == 409
    assert r.json()["detail"] == (f"day {day} holds 3 requests and 2 more would pass the 4 a day may hold "
                                  "(HYPERDVRP_MAX_VISITS)")
    assert len(client.get(f"/days/{day}/requests").json()) == 3
    assert client.post(f"/days/{day}/requests", json=req(4)).json()["admissions"][0]["status"] == "accepted"
    assert client.post(f"/days/{day}/requests", json=req(5)).status_code == 409
    assert client.post(f"/days/{day}/requests", json=req(4)).status_code == 200  # the same request again
    r = client.post("/days", json=day_body(requests=[req(i, 20 + i, 30) for i in range(1, 6)]))
    assert r.status_code == 422
    assert r.json()["detail"] == "requests: 5 requests are more than the 4 a day may hold (HYPERDVRP_MAX_VISITS)"


def test_events_stream_tells_the_day(client):
    day = client.post("/days", json=day_body()).json()["id"]
    client.post(f"/days/{day}/clock", json={"time": 30})
    client.post(f"/days/{day}/requests", json=req(4, 60, 60))
    client.post(f"/days/{day}/requests", json=req(5, demand=500))
    client.post(f"/days/{day}/clock", json={"time": 200})
    events = []
    with client.stream("GET", f"/days/{day}/events") as r:
        assert r.headers["content-type"].startswith("text/event-stream")
        name = None
        for line in r.iter_lines():
            if line.startswith("event: "):
                name = line[7:]
            elif line.startswith("data: "):
                events.append((name, json.loads(line[6:])))
    names = [n for n, _ in events]
    assert names[:3] == ["accepted"] * 3 and names[-1] == "closed"
    assert names.count("slice") == 10 and names.count("committed") == 4 and names.count("rejected") == 1
    assert [d["slice"] for n, d in events if n == "slice"] == list(range(10))
    # request 4 is accepted after slices 0 and 1 were planned, and committed after it was revealed
    assert names.index("accepted", 3) > [i for i, n in enumerate(names) if n == "slice"][1]
    res = client.get(f"/days/{day}/result").json()
    committed = {d["request"]: d for n, d in events if n == "committed"}
    for k, route in enumerate(res["routes"]):
        for s in route["stops"]:
            assert committed[s["request"]]["vehicle"] == k and committed[s["request"]]["arrival"] == s["arrival"]
    # a reconnecting reader gets only what it missed
    with client.stream("GET", f"/days/{day}/events", headers={"Last-Event-ID": str(len(events) - 1)}) as r:
        tail = [line for line in r.iter_lines() if line.startswith("event: ")]
    assert tail == ["event: closed"]


def test_token_and_body_limit(tmp_path):
    with TestClient(create_app(tmp_path / "s.sqlite", token="s3cret-token", max_body=4000)) as c:
        assert c.post("/days", json=day_body()).status_code == 401
        assert c.post("/days", json=day_body(), headers={"Authorization": "Bearer wrong"}).status_code == 401
        ok = c.post("/days", json=day_body(), headers={"Authorization": "Bearer s3cret-token"})
        assert ok.status_code == 201
        assert c.get("/days").status_code == 200  # reading needs no token
        big = day_body(requests=[req(i) for i in range(1, 200)])
        r = c.post("/days", json=big, headers={"Authorization": "Bearer s3cret-token"})
        assert r.status_code == 413 and "limit" in r.json()["detail"]
        head = b'{"name": "x", ' + b'"requests": ['
        chunks = (head + b'{"id": 1, "x": 0, "y": 0, "demand": 1},' * k for k in (50, 50, 50))
        r = c.post("/days", content=chunks, headers={"Authorization": "Bearer s3cret-token",
                                                     "content-type": "application/json"})
        assert r.status_code == 413  # no Content-Length: counted as it comes
        assert len(c.get("/days").json()) == 1
    assert "/docs" in {r.path for r in create_app(tmp_path / "s.sqlite").routes}


def test_serve_refuses_other_hosts_without_a_token(capsys, tmp_path):
    assert main(["serve", "--host", "0.0.0.0", "--store", str(tmp_path / "s.sqlite")]) == 2
    assert "--token" in capsys.readouterr().err
    foreign = tmp_path / "notes.txt"
    foreign.write_text("not a store\n")
    assert main(["serve", "--store", str(foreign)]) == 2
    assert foreign.read_text() == "not a store\n"


# --------------------------------------------------------------------------- durability


def test_a_restarted_server_goes_on_with_the_same_day(tmp_path):
    """Stop the app mid-day, start another on the same store: the same commitments, the same final result."""
    store = tmp_path / "s.sqlite"
    inst = load_instance("c50")
    offline = solve(inst, "2mpso", seed=7, budget=6000).to_dict()
    with live_server(store) as url:
        rp = Replay(inst, url, algorithm="2mpso", seed=7, settings={"budget": 6000})
        half = _HalfReplay(rp)
        half.play_until(inst.day_length * 0.45)
        day_id = rp.day_id
        before = rp.client.get(f"/days/{day_id}/plan").json()
        accepted = {r["id"] for r in rp.client.get(f"/days/{day_id}/requests").json() if r["state"] != "rejected"}
        rp.client.close()
    with live_server(store) as url:
        rp2 = Replay(inst, url, algorithm="2mpso", seed=7, settings={"budget": 6000}, day_id=day_id)
        after_restart = rp2.client.get(f"/days/{day_id}/plan").json()
        assert after_restart["vehicles"] == before["vehicles"]
        result = rp2.run()
    same_result(result, offline)
    served = {s["request"] for r in result["routes"] for s in r["stops"]}
    assert accepted <= served
    for v in before["vehicles"]:
        route = result["routes"][v["vehicle"]]["stops"]
        assert [s["request"] for s in v["committed"]] == [s["request"] for s in route[: len(v["committed"])]]


class _HalfReplay:
    """Replay's first part by hand: the day created, the later requests up to ``until`` posted."""

    def __init__(self, rp):
        self.rp = rp

    def play_until(self, until: float) -> None:
        from hyperdvrp.core import known_at_start
        from hyperdvrp.service.client import _request_json

        rp, inst = self.rp, self.rp.instance
        morning = known_at_start(inst, 0.5)
        body = {"name": inst.name, "depot": {"x": float(inst.coords[0, 0]), "y": float(inst.coords[0, 1])},
                "capacity": float(inst.capacity), "day_length": float(inst.day_length),
                "settings": rp.settings, "algorithm": rp.algorithm, "seed": rp.seed, "clock": {"mode": "manual"},
                "requests": [_request_json(inst, r) for r in range(1, inst.n_requests + 1) if morning[r]]}
        rp.day_id = rp._create(body)
        later = sorted((r for r in range(1, inst.n_requests + 1) if not morning[r]),
                       key=lambda r: (float(inst.available[r]), r))
        for r in later:
            a = float(inst.available[r])
            if a > until:
                break
            rp._call("POST", f"/days/{rp.day_id}/clock", json={"time": a})
            rp._call("POST", f"/days/{rp.day_id}/requests", json=_request_json(inst, r))
