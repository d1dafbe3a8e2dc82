"""One distance matrix at a time: the known day's, of the revealed requests only, the same bits as the instance's."""

from __future__ import annotations

import tracemalloc

import numpy as np

from hyperdvrp.algorithms import Greedy, default_config
from hyperdvrp.core import (
    DaySimulation,
    generate_day,
    instance_request,
    leg_lengths,
    load_instance,
    simulate,
    submission_order,
    validate,
)


def test_the_known_days_matrix_holds_the_revealed_requests_only_with_the_instances_bits():
    inst = load_instance("tai75a")
    full = inst.distance_matrix()
    cfg = default_config("greedy")
    sim = DaySimulation(tuple(inst.coords[0]), inst.capacity, inst.day_length, Greedy(), cfg, 1, inst.name)
    seen = 0
    for ids in submission_order(inst, cfg):
        for r in ids:
            sim.submit(instance_request(inst, r))
        sim.plan_slice()
        day = sim._day
        assert day is not None
        k = day.n_requests
        D = day.distances
        assert D.shape == (k + 1, k + 1) and not isinstance(D.base, np.ndarray)  # no view of a larger array
        nodes = [sim.request_id(j) for j in range(k + 1)]
        assert np.array_equal(D, full[np.ix_(nodes, nodes)])
        seen = max(seen, k)
    assert seen == inst.n_requests


def test_the_instance_keeps_no_matrix_and_the_schedule_its_legs():
    inst = load_instance("c100")
    result = simulate(inst, Greedy(), default_config("greedy"), seed=1)
    assert validate(inst, result.schedule, result.config) == []
    assert not [k for k, v in vars(inst).items() if isinstance(v, np.ndarray) and v.ndim == 2 and v.shape[1] > 2]
    full = inst.distance_matrix()
    for route in result.schedule.routes:
        nodes = np.array([0, *(s.request for s in route.stops), 0])
        assert route.distance == float(sum(leg_lengths(inst.coords, nodes[:-1], nodes[1:])))
        assert route.distance == float(sum(full[a, b] for a, b in zip(nodes[:-1], nodes[1:])))


def test_a_day_holds_one_matrix_at_a_time():
    """Traced peak of a 1,500-request day: one (N+1)^2 float64 matrix and little else (two would be 2x)."""
    day = generate_day(1_500, seed=1)
    matrix = (day.n_requests + 1) ** 2 * 8
    tracemalloc.start()
    try:
        simulate(day, Greedy(), default_config("greedy"), seed=1)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert matrix < peak < 1.4 * matrix
