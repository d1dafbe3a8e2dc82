"""The night job and the morning choice: a finished day trains the model the next 'auto' day uses."""

from __future__ import annotations

from dataclasses import replace

from fastapi.testclient import TestClient

from helpers import fill, live_server
from hyperdvrp.cli import main
from hyperdvrp.core import BENCHMARKS, load_instance
from hyperdvrp.experiments import HyperHeuristic, ResultsStore, execute_run, published_spec
from hyperdvrp.service.app import create_app
from hyperdvrp.service.client import Replay
from hyperdvrp.service.night import day_file, train

BUDGET = 2000


def test_train_runs_the_other_algorithm_on_the_day_as_it_happened(tmp_path, capsys):
    store = tmp_path / "s.sqlite"
    with live_server(store) as url:
        day_result = Replay(load_instance("c50"), url, algorithm="memso", seed=2, settings={"budget": BUDGET}).run()
        day_id = Replay(load_instance("c50"), url).client.get("/days").json()[0]["id"]
    runs = train(store)
    key = str(day_file(store, day_id))
    assert [(r.algorithm, r.outcome) for r in runs] == [("memso", "from the day"), ("2mpso", "ran")]
    with ResultsStore(store) as db:
        stored = {r.algorithm: r for r in db.runs(instance=key, schedules=True)}
    assert stored["memso"].total_distance == day_result["total_distance"]
    # the day's file is the day: MEMSO replayed offline on it gives the service's result
    again = execute_run(published_spec(key, "memso", 2, BUDGET))
    assert again.total_distance == day_result["total_distance"] and again.routes == stored["memso"].routes
    assert stored["2mpso"].total_distance == execute_run(published_spec(key, "2mpso", 2, BUDGET)).total_distance
    # every night: what is stored is not run again
    assert main(["train", "--store", str(store)]) == 0
    assert "0 runs stored, 2 already there" in capsys.readouterr().out


def _auto_day(client, inst, seed=1) -> dict:
    from hyperdvrp.core import known_at_start
    from hyperdvrp.service.client import _request_json

    morning = known_at_start(inst, 0.5)
    body = {"name": inst.name, "depot": {"x": float(inst.coords[0, 0]), "y": float(inst.coords[0, 1])},
            "capacity": inst.capacity, "day_length": inst.day_length, "algorithm": "auto", "seed": seed,
            "settings": {"budget": BUDGET},
            "requests": [_request_json(inst, r) for r in range(1, inst.n_requests + 1) if morning[r]]}
    r = client.post("/days", json=body)
    assert r.status_code == 201, r.text
    return r.json()


def test_the_next_auto_day_is_chosen_by_a_model_that_learnt_from_the_night(tmp_path):
    store = fill(tmp_path / "s.sqlite", BENCHMARKS[:11], budget=BUDGET)  # one instance short of a fit
    inst = load_instance("c75")
    with TestClient(create_app(store)) as c:
        first = _auto_day(c, inst)
        assert first["algorithm"] in ("memso", "2mpso")
        choice = first["choice"]
        assert choice["model_source"] == "paper" and set(choice) >= {"prediction", "features", "model_source"}
        assert (choice["prediction"] < 1) == (first["algorithm"] == "memso")
        c.post(f"/days/{first['id']}/clock", json={"time": inst.day_length})
    runs = train(store)
    assert {r.algorithm for r in runs} == {"memso", "2mpso"}
    assert HyperHeuristic(store, budget=BUDGET).fit().model_source_ == "store"
    with TestClient(create_app(store)) as c:
        second = _auto_day(c, inst, seed=2)
        assert second["choice"]["model_source"] == "store"


def test_auto_needs_a_morning(tmp_path):
    with TestClient(create_app(tmp_path / "s.sqlite")) as c:
        body = {"depot": {"x": 0, "y": 0}, "capacity": 10, "day_length": 100, "algorithm": "auto",
                "requests": [{"id": 1, "x": 1, "y": 1, "demand": 1}]}
        r = c.post("/days", json=body)
        assert r.status_code == 422 and "auto" in r.json()["detail"]
        assert c.get("/days").json() == []


def test_auto_uses_choose_day_with_the_declared_area(tmp_path):
    inst = load_instance("c50")
    with TestClient(create_app(tmp_path / "s.sqlite")) as c:
        from hyperdvrp.service.client import _request_json

        body = {"depot": {"x": float(inst.coords[0, 0]), "y": float(inst.coords[0, 1])}, "capacity": inst.capacity,
                "day_length": inst.day_length, "algorithm": "auto", "area": [0, 0, 100, 100],
                "requests": [_request_json(inst, r) for r in range(1, 20)]}
        narrow = c.post("/days", json=body).json()["choice"]["features"]
        body["area"] = [-500, -500, 500, 500]
        wide = c.post("/days", json=body).json()["choice"]["features"]
        assert narrow["sd_x"] != wide["sd_x"]  # the area is the frame of the min-max scaling


def test_the_night_keeps_a_days_rejections_and_replays_them_offline(tmp_path):
    """A c50 day with request 7 over the capacity (161 of 160): the rejection is stored with the day's
    own run, under the request number of the day's file, and the offline run on the file rejects it too."""
    store = tmp_path / "s.sqlite"
    c50 = load_instance("c50")
    demand = c50.demand.copy()
    demand[7] = 161.0
    inst = replace(c50, demand=demand)
    with live_server(store) as url:
        rp = Replay(inst, url, algorithm="memso", seed=1, settings={"budget": BUDGET})
        day_result = rp.run()
        day_id = rp.client.get("/days").json()[0]["id"]
    assert [r["request"] for r in day_result["rejected"]] == [7]
    train(store, algorithms=("memso",))
    key = str(day_file(store, day_id))
    with ResultsStore(store) as db:
        (own,) = db.runs(instance=key, schedules=True)
    again = execute_run(published_spec(key, "memso", 1, BUDGET))
    assert own.rejected == again.rejected and len(own.rejected) == 1
    assert again.total_distance == own.total_distance == day_result["total_distance"]
