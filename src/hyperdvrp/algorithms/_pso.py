"""Particle Swarm Optimization, vectorized over particles, continuous or discrete.

One implementation serves both algorithms: 2MPSO moves particles in R^d
(cluster centres, request ranks), MEMSO in Z_m^d (one vehicle per request).
The swarm follows Kennedy & Eberhart with inertia (Shi & Eberhart):

    v <- w*v + u1*c1*(x_best_i - x) + u2*c2*(x_best_N - x),   x <- x + v

where ``u1, u2 ~ U[0,1]^d`` and ``x_best_N`` is the best position seen by the
particle's neighbourhood.  The neighbourhood is random: each particle sees
each other with probability ``P`` (and always itself), drawn once per swarm.

The swarm is driven by ask/tell: :meth:`Swarm.ask` returns the next positions
of all particles, the caller evaluates them (typically one compiled call for
the whole swarm), :meth:`Swarm.tell` records the fitness.  Lower is better.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..core.constants import MIN_SPAN
from ._param_validation import Interval, check_ranges, param

__all__ = ["PSOParameters", "Swarm", "minimize"]


@dataclass(frozen=True)
class PSOParameters:
    """Coefficients of the velocity update; each field says what it is."""

    inertia: float = param(0.63, "w, the share of the previous velocity kept")
    c1: float = param(2.2, "attraction to the particle's own best position")
    c2: float = param(0.6, "attraction to the best position in its neighbourhood")
    neighbourhood: float = param(0.5, "P, the probability that a particle sees another one", Interval(0, 1))
    velocity_clamp: float | None = param(
        0.5,
        "largest speed per dimension, as a fraction of that dimension's range (upper - lower); "
        "None leaves velocities unbounded",
        Interval(0, None, "neither"),
    )

    def __post_init__(self) -> None:
        check_ranges(self)


class Swarm:
    """A swarm of particles with personal bests and a random neighbourhood.

    Parameters
    ----------
    positions
        ``(n_particles, d)`` initial positions; already evaluated.
    fitness
        ``(n_particles,)`` their fitness (lower is better).
    params
        Velocity-update coefficients.
    rng
        The only source of randomness.
    lower, upper
        Per-dimension range used by the velocity clamp (continuous swarms)
        and to draw the initial velocities.  Positions are not clipped.
    velocities
        Initial velocities; by default uniform in ``±clamp*(upper-lower)``
        (continuous) or zero (discrete).
    modulus
        ``None`` for a continuous swarm; an integer ``m`` (or an array of one
        per dimension) makes the swarm discrete: velocities are rounded to
        integers and positions move in ``Z_m`` (``x <- (x + v) mod m``).
    groups
        ``(n_particles,)`` labels: a particle's neighbourhood is cut to the
        particles of its own group, so several swarms step as one vectorized
        object yet share nothing (multi-swarm methods; default: one group).
    """

    def __init__(
        self,
        positions: np.ndarray,
        fitness: np.ndarray,
        params: PSOParameters,
        rng: np.random.Generator,
        lower: np.ndarray | float | None = None,
        upper: np.ndarray | float | None = None,
        velocities: np.ndarray | None = None,
        modulus: int | np.ndarray | None = None,
        groups: np.ndarray | None = None,
    ) -> None:
        x = np.array(positions, dtype=np.int64 if modulus is not None else np.float64)
        if x.ndim != 2:
            raise ValueError(f"positions must be 2-D (particles, dimensions), got shape {x.shape}")
        f = np.asarray(fitness, dtype=np.float64)
        if f.shape != (x.shape[0],):
            raise ValueError(f"fitness has shape {f.shape}, expected ({x.shape[0]},)")
        self.params = params
        self.rng = rng
        self.modulus = None if modulus is None else np.broadcast_to(np.asarray(modulus, dtype=np.int64), x.shape[1:])
        n, d = x.shape
        if self.modulus is not None:
            lo, hi = np.zeros(d), self.modulus.astype(np.float64)
        else:
            lo = np.broadcast_to(np.asarray(x.min(axis=0) if lower is None else lower, dtype=np.float64), (d,))
            hi = np.broadcast_to(np.asarray(x.max(axis=0) if upper is None else upper, dtype=np.float64), (d,))
        span = np.maximum(hi - lo, MIN_SPAN)
        self.vmax = None if params.velocity_clamp is None else params.velocity_clamp * span
        if velocities is not None:
            v = np.array(velocities, dtype=np.float64)
        elif self.modulus is not None or self.vmax is None:
            v = np.zeros((n, d))
        else:
            v = rng.uniform(-self.vmax, self.vmax, size=(n, d))
        self.x = x
        self.v = v
        self.best_x = x.copy()
        self.best_f = f.copy()
        self.evaluations = 0
        adj = rng.random((n, n)) < params.neighbourhood
        np.fill_diagonal(adj, True)
        if groups is not None:
            g = np.asarray(groups)
            if g.shape != (n,):
                raise ValueError(f"groups has shape {g.shape}, expected ({n},)")
            adj &= g[:, None] == g[None, :]
        self.neighbours = adj

    @property
    def size(self) -> int:
        return self.x.shape[0]

    def best(self) -> tuple[np.ndarray, float]:
        """The best position any particle has visited, and its fitness."""
        k = int(np.argmin(self.best_f))
        return self.best_x[k].copy(), float(self.best_f[k])

    def neighbourhood_best(self) -> np.ndarray:
        """For each particle, the best personal-best position among its neighbours."""
        masked = np.where(self.neighbours, self.best_f[None, :], np.inf)
        return self.best_x[np.argmin(masked, axis=1)]

    def ask(self) -> np.ndarray:
        """Move every particle one step and return the new positions to evaluate."""
        p = self.params
        n, d = self.x.shape
        u1 = self.rng.random((n, d))
        u2 = self.rng.random((n, d))
        x = self.x.astype(np.float64, copy=False)
        v = p.inertia * self.v + u1 * p.c1 * (self.best_x - x) + u2 * p.c2 * (self.neighbourhood_best() - x)
        if self.vmax is not None:
            np.clip(v, -self.vmax, self.vmax, out=v)
        if self.modulus is None:
            self.v = v
            self.x = x + v
        else:
            step = np.rint(v).astype(np.int64)
            self.v = step.astype(np.float64)
            self.x = np.mod(self.x + step, self.modulus)
        return self.x

    def tell(self, fitness: np.ndarray) -> None:
        """Record the fitness of the positions returned by the last :meth:`ask`."""
        f = np.asarray(fitness, dtype=np.float64)
        better = f < self.best_f
        self.best_f[better] = f[better]
        self.best_x[better] = self.x[better]
        self.evaluations += f.shape[0]

    def replace(self, k: int, position: np.ndarray, fitness: float) -> None:
        """Put a known solution into particle ``k`` (migration, knowledge transfer)."""
        self.x[k] = position
        self.best_x[k] = position
        self.best_f[k] = fitness
        self.v[k] = 0.0


def minimize(
    f: Callable[[np.ndarray], np.ndarray],
    lower: np.ndarray,
    upper: np.ndarray,
    budget: int,
    n_particles: int = 30,
    params: PSOParameters | None = None,
    seed: int | np.random.Generator | None = None,
) -> tuple[np.ndarray, float, int]:
    """Minimize a vectorized function ``f((n, d)) -> (n,)`` over a box with PSO.

    The swarm starts uniformly in ``[lower, upper]`` and spends at most
    ``budget`` evaluations.  Returns ``(best position, best value, evaluations)``.
    """
    rng = np.random.default_rng(seed)
    lower = np.asarray(lower, dtype=np.float64)
    upper = np.asarray(upper, dtype=np.float64)
    n_particles = max(1, min(n_particles, budget))
    x0 = rng.uniform(lower, upper, size=(n_particles, lower.shape[0]))
    swarm = Swarm(x0, f(x0), params or PSOParameters(), rng, lower, upper)
    used = n_particles
    while used + swarm.size <= budget:
        swarm.tell(f(swarm.ask()))
        used += swarm.size
    x, v = swarm.best()
    return x, v, used
