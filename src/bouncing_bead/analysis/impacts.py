"""The distributions and correlations at impact, per point of the sweeps, from the kernel's
impact statistics of each run (``sim.impact_stats``), and the two references they are set
against: the nu_c -> infinity limit (``renewal_limit.impact_law``) and the fast-bead,
random-phase map of the velocity after impact (``analysis.flux_map``).

A point is (sweep, eps, nu_c, Gamma); its runs are independent (seeds from the point), so
each statistic is the mean of the runs' values and its standard error their standard
deviation over sqrt(runs) (a run whose statistic is undefined, e.g. the correlation of a
periodic orbit without spread, is left out of that statistic: ``n_<stat>`` counts the runs in
it). The histograms are summed over the runs.

The decay of the velocity correlation. The point's rho_k (clean pairs: no renewal, no stick
between; the mean over its runs, with the standard error of that mean) is fitted by
log rho_k = c - lambda k over k = 1..K, K the last lag before the first rho_k <= ``DECAY_FLOOR``
(at least ``MIN_DECAY_LAGS``), each lag weighted by its error (se_k / rho_k on the log scale):
``decay_rate`` lambda and its jackknife standard error over the runs, ``decay_chi2`` /
``decay_dof`` of the line and its p-value ``decay_p`` (whether the decay is exponential
within the errors; the lags' errors are correlated, which makes the test conservative), and
``decay_curvature``, the largest
|log rho_k - fit|. ``decay_ratio`` = decay_rate / (-ln eps), the rate that
v' = eps v + (1 + eps) U' with U' independent of v gives (rho_k = eps^k).

"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
from scipy.stats import chi2

from .flux_map import flux_map, flux_map_rho1

KEYS = ["sweep", "eps", "nu_c", "gamma"]
SCALARS = ("resultant", "mean_cos", "mean_sin", "mean_velocity", "sd_velocity", "mean_speed",
           "rms_speed", "velocity_corr1")
"""The runs' scalar statistics averaged per point (columns impact_<name> of the runs)."""
DECAY_FLOOR = 0.05
"""rho_k at or below this end the lags of the decay fit (their relative noise grows as 1/rho)."""
MIN_DECAY_LAGS = 3


def decay_fit(rho, floor=DECAY_FLOOR):
    """(lambda, curvature, lags) of log rho_k = c - lambda k over the leading lags with
    rho_k > floor (see the module docstring); NaN and 0 lags with fewer than
    MIN_DECAY_LAGS."""
    rho = np.asarray(rho, dtype=float)
    ok = np.isfinite(rho) & (rho > floor)
    lags = int(np.argmin(ok)) if not ok.all() else len(rho)
    if lags < MIN_DECAY_LAGS:
        return math.nan, math.nan, 0
    k = np.arange(1, lags + 1)
    y = np.log(rho[:lags])
    slope, icpt = np.polyfit(k, y, 1)
    return -float(slope), float(np.max(np.abs(y - (icpt + slope * k)))), lags


def weighted_decay_fit(rho, se, floor=DECAY_FLOOR):
    """(lambda, its standard error, curvature, chi2, dof, lags) of log rho_k = c - lambda k over
    the leading lags with rho_k > floor and a finite error, weighted by se_k / rho_k (see the
    module docstring); NaNs and 0 lags with fewer than MIN_DECAY_LAGS."""
    rho = np.asarray(rho, dtype=float)
    se = np.asarray(se, dtype=float)
    ok = np.isfinite(rho) & (rho > floor) & np.isfinite(se) & (se > 0)
    lags = int(np.argmin(ok)) if not ok.all() else len(rho)
    if lags < MIN_DECAY_LAGS:
        return math.nan, math.nan, math.nan, math.nan, 0, 0
    k = np.arange(1, lags + 1, dtype=float)
    y = np.log(rho[:lags])
    w = (rho[:lags] / se[:lags]) ** 2  # 1 / sigma^2 of log rho_k
    design = np.stack([np.ones(lags), k], axis=1)
    cov = np.linalg.inv(design.T @ (design * w[:, None]))
    icpt, slope = cov @ (design.T @ (w * y))
    resid = y - (icpt + slope * k)
    return (-float(slope), float(math.sqrt(cov[1, 1])), float(np.max(np.abs(resid))),
            float(np.sum(w * resid**2)), lags - 2, lags)


def _jackknife_rate(clean, se, lags):
    """The jackknife standard error over the runs of the weighted decay rate (the runs' rho_k
    of different lags are correlated, so the fit's own error is too small): each run left out
    in turn, the same lags and weights."""
    runs = len(clean)
    if lags < MIN_DECAY_LAGS or runs < 3:
        return math.nan
    rates = []
    for i in range(runs):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            rho = np.nanmean(np.delete(clean, i, axis=0)[:, :lags], axis=0)
        rate = weighted_decay_fit(rho, se[:lags], floor=0.0)[0]
        if not np.isfinite(rate):
            return math.nan
        rates.append(rate)
    rates = np.asarray(rates)
    return float(math.sqrt((runs - 1) / runs * np.sum((rates - rates.mean()) ** 2)))


def _mean_se(values):
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    n = len(v)
    mean = float(v.mean()) if n else math.nan
    se = float(v.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    return mean, se, n


def _stack(col):
    """A column of per-run arrays (lists from parquet) as a 2-d array."""
    return np.stack([np.asarray(x, dtype=float) for x in col]) if len(col) else np.empty((0, 0))


def point_table(runs):
    """One row per (sweep, eps, nu_c, Gamma) of the runs (a table of ``simulate_columns``
    with the impact columns): the scalar statistics with their standard errors, the lag-1
    correlations of v^+, the decay fit, the share of clean lag-1 pairs, the mean rho_k over
    the runs (lists) and the summed histograms (lists). Runs without impacts are left out."""
    need = [f"impact_{s}" for s in SCALARS] + ["impact_n", "impact_rho_clean"]
    missing = [c for c in need if c not in runs.columns]
    if missing:
        raise ValueError(f"impact statistics: the runs table has no columns {missing}; "
                         "its runs were made with simulation.impact_statistics = 0")
    runs = runs[runs["impact_n"] > 0]
    rows = []
    for key, g in runs.groupby(KEYS, sort=True):
        row = dict(zip(KEYS, key, strict=True))
        row["n_runs"] = len(g)
        row["n_impacts"] = int(g["impact_n"].sum())
        for s in SCALARS:
            row[s], row[f"{s}_se"], row[f"n_{s}"] = _mean_se(g[f"impact_{s}"])
        clean = _stack(g["impact_rho_clean"])
        every = _stack(g["impact_rho_all"])
        pairs = _stack(g["impact_pairs_clean"])
        row["rho1_clean"], row["rho1_clean_se"], _ = _mean_se(clean[:, 0])
        row["rho1_all"], row["rho1_all_se"], _ = _mean_se(every[:, 0])
        row["clean_fraction"] = float(pairs[:, 0].sum() / max((g["impact_n"] - 1).sum(), 1))
        with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)  # a lag no run has: NaN, said so
            n_k = np.isfinite(clean).sum(axis=0)
            rho = np.nanmean(clean, axis=0)
            rho_se = np.where(n_k > 1, np.nanstd(clean, axis=0, ddof=1) / np.sqrt(n_k), np.nan)
            row["rho_clean"] = list(rho)
            row["rho_clean_se"] = list(rho_se)
            row["rho_all"] = list(np.nanmean(every, axis=0))
        (row["decay_rate"], _, row["decay_curvature"], row["decay_chi2"], row["decay_dof"],
         row["decay_lags"]) = weighted_decay_fit(rho, rho_se)
        row["decay_rate_se"] = _jackknife_rate(clean, rho_se, row["decay_lags"])
        row["decay_p"] = (float(chi2.sf(row["decay_chi2"], row["decay_dof"]))
                          if row["decay_dof"] > 0 else math.nan)
        row["decay_ratio"] = (row["decay_rate"] / -math.log(row["eps"])
                              if 0.0 < row["eps"] < 1.0 else math.nan)
        for h in ("phase_hist", "velocity_hist", "speed_hist"):
            row[h] = list(_stack(g[f"impact_{h}"]).sum(axis=0).astype(np.int64))
        rows.append(row)
    return pd.DataFrame(rows)


def with_references(points, limit):
    """``points`` with the nu_c -> infinity limit's statistics at the same (eps, Gamma)
    (columns limit_<stat>, NaN where the limit was not computed) and the flux map's at each
    eps: its rho_1 in closed form (flux_map_rho1), the decay rate of its Monte Carlo rho_k
    (flux_map_decay_rate) and those rho_k (rho_flux_map, lists)."""
    out = points.copy()
    lim = limit[["eps", "gamma", *[s for s in SCALARS if s in limit.columns]]].rename(
        columns={s: f"limit_{s}" for s in SCALARS})
    out = out.merge(lim, on=["eps", "gamma"], how="left")
    maps = {e: flux_map(e) for e in sorted(out["eps"].unique())}
    out["flux_map_rho1"] = out["eps"].map({e: flux_map_rho1(e) for e in maps})
    out["flux_map_decay_rate"] = out["eps"].map({e: decay_fit(m)[0] for e, m in maps.items()})
    out["rho_flux_map"] = out["eps"].map({e: list(m) for e, m in maps.items()})
    return out


LIST_COLUMNS = ("rho_clean", "rho_clean_se", "rho_all", "rho_flux_map", "phase_hist",
                "velocity_hist", "speed_hist")


def write_tables(runs_path, limit_path, csv_path, parquet_path, provenance=None):
    """The impact_statistics rule: the point table with its references, as a CSV of the
    scalar columns and a parquet of every column (the lists: rho_k, the histograms)."""
    from ..io import read_metadata, write_csv, write_parquet

    runs = pd.read_parquet(runs_path)
    limit = pd.read_parquet(limit_path)
    table = with_references(point_table(runs), limit)
    meta = dict(provenance or read_metadata(runs_path))
    write_parquet(table, parquet_path, meta)
    scalars = table[[c for c in table.columns if c not in LIST_COLUMNS]]
    write_csv(scalars, csv_path)
    print(scalars.to_string(max_rows=40))
    return table


# --------------------------------------------------------------------------------------------
# The paper's claims about impacts
# --------------------------------------------------------------------------------------------
MAJORITY = 0.5
"""C1 and C2 agree when their test holds at more than this share of the points (C1: R off a
uniform phase at every point, and the phase memory nonzero at this share)."""


def _z(confidence):
    from scipy.stats import norm

    return float(norm.ppf(0.5 + confidence / 2.0))


def _free_points(points, gamma_range):
    """The nu_c = 0 points of the free sweep in the fit range."""
    lo, hi = gamma_range
    p = points[(points["sweep"] == "free") & (points["nu_c"] == 0)]
    return p[(p["gamma"] >= lo - 1e-9) & (p["gamma"] <= hi + 1e-9)]


def _first_from(nus, ok):
    """The smallest of the ascending ``nus`` from which ``ok`` holds at every larger one (NaN:
    not at the largest)."""
    if not len(ok) or not ok[-1]:
        return math.nan
    i = len(ok) - 1
    while i > 0 and ok[i - 1]:
        i -= 1
    return float(nus[i])


def memory_table(points, nu_c_star, gamma, level, confidence):
    """Per eps, at the simulated Gamma nearest ``gamma``: the phase memory c1 = corr(U_n, U_n+1)
    against nu_c (nu_c = 0 from the free sweep, nu_c > 0 from the collisions and limit sweeps),
    its nu_c -> oo value, and the nu_c from which |c1 - c1_oo| stays below ``level`` (the
    memory beyond the limit's gone): ``nu_gone`` on the grid, with the interval
    [nu_gone_low, nu_gone_high] where c1 -/+ z se does (z of ``confidence``; NaN: not
    within the grid), beside nu_c* of Fig. 5. Returns (rows per eps, the curves)."""
    z = _z(confidence)
    rows, curves = [], []
    sel = points[((points["sweep"] == "free") & (points["nu_c"] == 0))
                 | ((points["sweep"].isin(["collisions", "limit"])) & (points["nu_c"] > 0))]
    star = dict(zip(nu_c_star["eps"], nu_c_star["nu_c_star"], strict=True))
    for eps, g in sel.groupby("eps"):
        # the Gamma nearest the one asked for, among those simulated at nu_c > 0
        grid = np.unique(g.loc[g["nu_c"] > 0, "gamma"]) if (g["nu_c"] > 0).any() else []
        if not len(grid):
            continue
        gam = float(grid[np.argmin(np.abs(grid - gamma))])
        c = g[np.isclose(g["gamma"], gam)].sort_values("nu_c")
        lim = float(c["limit_velocity_corr1"].dropna().iloc[0]) if c[
            "limit_velocity_corr1"].notna().any() else math.nan
        excess = np.abs(c["velocity_corr1"].to_numpy() - lim)
        se = c["velocity_corr1_se"].to_numpy()
        nus = c["nu_c"].to_numpy()

        rows.append({"eps": eps, "gamma": gam, "limit_velocity_corr1": lim,
                     "velocity_corr1_at_max": float(c["velocity_corr1"].iloc[-1]),
                     "velocity_corr1_at_max_se": float(se[-1]), "nu_c_max": float(nus[-1]),
                     "nu_gone": _first_from(nus, excess < level),
                     "nu_gone_low": _first_from(nus, excess - z * se < level),
                     "nu_gone_high": _first_from(nus, excess + z * se < level),
                     "nu_c_star": star.get(eps, math.nan)})
        curves.append(c.assign(gamma_shown=gam))
    return pd.DataFrame(rows), (pd.concat(curves) if curves else pd.DataFrame())


def claims_rows(points, nu_c_star, gamma_range, impacts_config, confidence):
    """The rows C1, C2, C3 of the claims table (claim, test, value, verdict: agrees,
    disagrees, undetermined)."""
    z = _z(confidence)
    rows = []
    free = _free_points(points, gamma_range)
    # C1: impacts are not random at nu_c = 0
    if len(free):
        # a uniform phase's mean resultant over a run of n impacts is sqrt(pi / (4 n)) (Rayleigh);
        # the point's R is the mean of its runs' R, so its null is that of one run
        r_null = np.sqrt(np.pi / (4.0 * free["n_impacts"] / free["n_runs"]))
        r_off = (free["resultant"] - z * free["resultant_se"] > r_null).to_numpy()
        c_off = (np.abs(free["velocity_corr1"]) > z * free["velocity_corr1_se"]).to_numpy()
        n = len(free)
        verdict = ("agrees" if r_off.all() and c_off.mean() >= MAJORITY
                   else "disagrees" if r_off.mean() < MAJORITY else "undetermined")
        value = (f"R = |<e^(i theta)>| from {free['resultant'].min():.2f} to "
                 f"{free['resultant'].max():.2f} (median {free['resultant'].median():.2f}), "
                 f"above a uniform phase's beyond the {100 * confidence:.0f} % interval at "
                 f"{int(r_off.sum())} of {n} points; corr(U_n, U_n+1) from "
                 f"{free['velocity_corr1'].min():.2f} to {free['velocity_corr1'].max():.2f}, "
                 f"nonzero at {int(c_off.sum())} of {n}")
    else:
        verdict, value = "undetermined", "no nu_c = 0 point in the fit range"
    rows.append({"claim": "C1: the bead does not impinge randomly when it collides more than "
                          "once between bead-bead collisions (introduction)",
                 "test": "nu_c = 0, free sweep, Gamma in the fit range: the mean resultant R of "
                         "the impact phases and the correlation of the plate velocity at "
                         "successive impacts differ from 0 beyond their interval",
                 "value": value, "verdict": verdict})
    # C2: exponential velocity correlation at nu_c = 0
    alpha = 1.0 - confidence
    fitted = free[free["decay_p"].notna()]
    if len(fitted):
        expo = (fitted["decay_p"] >= alpha).to_numpy()
        ratio = fitted["decay_ratio"]
        verdict = "agrees" if expo.mean() >= MAJORITY else "disagrees"
        flux = points.groupby("eps")["flux_map_decay_rate"].first()
        flux_ratio = flux / -np.log(flux.index.to_numpy())
        value = (f"log rho_k a line within its errors (chi^2 p >= {alpha:g}) at "
                 f"{int(expo.sum())} of {len(fitted)} points (largest deviation, median "
                 f"{fitted['decay_curvature'].median():.2f}); rate / (-ln eps) from "
                 f"{ratio.min():.2f} to {ratio.max():.2f} (median {ratio.median():.2f}), the "
                 f"fast-bead flux map's {flux_ratio.min():.2f}-{flux_ratio.max():.2f}")
    else:
        verdict, value = "undetermined", "no nu_c = 0 point with a fitted decay"
    rows.append({"claim": "C2: the velocity is exponentially correlated between two successive "
                          "collisions (introduction, 'one can easily show')",
                 "test": "nu_c = 0, free sweep: log rho_k of v after impact (clean pairs) "
                         "linear in k within its errors, and its rate against -ln eps (the "
                         "AR(1) with U independent of v)",
                 "value": value, "verdict": verdict})
    # C3: no phase memory for nu_c >> nu_c*
    memory, _ = memory_table(points, nu_c_star, impacts_config["gamma"],
                             impacts_config["memory_level"], confidence)
    if len(memory):
        se = memory["velocity_corr1_at_max_se"].to_numpy()
        nonzero = np.abs(memory["velocity_corr1_at_max"].to_numpy()) > z * se
        verdict = ("undetermined" if not np.isfinite(se).all()  # a single run: no error
                   else "disagrees" if nonzero.all() else "agrees" if not nonzero.any()
                   else "undetermined")
        parts = [f"eps {r.eps:g}: c1 = {r.velocity_corr1_at_max:.3f} +- "
                 f"{r.velocity_corr1_at_max_se:.3f} at nu_c = {r.nu_c_max:g} (limit "
                 f"{r.limit_velocity_corr1:.3f}), within {impacts_config['memory_level']:g} of "
                 f"the limit from nu_c = {r.nu_gone:g} [{r.nu_gone_low:g}, {r.nu_gone_high:g}] "
                 f"vs nu_c* = {r.nu_c_star:.2g}" for r in memory.itertuples()]
        value = f"Gamma = {memory['gamma'].iloc[0]:g}; " + "; ".join(parts)
    else:
        verdict, value = "undetermined", "no nu_c > 0 points"
    rows.append({"claim": "C3: for nu_c >> nu_c* the plate phase is not correlated between two "
                          "successive bead-plate collisions (discussion of Fig. 5)",
                 "test": "the claim as stated: corr(U_n, U_n+1) at the largest nu_c differs "
                         "from 0 beyond its interval (disagrees) or not (agrees); and the "
                         "nu_c from which it stays within impacts.memory_level of its "
                         "nu_c -> oo value, beside nu_c*",
                 "value": value, "verdict": verdict})
    return pd.DataFrame(rows)
