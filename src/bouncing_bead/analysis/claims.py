"""Tests of the paper's statements about the renewal model (bead-bead collisions, nu_c > 0).

- "the parameter b remains unchanged within the scatter of the numerical data": Eq. (3) is
  fitted with a, b and Gamma_s free at each nu_c of the sweeps (``b_nu_c_table``), with
  bootstrap intervals over the independent replicates; ``b_verdict`` tests b(nu_c) = const
  (chi^2 of the values about their weighted mean, with the bootstrap errors).
- "a single a* = 1.7 +- 0.1 describes nu_c >> nu_c*" and "the random phase approximation is
  fulfilled": the simulations at large nu_c are compared point by point with the nu_c -> oo
  limit computed by ``renewal_limit`` (``limit_comparison``; where they stop moving:
  ``plateau_table``), and Eq. (3) is fitted to that limit (``limit_constants``).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy import optimize, stats

from .. import paper
from ..io import write_csv
from . import fit
from .renewal_limit import random_phase

CLAIM_SWEEPS = ("collisions", "limit")
"""The sweeps whose nu_c values enter b(nu_c), in this order of preference."""

B_COLUMNS = ["nu_c", "sweep", "n_points", "b", "b_ci_low", "b_ci_high", "b_se", "a", "a_ci_low",
             "a_ci_high", "a_se", "gamma_s", "gamma_s_ci_low", "gamma_s_ci_high", "a_b0",
             "a_b0_ci_low", "a_b0_ci_high", "gamma_s_b0", "z_b_vs_nu_c0", "max_rel_residual",
             "z_a_vs_limit", "z_b_vs_limit"]


def _ensembles(runs, choices, sweeps=CLAIM_SWEEPS):
    """{nu_c: (sweep, Ensemble)}: each nu_c from the first sweep of ``sweeps`` that has it."""
    out = {}
    for sweep in sweeps:
        sel = runs[(runs["sweep"] == sweep) & ~runs["eps"].isin(list(choices.exclude_eps))]
        for nu_c, group in sel.groupby("nu_c"):
            if float(nu_c) not in out:
                out[float(nu_c)] = (sweep, fit.Ensemble.from_runs(
                    group, choices.exclude_attractors, choices.short_cycle_events))
    if not out:
        raise ValueError(f"the runs table has no rows of the sweeps {list(sweeps)}")
    return dict(sorted(out.items()))


def fit_eq3_b_fixed(eps, gamma, height, gamma_range, b, weights="relative", point_weight=None):
    """Eq. (3) with b held fixed: returns (a, gamma_s). ``weights`` and ``point_weight`` as
    in ``fit.fit_eq3``."""
    e, g, h, root_w = fit.eq3_points(eps, gamma, height, gamma_range, point_weight)
    if len(h) < 3:
        raise ValueError(f"Eq. (3) with fixed b needs >= 3 points in {gamma_range}")
    # linear start: h D = a Gamma - a Gamma_s
    slope, icpt = np.polyfit(g, h * fit.denominator(e, b), 1)

    def resid(p):
        m = fit.eq3_height(g, e, p[0], b, p[1])
        r = (m - h) / h if weights == "relative" else m - h
        return r if root_w is None else r * root_w

    sol = optimize.least_squares(resid, [slope, -icpt / slope], method="lm")
    return float(sol.x[0]), float(sol.x[1])


def _eq3_or_nan(eps, gamma, height, choices, point_weight=None):
    """fit.fit_eq3, or NaNs where the points cannot determine it (fewer than 2 eps, ...)."""
    try:
        return fit.fit_eq3(eps, gamma, height, choices.gamma_range, choices.weights,
                           point_weight)
    except ValueError as err:
        print(f"Eq. (3) not fitted: {err}")
        return (math.nan,) * 3


def _b_fixed_or_nan(eps, gamma, height, b0, choices, point_weight=None):
    try:
        return fit_eq3_b_fixed(eps, gamma, height, choices.gamma_range, b0, choices.weights,
                               point_weight)
    except ValueError:
        return math.nan, math.nan


def _fits(ens, choices, b0, index=None):
    h = ens.statistic(choices.ensemble, index)
    w = ens.weights(choices, index)
    a, b, gs = _eq3_or_nan(ens.eps, ens.gamma, h, choices, w)
    a_b0, gs_b0 = (_b_fixed_or_nan(ens.eps, ens.gamma, h, b0, choices, w)
                   if b0 is not None and math.isfinite(b0) else (math.nan,) * 2)
    return {"a": a, "b": b, "gamma_s": gs, "a_b0": a_b0, "gamma_s_b0": gs_b0}, h


def _boot_seed(seed, nu_c):
    return np.random.SeedSequence([int(seed), 11, int(round(nu_c * 1e6))])


def b_nu_c_table(runs, choices, n_boot, seed, confidence=0.95, b0=None, sweeps=CLAIM_SWEEPS):
    """One row per nu_c: Eq. (3) with a, b, Gamma_s free across the eps values, with bootstrap
    intervals (``confidence``) over the replicates of each point; a_b0, gamma_s_b0: the fit
    with b held at b0 (the fit rule's b, as Eq. (8) holds it; None: this table's b at
    nu_c = 0); z_b_vs_nu_c0: b minus the nu_c = 0 row's b, over their combined bootstrap
    errors (the replicates at different nu_c are independent; NaN without nu_c = 0 runs)."""
    ens = _ensembles(runs, choices, sweeps)
    if b0 is None:
        b0 = (_fits(ens[0.0][1].fitted(choices.min_included), choices, None)[0]["b"]
              if 0.0 in ens else math.nan)
    q = (1.0 - confidence) / 2.0
    rows = []
    for nu_c, (sweep, e) in ens.items():
        e = e.fitted(choices.min_included)  # each resample fitted as the sample is
        # (fit.Ensemble.resample)
        values, h = _fits(e, choices, b0)
        rng = np.random.default_rng(_boot_seed(seed, nu_c))
        boot = {k: [] for k in values}
        for _ in range(n_boot if math.isfinite(values["b"]) else 0):
            idx = e.resample(rng)
            try:
                v, _ = _fits(e, choices, b0, idx)
            except (ValueError, np.linalg.LinAlgError):
                continue
            for k in v:
                boot[k].append(v[k])
        row = {"nu_c": nu_c, "sweep": sweep, **values}
        lo, hi = choices.gamma_range
        inside = (e.gamma >= lo - 1e-9) & (e.gamma <= hi + 1e-9) & np.isfinite(h)
        row["n_points"] = int(inside.sum())
        model = fit.eq3_height(e.gamma, e.eps, values["a"], values["b"], values["gamma_s"])
        row["max_rel_residual"] = (float(np.max(np.abs(model[inside] / h[inside] - 1.0)))
                                   if inside.any() else math.nan)
        for k in ("a", "b", "gamma_s", "a_b0"):
            arr = np.asarray(boot[k], dtype=float)
            arr = arr[np.isfinite(arr)]
            ok = len(arr) > 1
            row[f"{k}_ci_low"], row[f"{k}_ci_high"] = (
                (float(np.quantile(arr, q)), float(np.quantile(arr, 1 - q))) if ok
                else (math.nan, math.nan))
            if k in ("a", "b"):  # robust: half the central 68 % (a resample can be degenerate)
                row[f"{k}_se"] = (float(np.diff(np.quantile(arr, [0.15865, 0.84135]))[0] / 2)
                                  if ok else math.nan)
        rows.append(row)
    table = pd.DataFrame(rows)
    if (table["nu_c"] == 0.0).any():
        zero = table.loc[table["nu_c"] == 0.0].iloc[0]
        table["z_b_vs_nu_c0"] = ((table["b"] - zero["b"])
                                 / np.sqrt(table["b_se"] ** 2 + zero["b_se"] ** 2))
    else:  # no nu_c = 0 runs in the sweeps: nothing to compare with
        table["z_b_vs_nu_c0"] = math.nan
    table.loc[table["nu_c"] == 0.0, "z_b_vs_nu_c0"] = 0.0
    return table.reindex(columns=B_COLUMNS)


def b_verdict(table, alpha=0.05):
    """Is b the same at every nu_c? chi^2 of b(nu_c) about its inverse-variance weighted mean
    (errors: the bootstrap standard deviations), with n - 1 degrees of freedom; 'unchanged' if
    its p-value is at least ``alpha``, else 'changes'. Returns a dict."""
    t = table[np.isfinite(table["b"]) & np.isfinite(table["b_se"]) & (table["b_se"] > 0)]
    w = 1.0 / t["b_se"].to_numpy() ** 2
    b = t["b"].to_numpy()
    dof = len(b) - 1
    if dof < 1:
        return {"claim": "b unchanged with nu_c", "n_nu_c": len(b), "weighted_mean_b": math.nan,
                "chi2": math.nan, "dof": dof, "p_value": math.nan, "alpha": alpha,
                "b_min": math.nan, "b_max": math.nan, "max_abs_z_vs_nu_c0": math.nan,
                "verdict": "undetermined (b fitted at fewer than 2 nu_c)"}
    mean = float(np.sum(w * b) / np.sum(w))
    chi2 = float(np.sum(w * (b - mean) ** 2))
    p = float(stats.chi2.sf(chi2, dof))
    return {"claim": "b unchanged with nu_c", "n_nu_c": len(b), "weighted_mean_b": mean,
            "chi2": chi2, "dof": dof, "p_value": p, "alpha": alpha,
            "b_min": float(b.min()), "b_max": float(b.max()),
            "max_abs_z_vs_nu_c0": float(np.nanmax(np.abs(t["z_b_vs_nu_c0"]))),
            "verdict": "unchanged" if p >= alpha else "changes"}


COMPARISON_COLUMNS = ["sweep", "eps", "nu_c", "gamma", "mean_H", "sem_H", "n_seeds",
                      "collisions_per_period", "sem_rate", "limit_H", "limit_se", "limit_rate",
                      "rel_diff", "t", "z", "rate_rel_diff", "z_rate"]
PLATEAU_COLUMNS = ["eps", "nu_c", "n_gamma", "chi2", "p_value", "mean_rel_diff",
                   "se_mean_rel_diff", "p_mean", "max_abs_rel_diff", "plateau_nu_c"]


def _normal_deviate(t, dof):
    """The normal deviate with the two-sided tail probability of Student's t (sign kept)."""
    t = np.asarray(t, dtype=float)
    dof = np.maximum(np.asarray(dof, dtype=float), 1.0)
    return np.sign(t) * stats.norm.isf(stats.t.sf(np.abs(t), dof))


def limit_comparison(runs, limit, choices, sweeps=CLAIM_SWEEPS):
    """One row per (eps, nu_c > 0, Gamma) of the sweeps where the limit table has the point:
    the simulated <H_b> (mean over seeds and its standard error), the limit's, their relative
    difference, t (the difference over the combined error) and z (t as a normal deviate);
    the same for the plate collisions per period."""
    rows = []
    for nu_c, (sweep, e) in _ensembles(runs, choices, sweeps).items():
        if nu_c <= 0:
            continue
        sem, n = e.spread()
        pts = pd.DataFrame({"sweep": sweep, "eps": e.eps, "nu_c": e.nu_c, "gamma": e.gamma,
                            "mean_H": e.statistic("mean"), "sem_H": sem, "n_seeds": n})
        rows.append(pts)
    if not rows:  # no bead-bead runs: nothing to compare
        return pd.DataFrame(columns=COMPARISON_COLUMNS)
    pts = pd.concat(rows, ignore_index=True)
    sel = runs[runs["sweep"].isin(list(sweeps)) & (runs["nu_c"] > 0)].copy()
    sel["rate"] = sel["n_collisions"] / sel["periods_averaged"]
    rate = (sel.groupby(["sweep", "eps", "nu_c", "gamma"])["rate"]
            .agg(["mean", "sem"]).rename(columns={"mean": "collisions_per_period",
                                                  "sem": "sem_rate"}).reset_index())
    pts = pts.merge(rate, on=["sweep", "eps", "nu_c", "gamma"], how="left")
    lim = limit.rename(columns={"mean_H": "limit_H", "se_H": "limit_se",
                                "collisions_per_period": "limit_rate"})
    for df in (pts, lim):
        df["eps"], df["gamma"] = df["eps"].round(9), df["gamma"].round(9)
    out = pts.merge(lim[["eps", "gamma", "limit_H", "limit_se", "limit_rate"]],
                    on=["eps", "gamma"], how="inner")
    out["rel_diff"] = out["mean_H"] / out["limit_H"] - 1.0
    # t has Student's law with n_seeds - 1 degrees of freedom (sem from a few replicates);
    # z is the normal deviate of the same tail probability, so that sums of z^2 are chi^2
    out["t"] = (out["mean_H"] - out["limit_H"]) / np.hypot(out["sem_H"], out["limit_se"])
    out["z"] = _normal_deviate(out["t"], out["n_seeds"] - 1)
    out["rate_rel_diff"] = out["collisions_per_period"] / out["limit_rate"] - 1.0
    out["z_rate"] = _normal_deviate((out["collisions_per_period"] - out["limit_rate"])
                                    / out["sem_rate"], out["n_seeds"] - 1)
    return (out.sort_values(["eps", "nu_c", "gamma"]).reset_index(drop=True)
            .reindex(columns=COMPARISON_COLUMNS))


def _passing_from(nu_c, ok):
    """The smallest nu_c from which on (in increasing nu_c) every test ``ok`` passes; NaN if
    the largest fails."""
    order = np.argsort(np.asarray(nu_c, dtype=float))
    nu, passed = np.asarray(nu_c, dtype=float)[order], np.asarray(ok, dtype=bool)[order]
    failed = np.flatnonzero(~passed)
    start = failed[-1] + 1 if len(failed) else 0
    return float(nu[start]) if start < len(nu) else math.nan


def plateau_table(comparison, alpha=0.05):
    """Per eps and nu_c: chi^2 of the simulated <H_b> against the limit over the Gamma values
    (sum of z^2, one degree of freedom per point) and its p-value; the inverse-variance mean
    of the relative differences, its error and p-value (p_mean); per eps, the plateau: the
    smallest nu_c from which on every nu_c is consistent with the limit by both tests, each at
    the level alpha / (number of nu_c of that eps) so that the family is tested at alpha
    (Bonferroni); NaN if no nu_c is."""
    rows = []
    for (eps, nu_c), g in comparison.groupby(["eps", "nu_c"]):
        z = g["z"].to_numpy()
        z = z[np.isfinite(z)]
        chi2 = float(np.sum(z**2))
        # a finite-nu_c correction shifts every Gamma the same way: the inverse-variance mean
        # of the relative differences tests for it with more power than chi^2
        rel_se = (g["sem_H"] / g["limit_H"]).to_numpy()
        w = 1.0 / rel_se**2
        mean = float(np.sum(w * g["rel_diff"]) / np.sum(w))
        se = float(1.0 / math.sqrt(np.sum(w)))
        rows.append({"eps": eps, "nu_c": nu_c, "n_gamma": len(z), "chi2": chi2,
                     "p_value": float(stats.chi2.sf(chi2, len(z))) if len(z) else math.nan,
                     "mean_rel_diff": mean, "se_mean_rel_diff": se,
                     "p_mean": float(2 * stats.norm.sf(abs(mean) / se)),
                     "max_abs_rel_diff": float(np.max(np.abs(g["rel_diff"])))})
    t = pd.DataFrame(rows, columns=PLATEAU_COLUMNS[:-1])
    plateau = {}
    for eps, g in t.groupby("eps"):
        level = alpha / len(g)
        plateau[eps] = _passing_from(g["nu_c"], (g["p_value"] >= level) & (g["p_mean"] >= level))
    t["plateau_nu_c"] = t["eps"].map(plateau).astype(float)
    return t


def limit_constants(limit, b_table, b0, a_star_fitted, choices):
    """Eq. (3) fitted to the nu_c -> oo limit, beside the largest-nu_c simulation fit, the
    random-phase estimate and the paper. Rows: quantity, limit, simulation (and its interval)
    at the largest nu_c, random_phase, paper_value, paper_error. Also a with b held at b0 per
    eps (the a that Eq. (8) tends to) and over all eps."""
    e, g, h = (limit[k].to_numpy(float) for k in ("eps", "gamma", "mean_H"))
    a, b, gs = _eq3_or_nan(e, g, h, choices)
    lo, hi = choices.gamma_range
    inside = (g >= lo - 1e-9) & (g <= hi + 1e-9)
    resid = (float(np.max(np.abs(fit.eq3_height(g, e, a, b, gs)[inside] / h[inside] - 1.0)))
             if inside.any() else math.nan)
    rp = random_phase(e, g)
    a_rp, b_rp, gs_rp = _eq3_or_nan(e, g, rp, choices)
    top = b_table.loc[b_table["nu_c"].idxmax()]
    a_star = paper.CONSTANTS["a_star"]
    rows = [
        {"quantity": "a (b free)", "limit": a, "simulation": top["a"],
         "sim_ci_low": top["a_ci_low"], "sim_ci_high": top["a_ci_high"],
         "random_phase": 1.5, "random_phase_fit": a_rp,
         "paper_value": a_star.value, "paper_error": a_star.error},
        {"quantity": "b (free)", "limit": b, "simulation": top["b"],
         "sim_ci_low": top["b_ci_low"], "sim_ci_high": top["b_ci_high"],
         "random_phase": 5.0 / 6.0, "random_phase_fit": b_rp,
         "paper_value": paper.value("b"), "paper_error": paper.CONSTANTS["b"].error},
        {"quantity": "Gamma_s (b free)", "limit": gs, "simulation": top["gamma_s"],
         "sim_ci_low": top["gamma_s_ci_low"], "sim_ci_high": top["gamma_s_ci_high"],
         "random_phase": 0.0, "random_phase_fit": gs_rp,
         "paper_value": 0.0, "paper_error": 0.0},
    ]
    a_b0, gs_b0 = _b_fixed_or_nan(e, g, h, b0, choices)
    rows.append({"quantity": "a (b = b0)", "limit": a_b0, "simulation": top["a_b0"],
                 "sim_ci_low": top["a_b0_ci_low"], "sim_ci_high": top["a_b0_ci_high"],
                 "a_star_eq8": a_star_fitted,
                 "paper_value": a_star.value, "paper_error": a_star.error})
    for eps in np.unique(e):
        s = e == eps
        a_e, _ = _b_fixed_or_nan(e[s], g[s], h[s], b0, choices)
        rows.append({"quantity": f"a (b = b0), eps = {eps:g}", "limit": a_e,
                     "paper_value": a_star.value, "paper_error": a_star.error})
    t = pd.DataFrame(rows)
    t["limit_max_rel_residual"] = resid
    t["b0"] = b0
    return t


def constants_plateau(b_table, sigmas=3.0):
    """The smallest nu_c from which on a and b (fitted with b free) are both within ``sigmas``
    bootstrap errors of the limit's (columns z_a_vs_limit, z_b_vs_limit); NaN if none."""
    return _passing_from(b_table["nu_c"], (b_table["z_a_vs_limit"].abs() <= sigmas)
                         & (b_table["z_b_vs_limit"].abs() <= sigmas))


def claims_table(verdict_b, comparison, plateau, constants_limit, alpha, paper_sigmas=2.0,
                 b_table=None):
    """The verdicts, one row per claim: claim, test, value, verdict."""
    rows = [{"claim": "b remains unchanged with nu_c (text below Eq. 7)",
             "test": f"chi^2 of b(nu_c) about its weighted mean, level {alpha:g}",
             "value": f"chi2/dof = {verdict_b['chi2']:.1f}/{verdict_b['dof']}, "
                      f"p = {verdict_b['p_value']:.2g}; b from {verdict_b['b_min']:.2f} to "
                      f"{verdict_b['b_max']:.2f}",
             "verdict": verdict_b["verdict"]}]
    c = constants_limit.set_index("quantity")
    a_free, b_free = c.loc["a (b free)", "limit"], c.loc["b (free)", "limit"]
    per_eps = c[c.index.str.startswith("a (b = b0), eps")]["limit"]
    resid = c["limit_max_rel_residual"].iloc[0]
    rows.append({
        "claim": "one a* describes nu_c >> nu_c* (Eq. 8, with b as at nu_c = 0)",
        "test": "Eq. (3) fitted to the nu_c -> oo limit, b held at b0 and each eps alone",
        "value": f"a(b = b0) from {per_eps.min():.2f} to {per_eps.max():.2f} across eps; "
                 f"with b free one a* = {a_free:.3f}, b = {b_free:.3f} (max residual "
                 f"{100 * resid:.1f} %)",
        "verdict": ("undetermined" if not (math.isfinite(a_free) and per_eps.notna().any())
                    else "holds with b = b0" if per_eps.max() - per_eps.min() <= 0.1 * a_free
                    else "holds only if b changes")})
    pv, pe = c.loc["a (b free)", ["paper_value", "paper_error"]]
    a_b0 = c.loc["a (b = b0)", "limit"]
    n_free, n_b0 = abs(a_free - pv) / pe, abs(a_b0 - pv) / pe
    agree = [name for name, n in (("b free", n_free), ("b = b0", n_b0)) if n <= paper_sigmas]
    rows.append({"claim": f"a* = {pv:g} +- {pe:g} (below Eq. 8)",
                 "test": f"|a*(nu_c -> oo) - {pv:g}| <= {paper_sigmas:g} x {pe:g}, with b free "
                         "and with b = b0",
                 "value": f"a* = {a_free:.3f} with b free ({n_free:.1f} sigma), "
                          f"{a_b0:.3f} with b = b0 ({n_b0:.1f} sigma)",
                 "verdict": ("agrees with " + " and ".join(agree) if agree
                             else "undetermined" if not (math.isfinite(n_free)
                                                         or math.isfinite(n_b0))
                             else "disagrees")})
    last = plateau.groupby("eps")["plateau_nu_c"].first()
    top = comparison["nu_c"].max() if len(comparison) else math.nan
    at_top = comparison[comparison["nu_c"] == top]
    rows.append({
        "claim": "nu_c >> nu_c*: the random phase approximation holds (Langevin regime)",
        "test": f"simulated <H_b> vs the nu_c -> oo Markov chain per eps: chi^2 and mean "
                f"shift over Gamma, each nu_c at level {alpha:g} / (number of nu_c)",
        "value": "; ".join(f"eps {e:g}: from nu_c = {v:g}" if math.isfinite(v)
                           else f"eps {e:g}: not reached" for e, v in last.items())
                 + f"; at nu_c = {top:g}: |rel. diff.| <= "
                   f"{100 * at_top['rel_diff'].abs().max():.1f} % in <H_b>, <= "
                   f"{100 * at_top['rate_rel_diff'].abs().max():.1f} % in the plate "
                   "collision rate",
        "verdict": ("undetermined" if last.empty else "limit reached"
                    if np.isfinite(last.to_numpy()).all() else "not reached")})
    if b_table is not None:
        start = constants_plateau(b_table)
        rows.append({
            "claim": "a and b of Eq. (3) reach their nu_c >> nu_c* values",
            "test": "a, b (fitted with b free) within 3 bootstrap errors of the limit's, from "
                    "some nu_c on",
            "value": (f"from nu_c = {start:g}" if math.isfinite(start) else "at no nu_c")
                     + f" (limit: a = {a_free:.3f}, b = {b_free:.3f})",
            "verdict": ("undetermined" if not math.isfinite(a_free) else "limit reached"
                        if math.isfinite(start) else "not reached")})
    return pd.DataFrame(rows)


def write_tables(runs, limit, constants, fit_cfg, claims_cfg, seed, b_nu_c, comparison,
                 plateau, constants_limit, claims, impacts=None, nu_c_star=None,
                 impacts_cfg=None):
    """The claims rule: read the runs parquet, the renewal-limit CSV and the fit rule's
    constants; write b(nu_c), the comparison with the limit, the plateau per eps, the
    constants of the limit and the verdicts (CSV paths named after the tables). With the
    impact statistics (``impacts``, parquet), nu_c* per eps (``nu_c_star``, CSV) and the
    ``impacts`` config block, the verdicts end with the claims about impacts, C1-C3
    (``analysis.impacts.claims_rows``)."""
    runs_df = pd.read_parquet(runs)
    lim = pd.read_csv(limit, comment="#")
    const = pd.read_csv(constants, comment="#").set_index("constant")["value"]
    choices = fit.FitChoices.from_config(fit_cfg)
    alpha = float(claims_cfg.get("alpha", 0.05))
    b_table = b_nu_c_table(runs_df, choices, int(fit_cfg["n_bootstrap"]), seed,
                           float(fit_cfg["confidence"]), b0=float(const["b"]))
    comp = limit_comparison(runs_df, lim, choices)
    plat = plateau_table(comp, alpha)
    cl = limit_constants(lim, b_table, float(const["b"]), float(const["a_star"]), choices)
    limits = cl.set_index("quantity")["limit"]
    b_table["z_a_vs_limit"] = (b_table["a"] - limits["a (b free)"]) / b_table["a_se"]
    b_table["z_b_vs_limit"] = (b_table["b"] - limits["b (free)"]) / b_table["b_se"]
    verdict = claims_table(b_verdict(b_table, alpha), comp, plat, cl, alpha,
                           float(fit_cfg["agreement_sigmas"]), b_table)
    if impacts is not None:
        from .impacts import claims_rows

        verdict = pd.concat([verdict, claims_rows(
            pd.read_parquet(impacts), pd.read_csv(nu_c_star, comment="#"),
            fit_cfg["gamma_range"], impacts_cfg, float(fit_cfg["confidence"]))],
            ignore_index=True)
    for df, path in ((b_table, b_nu_c), (comp, comparison), (plat, plateau),
                     (cl, constants_limit), (verdict, claims)):
        write_csv(df, path)
    print(verdict.to_string())
