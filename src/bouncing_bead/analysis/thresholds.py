"""The experimental thresholds of Fig. 3 against the exact bounds of the periodic orbits.

Each threshold the paper reads off its ramp (``paper.THRESHOLDS``) is one bound of a period-k
orbit of the exact map (``sim.orbits``):
- lock_k2 (decreasing Gamma, the bead locks on k = 2 at ~1.5): k = 2 becomes stable, at its
  stability bound sqrt(Gamma_2^2 + [2 (1 + eps^2) / (1 + eps)^2]^2);
- lock_k1 (k = 2 held down to ~0.7): k = 2 ceases to exist, at Gamma_2 = 2 pi (1-eps)/(1+eps);
- stick (k = 1 held down to ~0.2): k = 1 ceases to exist, at Gamma_1 = pi (1-eps)/(1+eps);
- leave_k1 (increasing Gamma, the bead leaves k = 1 above 1.07): k = 1 loses its stability.
Each bound decreases monotonically with eps, so each threshold implies one eps
(``implied_eps``). ``best_eps`` is the eps at which the bounds reproduce the most thresholds
within ``tolerance`` (ties: the smallest root-mean-square miss over those reproduced).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .. import paper
from ..io import write_csv
from ..sim import orbits

BOUNDS = {
    "lock_k2": (2, "stability"),
    "lock_k1": (2, "existence"),
    "stick": (1, "existence"),
    "leave_k1": (1, "stability"),
}
"""Threshold name: (k, which bound of the period-k orbit)."""

EPS_GRID = np.round(np.arange(0.500, 0.9995, 0.001), 3)


def bound(name, eps):
    """The orbit bound that threshold ``name`` corresponds to, at restitution ``eps``."""
    k, kind = BOUNDS[name]
    return orbits.gamma_k(k, eps) if kind == "existence" else orbits.stability_bound(k, eps)


def implied_eps(name, gamma):
    """The eps at which the bound of threshold ``name`` equals ``gamma`` (NaN if none in
    (0, 1))."""
    f = lambda e: bound(name, e) - gamma  # noqa: E731
    lo, hi = 1e-9, 1.0 - 1e-12
    if f(lo) * f(hi) > 0:
        return math.nan
    from scipy import optimize  # here, not above: the Snakefile imports this module to plan

    return float(optimize.brentq(f, lo, hi, xtol=1e-12))


def best_eps(thresholds=paper.THRESHOLDS, tolerance=0.05):
    """(eps, number reproduced): the eps of EPS_GRID whose bounds come within ``tolerance``
    of the most thresholds (ties broken by the rms miss of those)."""
    best = None
    for eps in EPS_GRID:
        miss = np.array([bound(n, eps) - t.gamma for n, t in thresholds.items()])
        hit = np.abs(miss) <= tolerance
        rms = float(np.sqrt(np.mean(miss[hit] ** 2))) if hit.any() else math.inf
        key = (int(hit.sum()), -rms)
        if best is None or key > best[0]:
            best = (key, float(eps))
    return best[1], best[0][0]


def threshold_table(eps_config, tolerance=0.05, thresholds=paper.THRESHOLDS):
    """One row per threshold: the paper's Gamma and direction, the orbit bound it is, the eps
    it implies, the bound at the configured eps (the experiment's) and at ``best_eps``, and
    whether each is within ``tolerance``."""
    eps_best, n_best = best_eps(thresholds, tolerance)
    rows = []
    for name, t in thresholds.items():
        k, kind = BOUNDS[name]
        at_cfg, at_best = bound(name, eps_config), bound(name, eps_best)
        rows.append({"threshold": name, "paper_gamma": t.gamma, "direction": t.direction,
                     "k": k, "bound": kind, "implied_eps": implied_eps(name, t.gamma),
                     "eps_config": eps_config, "bound_at_eps_config": at_cfg,
                     "reproduced_at_eps_config": bool(abs(at_cfg - t.gamma) <= tolerance),
                     "eps_best": eps_best, "bound_at_eps_best": at_best,
                     "reproduced_at_eps_best": bool(abs(at_best - t.gamma) <= tolerance),
                     "n_reproduced_at_eps_best": n_best, "tolerance": tolerance,
                     "where": t.where})
    return pd.DataFrame(rows)


def write_table(eps_config, tolerance, output):
    """The orbit_thresholds rule: ``threshold_table`` written to the CSV ``output``."""
    table = threshold_table(float(eps_config), float(tolerance))
    write_csv(table, output)
    print(table.to_string())
