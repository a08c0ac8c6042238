"""The fast-bead flux map, the random-phase reference of the correlations at impact
(``analysis.impacts``).

A bead arriving fast (speed w >> 1 in units of A omega) at a time independent
of the plate's phase meets the plate at a phase theta with a density proportional to the
approach speed w + U(theta), U = -sin theta; Eq. (2) with the flat-plate return then gives
the map v' = eps v + (1 + eps) U' with E[U' | v] = 1 / (2 v) (not 0): its rho_k, computed here
by Monte Carlo (``flux_map``), decays about twice as fast as eps^k near eps = 1 (its rho_1 in
the diffusion approximation of its stationary law: ``flux_map_rho1``).

The Monte Carlo runs compiled (``_flux_chains``), with numpy's generator: its draws, and so its
numbers, are those of the same computation vectorised in numpy, a step of all chains at a time
(tests), at a third of its cost.
"""

import math

import numpy as np

from .._jit import jit
from ..sim.impact_stats import N_LAGS

FLUX_MAP_CHAINS = 2000
FLUX_MAP_STEPS = 3000
FLUX_MAP_BURN = 500
FLUX_MAP_SEED = 20030915
"""The Monte Carlo of ``flux_map``: chains, steps kept per chain, steps discarded first, seed
(the map's rho_k to ~5e-4)."""

FLUX_MAP_RETRIES = 1000
"""Draws of the impact phase per step of a chain, at most, before ``flux_map`` gives up."""


def flux_map(eps, chains=FLUX_MAP_CHAINS, steps=FLUX_MAP_STEPS, burn=FLUX_MAP_BURN,
             seed=FLUX_MAP_SEED):
    """rho_k, k = 1..N_LAGS, of the fast-bead map v' = eps v + (1 + eps) U', U' = -sin theta'
    with theta' of density proportional to v + U(theta') (rejection sampling: a draw is
    accepted with probability (v + U) / (v + 1), the retries bounded), by Monte Carlo over
    independent chains started at the map's mean (rho_k to ~5e-4)."""
    rng = np.random.default_rng([seed, round(eps * 1e6)])
    v = np.full(chains, math.sqrt((1 + eps) / (2 * (1 - eps))))
    kept = np.empty((steps, chains))
    if not _flux_chains(rng, float(eps), v, burn, kept):
        raise RuntimeError(f"flux_map: eps={eps}: a bead too slow to meet the plate")
    x = kept - kept.mean()
    lags = np.arange(1, N_LAGS + 1)
    return np.array([(x[:-k] * x[k:]).mean() for k in lags]) / (x**2).mean()


@jit
def _flux_chains(rng, eps, v, burn, kept):
    """The chains of ``flux_map`` from the velocities ``v``, ``burn`` steps and then one row
    of ``kept`` per step; False if a chain's phase was still rejected after FLUX_MAP_RETRIES
    draws. Each step draws, round by round, the phases of the chains not yet accepted and
    then as many uniforms for their acceptance tests, in the chains' order: the draws, and
    so the numbers, of the same computation vectorised in numpy (tests)."""
    chains = v.shape[0]
    u = np.empty(chains)
    todo = np.empty(chains, dtype=np.int64)
    for t in range(kept.shape[0] + burn):
        for i in range(chains):
            todo[i] = i
        n = chains
        for _ in range(FLUX_MAP_RETRIES):
            th = rng.uniform(0.0, 2 * math.pi, n)
            draw = rng.uniform(0.0, 1.0, n)
            left = 0
            for j in range(n):
                i = todo[j]
                if draw[j] * (v[i] + 1.0) < v[i] - math.sin(th[j]):
                    u[i] = -math.sin(th[j])
                else:
                    todo[left] = i
                    left += 1
            n = left
            if n == 0:
                break
        if n:
            return False
        for i in range(chains):
            v[i] = eps * v[i] + (1 + eps) * u[i]
        if t >= burn:
            kept[t - burn, :] = v
    return True


def flux_map_rho1(eps):
    """rho_1 of the flux map in the diffusion approximation. Its stationary law over impacts
    is, in the diffusion limit (``renewal_limit``'s random-phase estimate), p(v) ~
    v^a exp(-c v^2) with
    a = 2 / (1 + eps), c = 2 (1 - eps) / (1 + eps)^2, whose moments are
    E[v^n] = Gamma((a + n + 1) / 2) / Gamma((a + 1) / 2) c^(-n / 2). With E[v' | v] =
    eps v + (1 + eps) / (2 v), Cov(v, v') = eps Var v + (1 + eps) (1 - E[v] E[1/v]) / 2, so
        rho_1 = eps + (1 + eps) (1 - E[v] E[1/v]) / (2 Var v),
    and (1 - rho_1) / (1 - eps) -> 2.33 as eps -> 1 (2 linearised about the mean)."""
    from scipy.special import gammaln

    a = 2.0 / (1.0 + eps)
    c = 2.0 * (1.0 - eps) / (1.0 + eps) ** 2

    def moment(n):
        return math.exp(gammaln((a + n + 1) / 2) - gammaln((a + 1) / 2)) * c ** (-n / 2)

    var = moment(2) - moment(1) ** 2
    return eps + (1.0 + eps) * (1.0 - moment(1) * moment(-1)) / (2.0 * var)
