"""The fit rules: from the table of runs to the tables of the constants of Eqs. (3), (7), (8)
(value, bootstrap interval, paper's value, verdict), the line fits of Eq. (3) per (eps, nu_c),
nu_c* per eps (Eq. 7), the ensemble per point and the sensitivity to the open choices."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..io import write_csv
from ..sim.simulate import ATTRACTORS as _CODES
from . import fit

ATTRACTORS = tuple(_CODES.values())
"""The attractor labels of the runs, each with a share_* column in the points tables."""


def ensemble_of(runs, sweep, choices):
    """The Ensemble of one sweep of the runs table under the given choices."""
    sel = runs[(runs["sweep"] == sweep) & ~runs["eps"].isin(list(choices.exclude_eps))]
    if sel.empty:
        raise ValueError(f"the runs table has no rows of sweep {sweep!r}")
    return fit.Ensemble.from_runs(sel, choices.exclude_attractors, choices.short_cycle_events)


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
    for name in ATTRACTORS:
        if name not in share:
            share[name] = 0.0
    share = share[list(ATTRACTORS)].add_prefix("share_").reset_index()
    return pts.merge(share, on=["eps", "nu_c", "gamma"], how="left")


LINE_COLUMNS = ["sweep", "eps", "nu_c", "n", "alpha", "beta", "se_beta", "gamma_s",
                "se_gamma_s", "a"]


def fit_free_all(runs, fit_cfg, seed):
    """What the free-sweep fit rule writes: constants a0, b, Gamma_s0 with bootstrap intervals
    and verdicts, the per-eps lines, and the points."""
    choices = fit.FitChoices.from_config(fit_cfg)
    free = ensemble_of(runs, choices.free_sweep, choices)
    values, lines = fit.free_constants(free, choices)
    boot = fit.bootstrap(free, None, choices, int(fit_cfg["n_bootstrap"]), seed)
    constants = pd.DataFrame(fit.verdict_table(values, boot, fit_cfg["confidence"],
                                               fit_cfg["agreement_sigmas"]))
    lines = pd.DataFrame(lines).assign(sweep="free").reindex(columns=LINE_COLUMNS)
    return {"constants": constants, "lines": lines,
            "points": points_table(runs, "free", choices)}


def fit_all(runs, fit_cfg, variants, seed):
    """What the full fit rule writes, as DataFrames: constants (with bootstrap intervals and
    the verdict), lines, per_eps (nu_c* per eps), points, sensitivity (to the ``variants``)."""
    choices = fit.FitChoices.from_config(fit_cfg)
    free = ensemble_of(runs, choices.free_sweep, choices)
    coll = ensemble_of(runs, "collisions", choices)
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
    sens = sensitivity_table(runs, fit_cfg, variants, values)
    points = pd.concat([points_table(runs, s, choices) for s in ("free", "collisions")],
                       ignore_index=True)
    return {"constants": constants, "lines": lines, "per_eps": per_eps, "points": points,
            "sensitivity": sens}


def sensitivity_table(runs, fit_cfg, variants, values):
    """Every constant refitted (no bootstrap) under each variant of the choices; a variant
    changes only the keys it names, the rest stays as in ``fit_cfg``. Row 'default' holds
    ``values`` (the fit under ``fit_cfg``); shift_* is each row's change from it."""
    sens_rows = [dict(variant="default", **values)]
    for variant in variants:
        ch = fit.FitChoices.from_config(
            {**fit_cfg, **{k: v for k, v in variant.items() if k != "name"}})
        try:
            v2, _ = fit.constants(ensemble_of(runs, ch.free_sweep, ch),
                                  ensemble_of(runs, "collisions", ch), ch)
        except ValueError as err:
            v2 = {k: np.nan for k in fit.CONSTANTS}
            print(f"sensitivity variant {variant['name']!r} could not be fitted: {err}")
        sens_rows.append(dict(variant=variant["name"], **v2))
    sens = pd.DataFrame(sens_rows)
    for k in fit.CONSTANTS:
        sens[f"shift_{k}"] = sens[k] - values[k]
    return sens


def _write(tables, paths):
    for key, path in paths.items():
        write_csv(tables[key], path)
    print(tables["constants"].to_string())


def write_free_tables(runs, fit_cfg, seed, constants, lines, points):
    """The fit_free rule: read the runs parquet ``runs``, write the CSVs of ``fit_free_all`` to
    the paths ``constants``, ``lines``, ``points``."""
    tables = fit_free_all(pd.read_parquet(runs), fit_cfg, seed)
    _write(tables, dict(constants=constants, lines=lines, points=points))


def write_tables(runs, fit_cfg, variants, seed, constants, lines, per_eps, points, sensitivity):
    """The fit rule: read the runs parquet ``runs``, write the CSVs of ``fit_all`` (with the
    sensitivity ``variants``) to the paths named after its tables."""
    tables = fit_all(pd.read_parquet(runs), fit_cfg, variants, seed)
    _write(tables, dict(constants=constants, lines=lines, per_eps=per_eps, points=points,
                        sensitivity=sensitivity))
