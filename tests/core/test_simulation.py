from dataclasses import replace

import numpy as np
import pytest

from hyperdvrp.algorithms import Greedy
from hyperdvrp.core import (
    BENCHMARKS,
    ConfigError,
    DaySimulation,
    Plan,
    PlanError,
    SimulationConfig,
    instance_request,
    known_at_start,
    load_instance,
    reveal_slices,
    simulate,
    submission_order,
    validate,
)

# requests with a_i > 0.5 T, from the benchmarks' SOURCE.md
AFTER_CUTOFF = {"c50": 27, "c75": 36, "c100": 41, "c199": 105, "f134": 57, "tai150a": 81}


class Recorder(Greedy):
    """Greedy that keeps every snapshot it was shown."""

    def start(self, day, config, rng):
        super().start(day, config, rng)
        self.snapshots = []

    def optimize(self, snapshot):
        self.snapshots.append(snapshot)
        return super().optimize(snapshot)


@pytest.mark.parametrize("name", sorted(AFTER_CUTOFF))
def test_known_at_start(name):
    inst = load_instance(name)
    extra = int(np.sum(inst.available[1:] == 0))  # c199 has one request left from the previous day
    assert known_at_start(inst).sum() == AFTER_CUTOFF[name] + extra
    assert not known_at_start(inst)[0]


def test_c199_request_with_zero_availability_is_known_at_start():
    inst = load_instance("c199")
    zero = np.flatnonzero(inst.available == 0)
    zero = zero[zero > 0]
    assert zero.size == 1 and known_at_start(inst)[zero[0]]


@pytest.mark.parametrize("slices", [10, 25, 40])
def test_reveal_at_first_boundary_after_availability(slices):
    inst = load_instance("c100")
    s = reveal_slices(inst, slices, 0.5)
    t = s * inst.day_length / slices
    dynamic = ~known_at_start(inst)
    dynamic[0] = False
    assert np.all(t[dynamic] >= inst.available[dynamic])
    assert np.all((s[dynamic] - 1) * inst.day_length / slices < inst.available[dynamic])
    assert s.max() <= slices - 1


def test_snapshots_follow_the_rules():
    inst = load_instance("c75")
    cfg = SimulationConfig(slices=20, budget=1003)
    algo = Recorder()
    result = simulate(inst, algo, cfg, seed=3)
    snaps = algo.snapshots
    assert len(snaps) == 20
    assert [s.budget for s in snaps] == [51] * 3 + [50] * 17  # 1003 = 20 * 50 + 3, the 3 to the first slices
    a, T = inst.available[1:], inst.day_length
    for snap in snaps:
        # the known day holds exactly the requests revealed by now -- arrived by t_s, or known from the
        # start (a = 0 or a > 0.5 T) -- and nothing else
        assert snap.day.n_requests == int(np.sum((a <= snap.time) | (a == 0) | (a > 0.5 * T)))
        assert np.all(snap.day.reveal_time <= snap.time)
    for prev, cur in zip(snaps, snaps[1:]):
        assert cur.time > prev.time
        # committed stops never change vehicle or position
        assert len(cur.vehicles) >= len(prev.vehicles)
        for a, b in zip(prev.vehicles, cur.vehicles):
            assert b.committed[: len(a.committed)] == a.committed
        # known indices never change: the earlier day is a prefix of the later one
        k = prev.day.n_requests + 1
        assert np.array_equal(cur.day.coords[:k], prev.day.coords[:k])
    assert validate(inst, result.schedule, cfg) == []


def test_advance_one_commits_everything_at_once():
    inst = load_instance("c50")
    algo = Recorder()
    simulate(inst, algo, SimulationConfig(advance=1.0), seed=1)
    first = set(algo.snapshots[0].pending.tolist())
    assert first and not first & set(algo.snapshots[1].pending.tolist())


def test_dispatch_policies_on_a_static_day():
    inst = load_instance("c50")
    early = simulate(inst, Greedy(), SimulationConfig(cutoff=0.0, dispatch="early"), seed=1)
    late = simulate(inst, Greedy(), SimulationConfig(cutoff=0.0, dispatch="late"), seed=1)
    assert all(r.depart == 0.0 for r in early.schedule.routes)
    # waiting at the depot as long as the route fits: back exactly at the end of the day
    assert all(abs(r.return_time - inst.day_length) < 1e-6 for r in late.schedule.routes)
    assert all(r.depart > 0 for r in late.schedule.routes)


class LeaveBy(Greedy):
    """Greedy asking every new vehicle to leave the depot by ``when(snapshot)``."""

    def __init__(self, when):
        super().__init__()
        self.when = when

    def optimize(self, snapshot):
        plan = super().optimize(snapshot)
        new = range(len(snapshot.vehicles), len(plan.routes))
        return Plan(plan.routes, plan.evaluations, {i: self.when(snapshot) for i in new if plan.routes[i]})


def test_a_plan_s_leave_by_sends_a_vehicle_off_before_late_dispatch_would():
    inst = load_instance("c50")
    late, early = SimulationConfig(cutoff=0.0), SimulationConfig(cutoff=0.0, dispatch="early")
    now = simulate(inst, LeaveBy(lambda s: s.time), late, seed=1)
    assert now.schedule == simulate(inst, Greedy(), early, seed=1).schedule
    assert validate(inst, now.schedule, late) == []
    half = simulate(inst, LeaveBy(lambda s: 0.5 * s.day.day_length), late, seed=1)
    plain = simulate(inst, Greedy(), late, seed=1)
    assert [min(r.depart, 0.5 * inst.day_length) for r in plain.schedule.routes] == [
        r.depart for r in half.schedule.routes]
    assert validate(inst, half.schedule, late) == []
    # a time after the one late dispatch picks changes nothing; early dispatch leaves at once anyway
    assert simulate(inst, LeaveBy(lambda s: s.day.day_length), late, seed=1).schedule == plain.schedule
    assert simulate(inst, LeaveBy(lambda s: 0.5 * s.day.day_length), early, seed=1).schedule == now.schedule


@pytest.mark.parametrize("dispatch", ["early", "late"])
@pytest.mark.parametrize("name", BENCHMARKS)
def test_greedy_is_valid_on_every_benchmark(name, dispatch):
    inst = load_instance(name)
    cfg = SimulationConfig(dispatch=dispatch, advance=0.02)
    result = simulate(inst, Greedy(), cfg, seed=1)
    assert validate(inst, result.schedule, cfg) == []
    assert sorted(r for route in result.schedule.routes for r in route.requests) == list(range(1, inst.n_requests + 1))


class Broken(Greedy):
    def __init__(self, how):
        self.how = how

    def optimize(self, snapshot):
        plan = super().optimize(snapshot)
        routes = [list(r) for r in plan.routes]
        if self.how == "drop" and snapshot.pending.size:
            next(r for r in routes if r).pop()
        elif self.how == "budget":
            return Plan(routes, evaluations=snapshot.budget + 1)
        elif self.how == "overload":
            return Plan([[int(r) for r in snapshot.pending]] + [[] for _ in routes])
        elif self.how == "not a plan":
            return routes
        elif self.how in ("nan", "negative"):
            return Plan(routes, evaluations=float("nan") if self.how == "nan" else -1)
        elif self.how == "float ids":
            return Plan([[float(r) for r in route] for route in routes])
        elif self.how == "leave_by old" and snapshot.vehicles:  # a vehicle on the road has left already
            return Plan(routes, leave_by={0: snapshot.time})
        elif self.how in ("leave_by nan", "leave_by list") and len(routes) > len(snapshot.vehicles):
            bad = {len(snapshot.vehicles): float("nan")} if self.how == "leave_by nan" else [0.0]
            return Plan(routes, leave_by=bad)
        return Plan(routes)


@pytest.mark.parametrize("how,match", [("drop", "each pending request once"), ("budget", "over the slice budget"),
                                       ("overload", "infeasible"), ("not a plan", "returned list, not a Plan"),
                                       ("nan", "non-negative integer, got nan"), ("negative", "got -1"),
                                       ("float ids", "lists of known indices"),
                                       ("leave_by old", r"leave_by names route 0, not a new vehicle's \(routes [1-9]"),
                                       ("leave_by nan", "leave_by of route 0 must be a finite time, got nan"),
                                       ("leave_by list", "leave_by must be a dict of route index to time, got list")])
def test_protocol_breaches_are_caught(how, match):
    with pytest.raises(PlanError, match=match):
        simulate(load_instance("c50"), Broken(how), SimulationConfig(budget=100), seed=1)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"slices": 0}, "slices must be a positive integer, got 0"),
        ({"slices": 2.5}, "slices must be a positive integer, got 2.5"),
        ({"cutoff": 1.0}, r"cutoff must be in \[0, 1\), got 1.0"),
        ({"cutoff": -0.1}, r"cutoff must be in \[0, 1\), got -0.1"),
        ({"advance": 1.5}, r"advance must be in \[0, 1\], got 1.5"),
        ({"advance": -0.5}, r"advance must be in \[0, 1\], got -0.5"),
        ({"budget": -1}, "budget must be a non-negative integer, got -1"),
        ({"budget": 2.0}, "budget must be a non-negative integer, got 2.0"),
        ({"dispatch": "noon"}, "dispatch must be 'early' or 'late', got 'noon'"),
        ({"slices": 10_001}, r"^slices 10001 is more than the 10000 supported; use fewer slices$"),
        ({"cutoff": float("nan")}, "^cutoff must be a finite number, got nan$"),
        ({"cutoff": "0.5"}, "^cutoff must be a finite number, got '0.5'$"),
        ({"advance": True}, "^advance must be a finite number, got True$"),  # a bool is an int, not a number here
        ({"slices": 1}, "cutoff 0.5 with 1 slices reveals requests at the last slice boundary or later"),
        # ceil(0.76 * 4) = 4: a request at 0.76 T would be revealed at t_4 = T
        ({"slices": 4, "cutoff": 0.76}, "leaving no time to serve them; use more slices or an earlier cut-off"),
    ],
)
def test_bad_config(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        SimulationConfig(**kwargs)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"slices": 1, "cutoff": 0.0},  # one slice, a static day
        {"slices": 10_000},  # MAX_SLICES
        {"slices": 4, "cutoff": 0.75},  # ceil(0.75 * 4) = 3: revealed at the last slice, t_3
        {"budget": 0},
        {"advance": 0.0},
        {"advance": 1.0},
        {"cutoff": 0.0},
    ],
)
def test_config_on_its_boundaries_is_accepted(kwargs):
    config = SimulationConfig(**kwargs)
    assert all(getattr(config, k) == v for k, v in kwargs.items())


def test_config_round_trip():
    cfg = SimulationConfig(slices=40, advance=0.04)
    assert SimulationConfig(**cfg.to_dict()) == cfg
    assert replace(cfg, budget=5).budget == 5


def test_the_snapshot_carries_the_previous_plan_minus_its_commitments():
    """What a member taking over starts from: the last plan's free stops, aligned to the vehicles, no new request."""
    inst = load_instance("tai75a")
    cfg = SimulationConfig(slices=20, budget=0)
    plans: list[tuple[object, list[list[int]]]] = []
    greedy = Greedy()
    optimize = greedy.optimize

    def watched(snapshot):
        plan = optimize(snapshot)
        plans.append((snapshot, [list(r) for r in plan.routes]))
        return plan

    greedy.optimize = watched
    simulate(inst, greedy, cfg, seed=1)
    assert plans[0][0].previous == ()
    handed = 0
    for (prev, routes), (cur, _) in zip(plans, plans[1:]):
        previous = [list(r) for r in cur.previous]
        done = {r for v in cur.vehicles for r in v.committed}
        # every pending request of the last slice that is still pending, and only those
        assert sorted(r for route in previous for r in route) == sorted(set(prev.pending.tolist()) - done)
        assert not set(cur.new.tolist()) & {r for route in previous for r in route}
        assert len(previous) >= len(cur.vehicles)
        # the vehicles' tails are the planned routes of the last slice minus what got committed
        for i in range(len(prev.vehicles)):
            assert previous[i] == [r for r in routes[i] if r not in done]
        handed += sum(map(len, previous)) > 0
        assert not cur.handover(cur.slice_index - 1) and cur.handover(-1)
    assert handed >= 10


# ---------------------------------------------------------------- DaySimulation and Result, on hand-built days

HAND = SimulationConfig(slices=4, cutoff=0.0, advance=0.0, budget=8, dispatch="early")


def _hand_day(algorithm=None, **kwargs):
    from helpers import Scripted

    return DaySimulation((0.0, 0.0), 100.0, 100.0, algorithm or Scripted(), HAND, **kwargs)


def test_result_json_by_hand():
    """Request 1 at (3, 4), demand 1; request 2 of demand 101 over the capacity 100.

    Request 2 is rejected at 0 for its demand; request 1 rides alone from 0: arrives at 5, back at 10,
    distance 10.  The budget 8 is 2 per slice, all spent.
    """
    from helpers import day, run

    result, _ = run(day([(3, 4), (1, 0)], demand=[1, 101]), "chain", **HAND.to_dict())
    assert result.to_dict() == {
        "instance": "hand",
        "algorithm": "scripted",
        "seed": 0,
        "config": {"slices": 4, "cutoff": 0.0, "advance": 0.0, "budget": 8, "dispatch": "early"},
        "params": {},
        "total_distance": 10.0,
        "vehicles": 1,
        "evaluations": 8,
        "wall_time_s": result.wall_time_s,
        "routes": [{"depart": 0.0, "return": 10.0, "load": 1.0, "distance": 10.0,
                    "stops": [{"request": 1, "arrival": 5.0, "start": 5.0}]}],
        "rejected": [{"request": 2, "time": 0.0, "reason": "its demand 101 exceeds the vehicle capacity 100"}],
    }


def test_wall_time_is_the_sum_of_the_slices(monkeypatch):
    """With a clock that ticks 1 at every reading, each of the 4 slices reads it twice (start, end):
    1 per slice, 4 for the day."""
    import itertools
    import types

    from helpers import day, run
    from hyperdvrp.core import _simulation

    ticks = itertools.count()
    monkeypatch.setattr(_simulation, "_time", types.SimpleNamespace(perf_counter=lambda: float(next(ticks))))
    result, _ = run(day([(3, 4)]), "chain", **HAND.to_dict())
    assert result.wall_time_s == 4.0


def test_a_day_s_defaults_and_its_depot():
    """Without seed and name: seed 0 (the generator is default_rng(0)) and the name ''; known index 0 is
    the depot, request id 0, demand and service 0 in the known day."""
    from hyperdvrp.core import Request

    sim = _hand_day()
    sim.submit(Request(7, 3.0, 4.0, 2.0, 1.0))
    while not sim.closed:
        sim.plan_slice()
    result = sim.result()
    assert (result.instance, result.seed, sim.request_id(0), sim.request_id(1)) == ("", 0, 0, 7)
    assert sim.algorithm.rng.random() == np.random.default_rng(0).random()
    known = sim.algorithm.snapshots[0].day
    assert known.demand.tolist() == [0.0, 2.0] and known.service.tolist() == [0.0, 1.0]


def test_what_the_algorithm_is_handed():
    """start() gets the day's configuration; every snapshot the slice count, the configuration and the
    deadline of plan_slice; its index arrays are int64 even when empty (numpy indexes with no other)."""
    from helpers import Scripted
    from hyperdvrp.core import Request

    class Starting(Scripted):
        def start(self, day, config, rng):
            super().start(day, config, rng)
            self.started_with = config

    sim = _hand_day(Starting())
    sim.submit(Request(1, 3.0, 4.0, 1.0, 0.0))
    sim.plan_slice(deadline=123.5)
    sim.plan_slice()
    algo = sim.algorithm
    assert algo.started_with is HAND
    first, second = algo.snapshots
    assert (first.n_slices, first.config, first.deadline, second.deadline) == (4, HAND, 123.5, None)
    assert second.new.size == 0 and second.pending.size == 0
    assert second.new.dtype == np.int64 and second.pending.dtype == np.int64


def test_the_result_keeps_the_algorithm_s_parameters():
    """The result's params are what the algorithm's params() says (greedy-like Scripted with one)."""
    from helpers import Scripted

    class WithParams(Scripted):
        def params(self):
            return {"width": 3}

    sim = _hand_day(WithParams())
    while not sim.closed:
        sim.plan_slice()
    assert sim.result().params == {"width": 3}


def test_misuse_of_a_day_is_told_in_one_sentence():
    from hyperdvrp.core import DayClosedError, HyperdvrpError, Request

    with pytest.raises(TypeError, match="^algorithm must be an Algorithm, got object$"):
        DaySimulation((0.0, 0.0), 100.0, 100.0, object(), HAND)  # type: ignore[arg-type]
    sim = _hand_day(name="monday")
    sim.submit(Request(1, 3.0, 4.0, 1.0, 0.0))
    with pytest.raises(ValueError, match="^request 1 was already submitted$"):
        sim.submit(Request(1, 5.0, 5.0, 1.0, 0.0))
    sim.plan_slice()
    with pytest.raises(HyperdvrpError, match="^day 'monday' is not over: slice 1 of 4 is next$"):
        sim.result()
    while not sim.closed:
        sim.plan_slice()
    closed = "^day 'monday' is closed: its last slice has been planned$"
    with pytest.raises(DayClosedError, match=closed):
        sim.plan_slice()
    with pytest.raises(DayClosedError, match=closed):
        sim.submit(Request(2, 3.0, 4.0, 1.0, 0.0))


def test_an_instance_s_request_as_submitted():
    from helpers import day
    from hyperdvrp.core import Request

    inst = day([(1, 0), (3, 4)], available=[0.0, 12.5], demand=[2, 5], service=[1, 7])
    assert instance_request(inst, 2) == Request(id=2, x=3.0, y=4.0, demand=5.0, service=7.0, available=12.5)


def test_reveal_slices_and_submission_order_by_hand():
    """T = 100, 4 slices, cut-off 0.5 (T_co*T = 50); a_1..a_7 = 30, 20, 0, 60, 55, 0, 26.

    Reveal slices (ceil(4 a / 100), or 0 when a = 0 or a > 50; the depot 0): 0 | 2, 1, 0, 0, 0, 0, 2.
    Submission: the known ones in id order (3, 4, 5, 6, not by a), then by a within a slice: 7 (26)
    before 1 (30).
    """
    from helpers import day

    inst = day([(1, 0)] * 7, available=[30.0, 20.0, 0.0, 60.0, 55.0, 0.0, 26.0])
    assert reveal_slices(inst, 4, 0.5).tolist() == [0, 2, 1, 0, 0, 0, 0, 2]
    assert submission_order(inst, SimulationConfig(slices=4, cutoff=0.5)) == [[3, 4, 5, 6], [2], [7, 1], []]
