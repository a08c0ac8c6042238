"""The attractor atlas and the bifurcation diagram's closed forms.

``attractor_shares``: the share of each attractor category over the runs of one sweep at each
(eps, Gamma), from the labels of ``sim.attractors`` (the ``attractor`` and ``period`` columns
of simulations.parquet). ``orbit_bounds``: the existence bound Gamma_k and the upper stability
bound of the period-k orbits (``sim.orbits``), the curves overlaid on the atlas.
``orbit_phases``: the impact phases of the period-k orbits against Gamma, both branches, the
curves overlaid on the bifurcation diagram. All closed forms are the paper's model's (the
sinusoid, a constant eps).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..sim.orbits import gamma_k, orbit_state, stability_bound

CATEGORIES = ("stuck", "periodic k=1", "periodic k=2", "periodic k>=3", "sticking_cycle",
              "chaotic", "no_collision")
"""The atlas's categories, in drawing order: the attractor labels, the periodic orbits split
by their period (plate periods; 1, 2, and higher)."""


def category(attractor, period):
    """The atlas category of a run that ended on ``attractor`` with ``period`` plate periods."""
    if attractor == "periodic":
        period = int(period)
        if period == 1:
            return "periodic k=1"
        if period == 2:
            return "periodic k=2"
        return "periodic k>=3"
    if attractor not in CATEGORIES:
        raise ValueError(f"unknown attractor label {attractor!r}; known: stuck, periodic, "
                         "sticking_cycle, chaotic, no_collision")
    return attractor


def attractor_shares(runs, sweep="free"):
    """Long table (eps, gamma, category, count, n_runs, share) of the runs of ``sweep`` (all
    runs if the table has no ``sweep`` column): at each (eps, Gamma), the share of its runs in
    each category of CATEGORIES (every category present, shares summing to 1)."""
    if "sweep" in runs.columns:
        runs = runs[runs["sweep"] == sweep]
    if not len(runs):
        raise ValueError(f"attractor_shares: no runs of sweep {sweep!r}")
    missing = [c for c in ("eps", "gamma", "attractor", "period") if c not in runs.columns]
    if missing:
        raise ValueError(f"attractor_shares: the runs have no columns {missing}")
    cat = [category(a, p) for a, p in zip(runs["attractor"], runs["period"], strict=True)]
    df = pd.DataFrame({"eps": runs["eps"].to_numpy(float).round(9),
                       "gamma": runs["gamma"].to_numpy(float).round(9),
                       "category": pd.Categorical(cat, categories=list(CATEGORIES))})
    counts = (df.groupby(["eps", "gamma", "category"], observed=False).size()
              .rename("count").reset_index())
    n = counts.groupby(["eps", "gamma"])["count"].transform("sum")
    counts["n_runs"] = n
    counts = counts[counts["n_runs"] > 0].copy()
    counts["share"] = counts["count"] / counts["n_runs"]
    counts["category"] = counts["category"].astype(str)
    return counts.reset_index(drop=True)


def share_grid(shares, name):
    """(eps values, gamma values, matrix [eps, gamma]) of the share of category ``name``
    (NaN where the grid has no run)."""
    eps = np.sort(shares["eps"].unique())
    gamma = np.sort(shares["gamma"].unique())
    s = shares[shares["category"] == name]
    m = np.full((len(eps), len(gamma)), np.nan)
    ie = np.searchsorted(eps, s["eps"].to_numpy())
    ig = np.searchsorted(gamma, s["gamma"].to_numpy())
    m[ie, ig] = s["share"].to_numpy()
    return eps, gamma, m


def orbit_bounds(eps, k_max=3):
    """Table (k, eps, gamma_k, stability_bound) of the period-k orbits, k = 1 .. k_max, at each
    eps: they exist for Gamma >= gamma_k and are stable below stability_bound (sim.orbits)."""
    rows = [(k, float(e), gamma_k(k, float(e)), stability_bound(k, float(e)))
            for k in range(1, k_max + 1) for e in np.atleast_1d(eps)]
    return pd.DataFrame(rows, columns=["k", "eps", "gamma_k", "stability_bound"])


def orbit_phases(k, eps, gamma):
    """Impact phases (mod 2 pi) of the two period-k orbits at each Gamma of ``gamma``:
    (stable-branch phase, other-branch phase, stable mask). The stable branch has
    cos(theta*) > 0, sin(theta*) = -Gamma_k / Gamma (``orbits.orbit_state``), and is stable for
    Gamma below ``stability_bound``; the other branch, cos(theta*) < 0, is always unstable.
    NaN below Gamma_k, where no period-k orbit exists."""
    gamma = np.asarray(gamma, dtype=float)
    gk = gamma_k(k, eps)
    stable_phase = np.array([orbit_state(k, eps, float(g))[0] if g >= gk else math.nan
                             for g in gamma])
    # the other branch has the same sine and the opposite cosine: the phase pi - theta*
    other_phase = np.mod(math.pi - stable_phase, 2.0 * math.pi)
    stable = (gamma >= gk) & (gamma < stability_bound(k, eps))
    return stable_phase, other_phase, stable
