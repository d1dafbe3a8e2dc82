"""The choice during the day: a single member is the arm alone; members hand over through the plan."""

from __future__ import annotations

import pytest

from helpers import twin
from hyperdvrp.algorithms import ALGORITHMS, Switching, default_config, make_algorithm
from hyperdvrp.algorithms._routing import extend_plan
from hyperdvrp.core import load_instance, simulate, validate

BUDGET = 6_000


class Fixed:
    """A policy by slice index: ``plan[s]`` plans slice ``s`` (the last entry the rest)."""

    def __init__(self, *plan: str) -> None:
        self.plan = plan

    def __call__(self, snapshot) -> str:
        return self.plan[min(snapshot.slice_index, len(self.plan) - 1)]

    def params(self) -> dict:
        return {"plan": list(self.plan)}


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_one_member_is_the_arm_alone(name):
    """The handover path never triggers in a day one algorithm plans: same result as without the switch."""
    inst = load_instance("c50")
    cfg = default_config("2mpso", budget=BUDGET)
    alone = simulate(inst, make_algorithm(name), cfg, seed=4)
    member = make_algorithm(name)
    switched = simulate(inst, Switching({name: member}, Fixed(name)), cfg, seed=4)
    assert switched.schedule == alone.schedule and switched.evaluations == alone.evaluations
    assert member.handovers == 0


@pytest.mark.parametrize("taker", sorted(ALGORITHMS))
def test_a_member_taking_over_starts_from_the_previous_plan(taker):
    """greedy plans the first 8 slices, ``taker`` the rest: one handover, its first plan from the simulator's."""
    inst = load_instance("tai75a")
    cfg = default_config("2mpso", budget=BUDGET)
    giver = "2mpso" if taker == "greedy" else "greedy"
    members = {giver: make_algorithm(giver), taker: make_algorithm(taker)}
    seen = []
    optimize = members[taker].optimize

    def watched(snapshot):
        seen.append((snapshot, extend_plan(snapshot, [list(r) for r in snapshot.previous], len(snapshot.vehicles))))
        return optimize(snapshot)

    members[taker].optimize = watched
    algo = Switching(members, Fixed(*[giver] * 8, taker))
    result = simulate(inst, algo, cfg, seed=2)
    assert algo.choices == [giver] * 8 + [taker] * (cfg.slices - 8)
    assert members[taker].handovers == 1 and members[giver].handovers == 0
    assert validate(inst, result.schedule, cfg) == []
    first, handed = seen[0]
    assert first.slice_index == 8 and sum(map(len, first.previous)) > 0
    if taker == "greedy":  # the greedy continuation of the previous plan is greedy's whole slice
        assert result.schedule != simulate(inst, make_algorithm(giver), cfg, seed=2).schedule
        assert handed == extend_plan(first, [list(r) for r in first.previous], len(first.vehicles))


def test_switching_back_and_forth_stays_valid_and_seeded():
    inst = load_instance("c100")
    cfg = default_config("2mpso", budget=BUDGET)

    def run():
        members = {n: make_algorithm(n) for n in ("2mpso", "memso", "hgs")}
        plan = [("2mpso", "memso", "hgs")[(s // 5) % 3] for s in range(cfg.slices)]
        algo = Switching(members, Fixed(*plan))
        return simulate(inst, algo, cfg, seed=3), members

    (a, members), (b, _) = run(), run()
    assert a.to_dict() | {"wall_time_s": 0} == b.to_dict() | {"wall_time_s": 0}
    assert validate(inst, a.schedule, cfg) == []
    # 8 spans of 5 slices: 2mpso takes over at 15 and 30, memso at 5, 20, 35, hgs at 10 and 25
    assert [m.handovers for m in members.values()] == [2, 3, 2]
    assert a.evaluations <= cfg.budget


def test_a_policy_naming_no_member_is_refused():
    inst = load_instance("c50")
    algo = Switching({"greedy": make_algorithm("greedy")}, Fixed("memso"))
    with pytest.raises(ValueError, match="not a member"):
        simulate(inst, algo, default_config("greedy"), seed=1)
    with pytest.raises(ValueError, match="at least one member"):
        Switching({}, Fixed("greedy"))


def test_the_choice_during_the_day_sees_no_later_request():
    """The contract's twin test on the in-day policy over real features: the same arms and plans up to t."""
    import numpy as np

    from hyperdvrp.selection import ForestSelector, SliceChoice
    from hyperdvrp.selection._inday import rest_of_day

    names = ["2mpso", "greedy"]
    candidates = ["n_known", "mu_x", "sd_x", "cutoff", "day_tight"]
    rng = np.random.default_rng(0)
    X = rng.uniform(0, 1, size=(40, len(candidates)))
    X[:, 0] *= 100
    Y = np.column_stack([np.ones(40), 1.0 + 0.02 * (X[:, 0] - 30)])  # greedy "better" when few requests are pending
    selector = ForestSelector(n_estimators=20).fit(X, Y, names, candidates)
    day = load_instance("c100")
    t = 0.25 * day.day_length
    cfg = default_config("2mpso", budget=BUDGET)

    def plans(inst):
        policy = SliceChoice(selector, names, candidates, every=2, n_refs=5)
        algo = Switching({n: make_algorithm(n) for n in names}, policy)
        out = []
        optimize = algo.optimize

        def watched(snapshot):
            plan = optimize(snapshot)
            if snapshot.time <= t:
                feats = rest_of_day(snapshot, n_refs=5)
                out.append((algo.choices[-1], [list(map(int, r)) for r in plan.routes], feats["n_known"]))
            return plan

        algo.optimize = watched
        simulate(inst, algo, cfg, seed=3)
        return out, algo.choices

    (a, choices), (b, _) = plans(day), plans(twin(day, t))
    assert len(a) >= 5 and a == b
    assert len(set(choices)) == 2  # the policy does switch on this day
