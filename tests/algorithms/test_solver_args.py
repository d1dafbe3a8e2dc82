"""hyperdvrp.solve refuses bad arguments with a sentence, and takes an Algorithm as well as a name."""

import numpy as np
import pytest

import hyperdvrp
from hyperdvrp.algorithms import Greedy
from hyperdvrp.core import HyperdvrpError


@pytest.mark.parametrize(
    "kwargs,error,match",
    [
        ({"algorithm": None}, TypeError, "algorithm must be a registered name .* got None"),
        ({"algorithm": 3}, TypeError, "got int"),
        ({"algorithm": "ant-colony"}, ValueError, "unknown algorithm 'ant-colony'"),
        ({"config": {}}, TypeError, "config must be a SimulationConfig"),
        ({"budget": True}, TypeError, "budget must be an integer, got bool"),
        ({"budget": -1}, ValueError, "budget must be at least 0"),
        ({"budget": 2.5}, ValueError, "budget must be an integer, got 2.5"),
        ({"slices": 10**8}, ValueError, "slices 100000000 is more than the 10000 supported"),
        ({"cutoff": "0.5"}, TypeError, "cutoff must be a number"),
        ({"seed": -1}, ValueError, "seed must be at least 0"),
        ({"seed": "1"}, TypeError, "seed must be an integer"),
        ({"params": [1]}, TypeError, "params must be a dict"),
        ({"progress": 5}, TypeError, "progress must be a callable"),
        ({"config": hyperdvrp.SimulationConfig(), "budget": 5}, ValueError, "either config or settings"),
        ({"bogus": 1}, TypeError, "unknown simulation settings: bogus"),
    ],
)
def test_bad_arguments_are_refused_with_a_sentence(kwargs, error, match):
    with pytest.raises(error, match=match):
        hyperdvrp.solve("c50", **kwargs)


def test_bad_instances():
    with pytest.raises(TypeError, match="instance must be an Instance"):
        hyperdvrp.solve(None)
    with pytest.raises(HyperdvrpError):
        hyperdvrp.solve("no-such-benchmark")


def test_an_integral_float_budget_is_accepted():
    assert hyperdvrp.solve("c50", budget=1e6).config.budget == 1_000_000


def test_an_algorithm_instance_or_class_is_accepted():
    by_name = hyperdvrp.solve("c50", "greedy")

    class MyGreedy(Greedy):
        name = "mine"

    for algorithm in (MyGreedy, MyGreedy(), Greedy()):
        result = hyperdvrp.solve("c50", algorithm)
        assert result.total_distance == pytest.approx(by_name.total_distance)
    with pytest.raises(ValueError, match="an Algorithm instance already has its parameters"):
        hyperdvrp.solve("c50", Greedy(), params={"x": 1})


def test_a_nan_instance_never_gives_a_nan_result():
    inst = hyperdvrp.load_instance("c50")
    coords = np.array(inst.coords)
    coords[3, 0] = np.nan
    with pytest.raises(ValueError, match="coords of node 3 is not a finite number"):
        hyperdvrp.Instance(inst.name, inst.capacity, inst.day_length, coords, inst.demand, inst.service,
                           inst.available)


def test_experiment_api_refuses_bad_values_with_a_sentence(tmp_path):
    from hyperdvrp.experiments import ExperimentError, ResultsStore, plan_grid, run_experiment

    with pytest.raises(TypeError, match="collections of names"):
        plan_grid(None, ["greedy"])
    with pytest.raises(TypeError, match="runs must be an integer"):
        plan_grid(["c50"], ["greedy"], runs="3")
    with pytest.raises(ExperimentError, match="more than the 100000 one experiment plans"):
        plan_grid(["c50"], ["greedy"], runs=300_000_000)
    with pytest.raises(ValueError, match="seed_start must be at least 0"):
        plan_grid(["c50"], ["greedy"], 1, seed_start=-1)
    with pytest.raises(TypeError, match="store must be a path"):
        run_experiment(plan_grid(["c50"], ["greedy"], 1), None)
    with pytest.raises(TypeError, match="sequence of RunSpec"):
        run_experiment(["c50"], tmp_path / "s.sqlite")
    with pytest.raises(TypeError, match="must be a str or a Path"):
        ResultsStore(3)
