"""The fit rules: from the table of runs to the tables of the constants of Eqs. (3), (7), (8)
(value, bootstrap interval, paper's value, verdict), the line fits of Eq. (3) per (eps, nu_c),
nu_c* per eps (Eq. 7), the ensemble per point and the sensitivity to the open choices."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..io import write_csv
from ..sim.results import ATTRACTORS as _CODES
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


ANALYSIS_KEYS = ("gamma_range", "ensemble", "weights", "point_weights", "exclude_eps")
"""Keys of ``fit`` that are choices of the analysis (the fit range, the statistic over seeds,
the residuals' form and the points' weights, the eps set): a sensitivity variant that changes
only these enters the systematic range of the constants. A variant that changes anything else
(the attractors counted, the sweep fitted, i.e. what is measured or the model) is an
alternative, shown but not in it."""

DETERMINISTIC_NOTE = ("sweeps.{sweep} runs with the deterministic release (release_noise = 0, "
                      "eps_noise = 0): its replicates are not independent (a run that sticks "
                      "ends on the cycle that round-off picks), so se and the interval "
                      "understate the error")


def variant_kind(variant):
    """'analysis choice' or 'alternative' (see ANALYSIS_KEYS) of a sensitivity variant."""
    changed = set(variant) - {"name"}
    return "analysis choice" if changed <= set(ANALYSIS_KEYS) else "alternative"


def deterministic_sweeps(runs, sweeps):
    """The sweeps among ``sweeps`` whose nu_c = 0 runs used the paper's deterministic release
    (read from the runs' own release_noise and eps_noise columns)."""
    if "release_noise" not in runs:
        return []
    out = []
    for sweep in sweeps:
        sel = runs[(runs["sweep"] == sweep) & (runs["nu_c"] == 0)]
        if len(sel) and ((sel["release_noise"] == 0) & (sel["eps_noise"] == 0)).any():
            out.append(sweep)
    return out


def release_notes(runs, choices, names):
    """constant -> note for the constants of ``names`` fitted from a sweep whose replicates
    are not independent (the deterministic release); a0, b, Gamma_s0 come from
    ``choices.free_sweep``, the others also from the collisions sweep. Each note is also
    printed (the rule's log)."""
    notes = {}
    for sweep in deterministic_sweeps(runs, [choices.free_sweep]):
        for k in names:
            notes[k] = DETERMINISTIC_NOTE.format(sweep=sweep)
    for sweep in deterministic_sweeps(runs, ["collisions"]):
        for k in names:
            if k not in fit.FREE_CONSTANTS:
                note = DETERMINISTIC_NOTE.format(sweep=sweep)
                notes[k] = f"{notes[k]}; {note}" if k in notes else note
    for note in sorted(set(notes.values())):
        print(f"warning: {note}")
    return notes


def points_left_out(ens, choices):
    """Points inside the fit range with fewer than ``choices.min_included`` included runs
    (left out of the fit; with the default, those where no run enters it)."""
    lo, hi = choices.gamma_range
    inside = (ens.gamma >= lo - 1e-9) & (ens.gamma <= hi + 1e-9)
    return int(np.sum(inside & (ens.included() < choices.min_included)))


def systematics(sens, names):
    """constant -> (syst_low, syst_high, variant at low, variant at high): the range of each
    constant over the default and the sensitivity rows that are analysis choices."""
    rows = sens[sens["kind"].isin(["default", "analysis choice"])]
    out = {}
    for k in names:
        vals = rows[["variant", k]].dropna()
        if vals.empty:
            continue
        lo, hi = vals.loc[vals[k].idxmin()], vals.loc[vals[k].idxmax()]
        out[k] = (float(lo[k]), float(hi[k]), str(lo["variant"]), str(hi["variant"]))
    return out


def _runs_are_copies(runs, sweep, other):
    """True if every run of ``sweep`` at a point and replicate of ``other`` has the same
    mean_H bit for bit (its runs were copied from ``other``: the same physics)."""
    keys = ["eps", "nu_c", "gamma", "replicate"]
    a = runs[runs["sweep"] == sweep].set_index(keys)["mean_H"]
    b = runs[runs["sweep"] == other].set_index(keys)["mean_H"]
    common = a.index.intersection(b.index)
    return len(common) > 0 and bool(
        (a.loc[common].to_numpy().view(np.int64) == b.loc[common].to_numpy().view(np.int64))
        .all())


def _variant_note(runs, choices, variant):
    sweep = variant.get("free_sweep")
    if sweep and sweep != choices.free_sweep and _runs_are_copies(runs, sweep,
                                                                  choices.free_sweep):
        return (f"the runs of sweeps.{sweep} are those of sweeps.{choices.free_sweep} (same "
                "physics, copied): this row does not measure another model")
    return ""


LINE_COLUMNS = ["sweep", "eps", "nu_c", "n", "alpha", "beta", "se_beta", "gamma_s",
                "se_gamma_s", "a"]


def fit_free_all(runs, fit_cfg, seed, variants=()):
    """What the free-sweep fit rule writes: constants a0, b, Gamma_s0 with bootstrap intervals,
    their systematic range over the ``variants`` that are analysis choices (refitted on the
    free sweep alone), and verdicts; the per-eps lines; and the points."""
    choices = fit.FitChoices.from_config(fit_cfg)
    free = ensemble_of(runs, choices.free_sweep, choices)
    values, lines = fit.free_constants(free, choices)
    boot = fit.bootstrap(free, None, choices, int(fit_cfg["n_bootstrap"]), seed)
    rows = [dict(variant="default", kind="default", **values)]
    for variant in variants:
        if variant_kind(variant) != "analysis choice":
            continue
        ch = fit.FitChoices.from_config(
            {**fit_cfg, **{k: v for k, v in variant.items() if k != "name"}})
        try:
            v2, _ = fit.free_constants(ensemble_of(runs, ch.free_sweep, ch), ch)
        except ValueError:
            v2 = {k: np.nan for k in fit.FREE_CONSTANTS}
        rows.append(dict(variant=variant["name"], kind="analysis choice", **v2))
    syst = systematics(pd.DataFrame(rows), fit.FREE_CONSTANTS)
    constants = pd.DataFrame(fit.verdict_table(
        values, boot, fit_cfg["confidence"], fit_cfg["agreement_sigmas"], syst,
        release_notes(runs, choices, fit.FREE_CONSTANTS)))
    constants["points_left_out"] = points_left_out(free, choices)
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
    sens = sensitivity_table(runs, fit_cfg, variants, values)
    constants = pd.DataFrame(fit.verdict_table(
        values, boot, fit_cfg["confidence"], fit_cfg["agreement_sigmas"],
        systematics(sens, fit.CONSTANTS), release_notes(runs, choices, fit.CONSTANTS)))
    n_free, n_both = points_left_out(free, choices), (points_left_out(free, choices)
                                                      + points_left_out(coll, choices))
    constants["points_left_out"] = [n_free if k in fit.FREE_CONSTANTS else n_both
                                    for k in constants["constant"]]
    lines = pd.concat([pd.DataFrame(inter["lines_free"]).assign(sweep="free"),
                       pd.DataFrame(inter["lines_collisions"]).assign(sweep="collisions")],
                      ignore_index=True).reindex(columns=LINE_COLUMNS)
    per_eps = pd.DataFrame(inter["per_eps"])
    per_eps["nu_c_star_power_law"] = (values["nu_c_star_prefactor"]
                                      * (1 - per_eps["eps"]) ** values["nu_c_star_exponent"])
    points = pd.concat([points_table(runs, s, choices) for s in ("free", "collisions")],
                       ignore_index=True)
    return {"constants": constants, "lines": lines, "per_eps": per_eps, "points": points,
            "sensitivity": sens}


def sensitivity_table(runs, fit_cfg, variants, values):
    """Every constant refitted (no bootstrap) under each variant of the choices; a variant
    changes only the keys it names, the rest stays as in ``fit_cfg``. Row 'default' holds
    ``values`` (the fit under ``fit_cfg``); shift_* is each row's change from it; kind says
    whether the variant is an analysis choice (in the systematic range) or an alternative
    (``variant_kind``); notes, for example, that a variant's runs are copies of the
    default's."""
    choices = fit.FitChoices.from_config(fit_cfg)
    sens_rows = [dict(variant="default", kind="default", notes="", **values)]
    for variant in variants:
        ch = fit.FitChoices.from_config(
            {**fit_cfg, **{k: v for k, v in variant.items() if k != "name"}})
        try:
            v2, _ = fit.constants(ensemble_of(runs, ch.free_sweep, ch),
                                  ensemble_of(runs, "collisions", ch), ch)
        except ValueError as err:
            v2 = {k: np.nan for k in fit.CONSTANTS}
            print(f"sensitivity variant {variant['name']!r} could not be fitted: {err}")
        sens_rows.append(dict(variant=variant["name"], kind=variant_kind(variant),
                              notes=_variant_note(runs, choices, variant), **v2))
    sens = pd.DataFrame(sens_rows)
    for k in fit.CONSTANTS:
        sens[f"shift_{k}"] = sens[k] - values[k]
    return sens


def _write(tables, paths):
    for key, path in paths.items():
        write_csv(tables[key], path)
    print(tables["constants"].to_string())


def write_free_tables(runs, fit_cfg, seed, constants, lines, points, variants=()):
    """The fit_free rule: read the runs parquet ``runs``, write the CSVs of ``fit_free_all``
    (systematics over the analysis-choice ``variants``) to the paths ``constants``, ``lines``,
    ``points``."""
    tables = fit_free_all(pd.read_parquet(runs), fit_cfg, seed, variants)
    _write(tables, dict(constants=constants, lines=lines, points=points))


def write_tables(runs, fit_cfg, variants, seed, constants, lines, per_eps, points, sensitivity):
    """The fit rule: read the runs parquet ``runs``, write the CSVs of ``fit_all`` (with the
    sensitivity ``variants``) to the paths named after its tables."""
    tables = fit_all(pd.read_parquet(runs), fit_cfg, variants, seed)
    _write(tables, dict(constants=constants, lines=lines, per_eps=per_eps, points=points,
                        sensitivity=sensitivity))
