"""What the algorithm tests share: simulate directly, keeping the algorithm object."""

from hyperdvrp.algorithms import make_algorithm
from hyperdvrp.core import load_instance
from hyperdvrp.core import simulate
from hyperdvrp.algorithms import default_config


def simulate_algorithm(algorithm: str, name: str, budget: int, seed: int = 1, **params):
    """``(instance, config, algorithm, result)``, so a test can read the algorithm's counters afterwards."""
    inst = load_instance(name)
    cfg = default_config(algorithm, budget=budget)
    algo = make_algorithm(algorithm, **params)
    return inst, cfg, algo, simulate(inst, algo, cfg, seed=seed)
