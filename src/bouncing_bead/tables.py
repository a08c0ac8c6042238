"""The fit step: from the table of runs to the tables of constants, lines and sensitivity."""

from __future__ import annotations

import numpy as np
import pandas as pd

from . import fit


def ensemble_of(runs, sweep, choices):
    """The Ensemble of one sweep of the runs table under the given choices."""
    sel = runs[(runs["sweep"] == sweep) & ~runs["eps"].isin(list(choices.exclude_eps))]
    if sel.empty:
        raise ValueError(f"the runs table has no rows of sweep {sweep!r}")
    return fit.Ensemble.from_runs(sel, choices.exclude_attractors)


def points_table(runs, sweep, choices):
    """One row per (eps, nu_c, gamma) of one sweep: ensemble statistic, its standard error
    over the seeds, the number of seeds, and the share of each attractor among them."""
    ens = ensemble_of(runs, sweep, choices)
    sem, n = ens.spread()
    pts = pd.DataFrame({"sweep": sweep, "eps": ens.eps, "nu_c": ens.nu_c, "gamma": ens.gamma,
                        "H": ens.statistic(choices.ensemble), "sem": sem, "n_seeds": n})
    sel = runs[runs["sweep"] == sweep]
    share = (sel.groupby(["eps", "nu_c", "gamma"])["attractor"]
             .value_counts(normalize=True).unstack(fill_value=0.0))
    for name in ("chaotic", "periodic", "stuck"):
        if name not in share:
            share[name] = 0.0
    share = share[["chaotic", "periodic", "stuck"]].add_prefix("share_").reset_index()
    return pts.merge(share, on=["eps", "nu_c", "gamma"], how="left")


LINE_COLUMNS = ["sweep", "eps", "nu_c", "n", "alpha", "beta", "se_beta", "gamma_s",
                "se_gamma_s", "a"]


def fit_free_all(runs, fit_cfg, seed):
    """What the free-sweep fit rule writes: constants a0, b, Gamma_s0 with bootstrap intervals
    and verdicts, the per-eps lines, and the points."""
    choices = fit.FitChoices.from_config(fit_cfg)
    free = ensemble_of(runs, "free", choices)
    values, lines = fit.free_constants(free, choices)
    boot = fit.bootstrap(free, None, choices, int(fit_cfg["n_bootstrap"]), seed)
    constants = pd.DataFrame(fit.verdict_table(values, boot, fit_cfg["confidence"],
                                               fit_cfg["agreement_sigmas"]))
    lines = pd.DataFrame(lines).assign(sweep="free").reindex(columns=LINE_COLUMNS)
    return {"constants": constants, "lines": lines,
            "points": points_table(runs, "free", choices)}


def fit_all(runs, fit_cfg, sensitivity, seed):
    """What the full fit rule writes, as DataFrames: constants (with bootstrap intervals and
    the verdict), lines, per_eps (nu_c* per eps), points, sensitivity."""
    choices = fit.FitChoices.from_config(fit_cfg)
    free, coll = ensemble_of(runs, "free", choices), ensemble_of(runs, "collisions", choices)
    values, inter = fit.constants(free, coll, choices)
    boot = fit.bootstrap(free, coll, choices, int(fit_cfg["n_bootstrap"]), seed)
    constants = pd.DataFrame(fit.verdict_table(values, boot, fit_cfg["confidence"],
                                               fit_cfg["agreement_sigmas"]))
    lines = pd.concat([pd.DataFrame(inter["lines_free"]).assign(sweep="free"),
                       pd.DataFrame(inter["lines_collisions"]).assign(sweep="collisions")],
                      ignore_index=True).reindex(columns=LINE_COLUMNS)
    per_eps = pd.DataFrame(inter["per_eps"])
    per_eps["nu_c_star_power_law"] = (values["nu_c_star_prefactor"]
                                      * (1 - per_eps["eps"]) ** values["nu_c_star_exponent"])
    sens_rows = [dict(variant="default", **values)]
    for variant in sensitivity:
        # a variant changes only the keys it names; the rest stays as in the config's fit
        ch = fit.FitChoices.from_config(
            {**fit_cfg, **{k: v for k, v in variant.items() if k != "name"}})
        try:
            v2, _ = fit.constants(ensemble_of(runs, "free", ch),
                                  ensemble_of(runs, "collisions", ch), ch)
        except ValueError as err:
            v2 = {k: np.nan for k in fit.CONSTANTS}
            print(f"sensitivity variant {variant['name']!r} could not be fitted: {err}")
        sens_rows.append(dict(variant=variant["name"], **v2))
    sens = pd.DataFrame(sens_rows)
    for k in fit.CONSTANTS:
        sens[f"shift_{k}"] = sens[k] - values[k]
    points = pd.concat([points_table(runs, s, choices) for s in ("free", "collisions")],
                       ignore_index=True)
    return {"constants": constants, "lines": lines, "per_eps": per_eps, "points": points,
            "sensitivity": sens}


def comparison_html(constants_csv, sensitivity_csv, per_eps_csv, provenance):
    """A self-contained HTML page: constants (ours, interval, paper, verdict), nu_c* per eps,
    the sensitivity of each constant to the open choices, and the provenance of the runs."""
    const = pd.read_csv(constants_csv)
    sens = pd.read_csv(sensitivity_csv)
    per_eps = pd.read_csv(per_eps_csv)
    shown = const[["constant", "value", "se", "ci_low", "ci_high", "paper_value", "paper_error",
                   "n_sigma", "verdict"]]
    n_bad = int((const["verdict"] == "disagrees").sum())
    summary = (f"{len(const) - n_bad} of {len(const)} constants agree with the paper within "
               f"the combined uncertainty; {n_bad} disagree." if len(const) else "no constants")
    prov = "".join(f"<li><b>{k}</b>: {v}</li>" for k, v in sorted(provenance.items()))
    fmt = "{:.4g}".format
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Paper vs reproduction</title>
<style>body{{font-family:sans-serif;margin:2em}} table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}}</style></head><body>
<h1>Geminard &amp; Laroche (2003): paper vs reproduction</h1>
<p>{summary} The verdict compares |ours - paper| with the agreement_sigmas of the config times
sqrt(se<sup>2</sup> + paper_error<sup>2</sup>), se being the bootstrap standard deviation over
the initial conditions.</p>
<h2>Constants</h2>{shown.to_html(index=False, float_format=fmt)}
<h2>nu_c* per eps (fits of Eq. 7)</h2>{per_eps.to_html(index=False, float_format=fmt)}
<h2>Sensitivity to the open choices</h2>
<p>Each row refits every constant under one alternative choice (no bootstrap);
shift_* is the change from the default.</p>{sens.to_html(index=False, float_format=fmt)}
<h2>Provenance</h2><ul>{prov}</ul></body></html>
"""
