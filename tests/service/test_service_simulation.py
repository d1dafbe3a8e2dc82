"""What the service adds to DaySimulation: plan-free admissions and the tentative plan, and restoring a day."""

from __future__ import annotations

from dataclasses import asdict, replace

import pytest
from fastapi.testclient import TestClient

from hyperdvrp.algorithms import default_config, make_algorithm
from hyperdvrp.core import DaySimulation, Request, instance_request, load_instance, submission_order
from hyperdvrp.service.app import create_app
from hyperdvrp.service.planner import RecoveryMismatch, build_simulation, replay_day, resumed_algorithm
from hyperdvrp.service.storage import RequestRow, ServiceStorage, SliceRow


def _day(name: str, algorithm: str = "greedy", **overrides):
    inst = load_instance(name)
    cfg = default_config(algorithm, **overrides)
    sim = DaySimulation(tuple(inst.coords[0]), inst.capacity, inst.day_length, make_algorithm(algorithm), cfg, 1,
                        inst.name)
    return inst, cfg, sim


@pytest.mark.parametrize("name", ["c50", "tai75a"])
def test_plan_free_admission_is_submit_s_answer_whenever_it_gives_one(name):
    inst, cfg, sim = _day(name, cutoff=0.9)
    far = Request(10_000, float(inst.coords[0, 0]) + inst.day_length * 0.3, float(inst.coords[0, 1]), 1.0, 0.0)
    heavy = Request(10_001, 0.0, 0.0, inst.capacity + 1, 0.0)
    told = undecided = 0
    for s, ids in enumerate(submission_order(inst, cfg)):
        extra = [replace(far, id=far.id + 10 * s), replace(heavy, id=heavy.id + 10 * s)]
        for req in [instance_request(inst, r) for r in ids] + extra:
            pred = sim.plan_free_admission(req, s)
            got = sim.submit(req)
            if pred is None:
                undecided += 1
            else:
                told += 1
                assert pred == got
        sim.plan_slice()
    assert told > inst.n_requests and undecided > 0  # both paths were taken


def test_tentative_is_the_uncommitted_rest_of_the_plan():
    inst, cfg, sim = _day("c75", "2mpso", budget=4000)
    committed: set[int] = set()
    revealed: set[int] = set()
    for ids in submission_order(inst, cfg):
        for r in ids:
            sim.submit(instance_request(inst, r))
        report = sim.plan_slice()
        revealed |= set(report.revealed)
        committed |= {c.request for c in report.committed}
        tentative = sim.tentative()
        flat = [r for route in tentative for r in route]
        assert len(flat) == len(set(flat)) and set(flat) == revealed - committed
        n_vehicles = len(sim.schedule().routes)
        assert all(route for route in tentative[n_vehicles:])  # new vehicles' routes are never empty
    assert sim.tentative() == [[] for _ in sim.schedule().routes]


def test_stored_plans_restore_a_day_exactly_and_it_goes_on(tmp_path):
    """The real clock's recovery: replaying the stored plans recommits exactly the stored stops."""
    store = tmp_path / "s.sqlite"
    inst = load_instance("c50")
    with TestClient(create_app(store)) as c:
        from hyperdvrp.core import known_at_start
        from hyperdvrp.service.client import _request_json

        morning = known_at_start(inst, 0.5)
        body = {"name": "c50", "depot": {"x": float(inst.coords[0, 0]), "y": float(inst.coords[0, 1])},
                "capacity": inst.capacity, "day_length": inst.day_length, "algorithm": "memso", "seed": 3,
                "settings": {"budget": 3000},
                "requests": [_request_json(inst, r) for r in range(1, 51) if morning[r]]}
        day_id = c.post("/days", json=body).json()["id"]
        for r in sorted((r for r in range(1, 51) if not morning[r]), key=lambda r: (inst.available[r], r)):
            if inst.available[r] > 150:
                break
            c.post(f"/days/{day_id}/clock", json={"time": float(inst.available[r])})
            c.post(f"/days/{day_id}/requests", json=_request_json(inst, r))
    storage = ServiceStorage(store)
    row = storage.days()[0]
    requests = [r for r in storage.requests(day_id) if r.source == "sim"]
    slices = storage.slices(day_id)
    assert len(slices) > 5
    resumed = resumed_algorithm(row.spec, requests, slices)
    sim = replay_day(build_simulation(row.spec, resumed), requests, slices)  # raises on a mismatch
    assert sim.next_slice == len(slices)
    while not sim.closed:
        sim.plan_slice()
    res = sim.result()
    assert res.algorithm == "memso"
    stops = {s.request: (k, i, s.arrival) for k, r in enumerate(res.schedule.routes) for i, s in enumerate(r.stops)}
    per_vehicle: dict[int, int] = {}
    for s in slices:
        for c in s.commits:
            i = per_vehicle.get(c.vehicle, 0)
            assert stops[c.request] == (c.vehicle, i, c.arrival)
            per_vehicle[c.vehicle] = i + 1
    assert sorted(stops) == sorted(r.id for r in requests if r.accepted)
    storage.close()



def _run_and_store(inst, spec):
    """Simulate ``spec``'s day as the service would; its result, and the request and slice rows its storage keeps."""
    sim = build_simulation(spec)
    requests, slices = [], []
    for s, ids in enumerate(submission_order(inst, sim.config)):
        for r in ids:
            req = instance_request(inst, r)
            adm = sim.submit(req)
            body = {"x": req.x, "y": req.y, "demand": req.demand, "service": req.service}
            requests.append(RequestRow(spec["name"], len(requests), req.id, body, req.available, "sim", adm.accepted,
                                       s, adm.reason or None))
        report = sim.plan_slice()
        slices.append(SliceRow(report.slice, report.time, report.evaluations, sim.tentative(), False,
                               list(report.committed)))
    return sim.result(), requests, slices


def test_stored_plans_restore_the_departures_a_plan_asked_for():
    """2MPSO with sampled requests sends vehicles off before late dispatch would; replaying its plans does too."""
    inst = load_instance("c100")
    cfg = default_config("2mpso", budget=20_000, slices=25, advance=0.0)
    spec = {"name": "c100", "depot": {"x": float(inst.coords[0, 0]), "y": float(inst.coords[0, 1])},
            "capacity": inst.capacity, "day_length": inst.day_length, "chosen": "2mpso",
            "params": {"anticipation": 1.0}, "config": asdict(cfg), "seed": 2}
    result, requests, slices = _run_and_store(inst, spec)
    sim = replay_day(build_simulation(spec, resumed_algorithm(spec, requests, slices)), requests, slices)
    assert sim.closed and sim.result().schedule == result.schedule
    resumed = resumed_algorithm(spec, requests, slices)
    resumed._plans = {s: (routes, evaluations, {}) for s, (routes, evaluations, _) in resumed._plans.items()}
    with pytest.raises(RecoveryMismatch, match="recommits other stops"):  # without them the same plans leave later
        replay_day(build_simulation(spec, resumed), requests, slices)
