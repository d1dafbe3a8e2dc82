"""The repair's last resort: the plan the simulator admitted the new requests into."""

from __future__ import annotations

import pytest

from hyperdvrp.algorithms import default_config, make_algorithm
from hyperdvrp.algorithms._routing import admitted_plan, plan_feasible
from hyperdvrp.core import load_instance, simulate, validate
from hyperdvrp.experiments._corpus import load_day


@pytest.mark.parametrize("name, cutoff", [("c100", 0.5), ("day:variant:c150:seed=4:cutoff=0.9:capacity=1", 0.9)])
def test_the_admitted_plan_holds_every_pending_request_and_fits_at_every_slice(name, cutoff):
    """Admission placed each new request, in the order it came, where it fitted: that plan is feasible.

    The greedy continuation inserts farthest first, and with 2MPSO's samples on the cut-off-0.9 day it
    left a new request no room (a PlanError at slice 21 at 10^6); this plan is the repair's last resort.
    """
    inst = load_instance(name) if name == "c100" else load_day(name)
    cfg = default_config("greedy", cutoff=cutoff)
    algo = make_algorithm("greedy")
    optimize = algo.optimize
    checked = 0

    def watched(snapshot):
        nonlocal checked
        plan = admitted_plan(snapshot)
        assert sorted(r for route in plan for r in route) == sorted(snapshot.pending.tolist())
        assert plan_feasible(snapshot, plan)
        checked += snapshot.new.size > 0
        return optimize(snapshot)

    algo.optimize = watched
    result = simulate(inst, algo, cfg, seed=1)
    assert validate(inst, result.schedule, cfg) == []
    assert checked > 10
