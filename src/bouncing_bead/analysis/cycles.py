"""Sticking cycles and the regularised release: is the nu_c = 0 limit of the model well defined?

With the paper's deterministic release every stick leads to the same state, so a run that
sticks ends on one cycle, chosen by round-off (``sim.loop.run_point``). Two regularisations
make the replicates independent: a release delayed by a phase uniform in [0, release_noise]
and an impact restitution uniform in eps +- eps_noise. If the model has a limit, the averages
reach a plateau as either noise goes to zero, the same for both forms.

- ``convergence_table``: per (form, level, eps, gamma) the ensemble mean of <H_b> and its
  standard error over independent replicates, and per (form, level) a chi-square test of that
  level against the plateau: per point, the median over every level of both forms. A median,
  not the smallest level: a noise too small to grow to O(1) within one excursion leaves the
  runs near the deterministic cycle for the whole run, so the smallest levels need not have
  converged; the median is robust to a minority of such levels.
- ``deterministic_table``: the deterministic release (a sweep of its own) beside the regularised
  one at every point: cycle lengths, the shift of <H_b> and that shift in units of the
  regularised runs' error (the deterministic runs have no honest error of their own).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

POINT = ["eps", "gamma"]


def ensemble(runs, keys):
    """Mean of mean_H over the replicates of each group of ``keys``, its standard error, the
    number of replicates, the share of sticking cycles and the mean number of sticks."""
    g = runs.groupby(keys)
    out = g["mean_H"].agg(H="mean", sd="std", n="count").reset_index()
    out["sem"] = out["sd"] / np.sqrt(out["n"])
    out["share_sticking_cycle"] = g["attractor"].apply(
        lambda a: float(np.mean(a == "sticking_cycle"))).to_numpy()
    out["mean_n_sticks"] = g["n_sticks"].mean().to_numpy()
    return out.drop(columns="sd")


def convergence_table(runs, p_min=0.01, z_max=3.0):
    """The convergence study (see module docstring). ``runs``: one row per run with columns
    form ('release_noise', 'eps_noise' or 'deterministic'), level, eps, gamma, replicate,
    mean_H, attractor, n_sticks.

    Columns: form, level, eps, gamma, H, sem, n, share_sticking_cycle, mean_n_sticks,
    reference (the plateau), reference_sem, rel_shift ((H - reference) / reference), z (the
    shift over the combined error), point_on_plateau (|z| <= ``z_max``), forms_z (release
    minus impact noise at the same level, over its error; NaN where one form lacks the level),
    and per (form, level) chi2, dof, p_value and on_plateau (p_value >= ``p_min``)."""
    pts = ensemble(runs, ["form", "level"] + POINT)
    noisy = pts[pts["form"] != "deterministic"]
    g = noisy.groupby(POINT)
    k = g["H"].count()
    # the median of a mean of k values has ~1.25 sigma / sqrt(k) of error
    ref = pd.DataFrame({"reference": g["H"].median(),
                        "reference_sem": 1.2533 * g["sem"].median() / np.sqrt(k)}).reset_index()
    pts = pts.merge(ref, on=POINT, how="left")
    pts["rel_shift"] = (pts["H"] - pts["reference"]) / pts["reference"]
    pts["z"] = (pts["H"] - pts["reference"]) / np.sqrt(pts["sem"] ** 2
                                                       + pts["reference_sem"] ** 2)
    pts["point_on_plateau"] = pts["z"].abs() <= z_max
    test = pts.groupby(["form", "level"]).apply(_chi2, include_groups=False).reset_index()
    pts = pts.merge(test, on=["form", "level"], how="left")
    pts["on_plateau"] = pts["p_value"] >= p_min
    # the two forms at the same level: the difference over its error
    forms = noisy.pivot_table(index=POINT + ["level"], columns="form", values=["H", "sem"])
    if {"release_noise", "eps_noise"} <= set(noisy["form"]):
        diff = ((forms["H"]["release_noise"] - forms["H"]["eps_noise"])
                / np.sqrt(forms["sem"]["release_noise"] ** 2 + forms["sem"]["eps_noise"] ** 2))
        pts = pts.merge(diff.rename("forms_z").reset_index(), on=POINT + ["level"], how="left")
    else:
        pts["forms_z"] = np.nan
    return pts.sort_values(["form", "level"] + POINT, ignore_index=True)


def _chi2(group):
    z = group["z"].to_numpy()
    z = z[np.isfinite(z)]
    chi2 = float(np.sum(z * z))
    return pd.Series({"chi2": chi2, "dof": len(z),
                      "p_value": float(stats.chi2.sf(chi2, len(z))) if len(z) else np.nan})


def deterministic_table(runs, regularised="free", deterministic="deterministic"):
    """Per (eps, gamma) of the deterministic sweep: its ensemble (H_det, share of sticking
    cycles, median cycle_events and cycle_periods over the runs on one) beside the regularised
    sweep's (H, sem), the relative shift and the shift in units of the regularised sem."""
    det = runs[runs["sweep"] == deterministic]
    reg = runs[runs["sweep"] == regularised]
    if det.empty:
        return pd.DataFrame(columns=["eps", "gamma", "H_det", "H", "sem", "rel_shift",
                                     "shift_sigmas", "share_sticking_cycle",
                                     "median_cycle_events", "median_cycle_periods"])
    d = ensemble(det, POINT).rename(columns={"H": "H_det", "sem": "sem_det", "n": "n_det"})
    cyc = det[det["attractor"] == "sticking_cycle"].groupby(POINT)[
        ["cycle_events", "cycle_periods"]].median().add_prefix("median_").reset_index()
    d = d.merge(cyc, on=POINT, how="left")
    r = ensemble(reg, POINT)[POINT + ["H", "sem", "n"]]
    out = d.merge(r, on=POINT, how="inner")
    out["rel_shift"] = (out["H_det"] - out["H"]) / out["H"]
    out["shift_sigmas"] = (out["H_det"] - out["H"]) / out["sem"]
    return out.sort_values(POINT, ignore_index=True)


def write_cycle_tables(*, convergence_runs, simulations, convergence, deterministic):
    """The cycles rule: read the convergence runs (parquet files) and the table of all runs,
    write ``convergence`` and ``deterministic`` (CSV)."""
    from ..io import write_csv

    runs = pd.concat([pd.read_parquet(p) for p in convergence_runs], ignore_index=True)
    conv = convergence_table(runs)
    write_csv(conv, convergence)
    det = deterministic_table(pd.read_parquet(simulations))
    write_csv(det, deterministic)
    summary = conv.groupby(["form", "level"])[["chi2", "dof", "p_value", "on_plateau"]].first()
    print(summary.to_string())
    print(det.to_string())
