"""Keep the numbers that README.md and docs/ quote held to the run's tables.

    uv run python tools/readme_tables.py --check                  # the test suite runs this
    uv run python tools/readme_tables.py --update --results results
    uv run python tools/readme_tables.py --block constants --results results

The pages quote a run in two ways: whole generated blocks (the constants with both errors, the
claims, the sensitivity table, ...), and single numbers inside sentences, each bound by a marker
to a row and column of one table. Both are made from the small tables committed in
docs/tables/, copies of those a full run writes under results/tables/. ``--update`` copies them
from a run and rewrites the pages; ``--check`` makes every page anew from the committed tables
and reports each block or number that differs, and each decimal number or percentage of a
sentence that no marker binds. The figures the pages show (docs/figures/*.png) come from the
same run: ``--update`` copies the run's own of each and records the run and their SHA-256
(docs/figures/made_by.json), which ``--check`` holds them to. The markers' syntax is at the
head of the section "The pages" below, and in docs/development.md. A table that is absent
stops it with an error that names the file (exit status 2).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from bouncing_bead.analysis.fit import MIN_INCLUDED
from bouncing_bead.io import file_sha256


class MissingTable(Exception):
    """A table this tool reads is not in the run's results."""


_used = set()  # the tables read since the last reset: the ones the pages need (--update)


def read(tables, name, **kwargs):
    """One table of the run: CSV (``#`` lines are comments) or Parquet, by its name; its name
    is noted in ``_used``."""
    _used.add(name)
    path = Path(tables) / name
    if not path.exists():
        raise MissingTable(f"{path}: no such table (is this a complete run of the workflow? "
                           f"pass its results directory with --results)")
    if path.suffix == ".parquet":
        return pd.read_parquet(path, **kwargs)
    if path.suffix == ".json":
        return json.loads(path.read_text())
    return pd.read_csv(path, **kwargs)


CONSTANTS = ["a0", "b", "Gamma_s0", "nu_c_star_prefactor", "nu_c_star_exponent", "a_star"]


def cell(text):
    """Text for a Markdown table cell: a | inside it (|x| for an absolute value) escaped."""
    return str(text).replace("|", "\\|")


def constants(tables):
    c = read(tables, "constants.csv", keep_default_na=False, na_values=["", "nan", "NaN"])
    lines = ["| constant | ours +- stat | stat. 95 % interval (estimate's percentile) | "
             "syst. range (variants at its ends) | paper | n_sigma (stat.) | verdict |",
             "|---|---|---|---|---|---|---|"]
    for r in c.itertuples():
        ends = f"{r.syst_low_variant}; {r.syst_high_variant}"
        lines.append(f"| {r.constant} | {r.value:.4g} +- {r.se:.2g} | [{r.ci_low:.4g}, "
                     f"{r.ci_high:.4g}] ({100 * r.percentile:.0f} %) | [{r.syst_low:.4g}, "
                     f"{r.syst_high:.4g}] ({ends}) | {r.paper_value:g} +- {r.paper_error:g} | "
                     f"{r.n_sigma:.1f} | {r.verdict} |")
    left = sorted(set(c["points_left_out"]))
    notes = sorted({n for n in c["notes"].astype(object).fillna("") if n}) or "none"
    least = MIN_INCLUDED[read(tables, "provenance.json")["config"]["fit"]["point_weights"]]
    why = "no included run" if least == 1 else f"fewer than {least} included runs"
    lines.append("")
    lines.append(f"Points in the fit range left out ({why}): {left}; notes: {notes}")
    return "\n".join(lines)


def sensitivity(tables):
    s = read(tables, "sensitivity.csv")
    lines = ["| variant | kind | " + " | ".join(CONSTANTS) + " |",
             "|---" * (len(CONSTANTS) + 2) + "|"]
    for r in s.itertuples():
        lines.append(f"| {r.variant} | {r.kind} | "
                     + " | ".join(f"{getattr(r, k):.3g}" for k in CONSTANTS) + " |")
    return "\n".join(lines)


def convergence(tables):
    c = read(tables, "convergence.csv")
    summary = c.groupby(["form", "level"]).agg(chi2=("chi2", "first"), dof=("dof", "first"),
                                                p=("p_value", "first"),
                                                points=("point_on_plateau", "sum"),
                                                n=("point_on_plateau", "size"),
                                                forms=("forms_z", lambda z: (z.abs() <= 3).sum()),
                                                max_forms=("forms_z", lambda z: z.abs().max()))
    lines = ["| form | level | chi2 / dof vs plateau | p | points within 3 sigma of the plateau | "
             "points where the two forms agree (3 sigma) |", "|---|---|---|---|---|---|"]
    for (form, level), r in summary.iterrows():
        forms = f"{r.forms:.0f} of {r.n:.0f}" if r.max_forms == r.max_forms else "-"
        lines.append(f"| {form} | {level:g} | {r.chi2:.1f} / {r.dof:.0f} | {r.p:.2g} | "
                     f"{r.points:.0f} of {r.n:.0f} | {forms} |")
    pts = c[c["form"] != "deterministic"].groupby(["eps", "gamma"])[["reference",
                                                                      "reference_sem"]].first()
    det = c[c["form"] == "deterministic"].set_index(["eps", "gamma"])
    lines += ["", "| eps | Gamma | plateau | deterministic | shift |", "|---|---|---|---|---|"]
    for (eps, gamma), r in pts.iterrows():
        d = det.loc[(eps, gamma)]
        lines.append(f"| {eps:g} | {gamma:g} | {r.reference:.4g} +- {r.reference_sem:.2g} | "
                     f"{d.H:.4g} | {100 * d.rel_shift:+.1f} % |")
    return "\n".join(lines)


def deterministic(tables):
    d = read(tables, "deterministic_cycles.csv")
    d = d[d["share_sticking_cycle"] > 0]
    g = d.groupby("eps").agg(points=("gamma", "count"),
                             cycle_periods=("median_cycle_periods", "median"),
                             max_cycle=("median_cycle_periods", "max"),
                             median_shift=("rel_shift", lambda x: x.abs().median()),
                             beyond_2sigma=("shift_sigmas", lambda x: int((x.abs() > 2).sum())))
    lines = ["| eps | points with sticking cycles | median cycle (periods) | longest | "
             "median abs shift | shifts > 2 sigma |", "|---|---|---|---|---|---|"]
    for eps, r in g.iterrows():
        lines.append(f"| {eps:g} | {int(r.points)} | {r.cycle_periods:.0f} | {r.max_cycle:.0f} | "
                     f"{100 * r.median_shift:.1f} % | {int(r.beyond_2sigma)} |")
    return "\n".join(lines)


def precision(tables, config):
    lo, hi = config["fit"]["gamma_range"]
    p = read(tables, "points_free.csv")
    p = p[(p["gamma"] >= lo - 1e-9) & (p["gamma"] <= hi + 1e-9)]
    p = p[p["n_seeds"] > 1].assign(rel=lambda x: x["sem"] / x["H"])
    target = config["simulation"]["target_rel_se"]
    bad = p[p["rel"] > target]
    out = [f"{len(p)} Fig. 1 points in [{lo}, {hi}] with >= 2 runs; median relative error "
           f"{100 * p['rel'].median():.2f} %; {len(p) - len(bad)} at or below "
           f"{100 * target:g} %" + (". Above it:" if len(bad) else ".")]
    out += [f"- eps {r.eps:g}, Gamma {r.gamma:g}: {100 * r.rel:.2f} % ({r.n_seeds} runs, "
            f"chaotic share {r.share_chaotic:.2f})" for r in bad.itertuples()]
    return "\n".join(out)


def claims(tables):
    c = read(tables, "claims.csv")
    lines = ["| the paper says | our test | what we find | verdict |", "|---|---|---|---|"]
    lines += [f"| {cell(r.claim)} | {cell(r.test)} | {cell(r.value)} | {cell(r.verdict)} |"
              for r in c.itertuples()]
    b = read(tables, "b_nu_c.csv")
    lines += ["", "| nu_c / nu | b (95 % interval) | a | Gamma_s | a with b = b0 | "
              "z of b vs nu_c = 0 | max residual of Eq. (3) |", "|---|---|---|---|---|---|---|"]
    for r in b.itertuples():
        lines.append(f"| {r.nu_c:g} | {r.b:.2f} [{r.b_ci_low:.2f}, {r.b_ci_high:.2f}] | "
                     f"{r.a:.3f} [{r.a_ci_low:.3f}, {r.a_ci_high:.3f}] | {r.gamma_s:.3f} | "
                     f"{r.a_b0:.3f} | {r.z_b_vs_nu_c0:.1f} | {100 * r.max_rel_residual:.1f} % |")
    cl = read(tables, "limit_constants.csv")
    lines += ["", "| quantity | nu_c -> oo (Markov chain) | simulation, largest nu_c | "
              "random-phase estimate | paper |", "|---|---|---|---|---|"]
    for r in cl.itertuples():
        sim = (f"{r.simulation:.3f} [{r.sim_ci_low:.3f}, {r.sim_ci_high:.3f}]"
               if r.simulation == r.simulation else "-")
        rp = f"{r.random_phase:.3f}" if r.random_phase == r.random_phase else "-"
        lines.append(f"| {r.quantity} | {r.limit:.3f} | {sim} | {rp} | "
                     f"{r.paper_value:g} +- {r.paper_error:g} |")
    lines.append(f"\nEq. (3) fits the limit to {100 * cl['limit_max_rel_residual'].iloc[0]:.1f} "
                 f"% (largest residual); b0 = {cl['b0'].iloc[0]:.3f}.")
    comp = read(tables, "limit_comparison.csv")
    plat = read(tables, "limit_plateau.csv")
    nus = sorted(comp["nu_c"].unique())
    lines += ["", "Per eps and nu_c: <H_b> / limit - 1, inverse-variance mean over Gamma, and "
              "the smaller p-value of the two tests (chi^2 and mean shift).", "",
              "| eps | plateau from nu_c / nu = | " + " | ".join(
        f"nu_c = {n:g}" for n in nus) + " |",
        "|---" * (len(nus) + 2) + "|"]
    for eps in sorted(comp["eps"].unique()):
        cells = []
        for n in nus:
            q = plat[(plat["eps"] == eps) & (plat["nu_c"] == n)].iloc[0]
            cells.append(f"{100 * q.mean_rel_diff:+.1f} +- {100 * q.se_mean_rel_diff:.1f} %, "
                         f"{min(q.p_value, q.p_mean):.2g}")
        start = plat[plat["eps"] == eps]["plateau_nu_c"].iloc[0]
        lines.append(f"| {eps:g} | {start:g} | " + " | ".join(cells) + " |")
    lines += ["", "| nu_c / nu | plate collisions per period: simulation / limit - 1, mean | "
              "max abs over the points | mean x nu_c / nu |", "|---|---|---|---|"]
    for n in nus:
        q = comp[comp["nu_c"] == n]["rate_rel_diff"]
        lines.append(f"| {n:g} | {100 * q.mean():+.1f} % | {100 * q.abs().max():.1f} % | "
                     f"{q.mean() * n:.3g} |")
    return "\n".join(lines)


def thresholds(tables):
    t = read(tables, "orbit_thresholds.csv")
    r0 = t.iloc[0]
    lines = [f"| threshold | paper's Gamma | orbit bound | eps it implies | bound at eps = "
             f"{r0.eps_config:g} | bound at eps = {r0.eps_best:g} |", "|---|---|---|---|---|---|"]
    for r in t.itertuples():
        mark = lambda ok: " (reproduced)" if ok else ""  # noqa: E731
        lines.append(f"| {r.threshold} ({r.direction}) | {r.paper_gamma:g} | k = {r.k}, "
                     f"{r.bound} | {r.implied_eps:.3f} | {r.bound_at_eps_config:.3f}"
                     f"{mark(r.reproduced_at_eps_config)} | {r.bound_at_eps_best:.3f}"
                     f"{mark(r.reproduced_at_eps_best)} |")
    lines.append(f"\nWithin {r0.tolerance:g} in Gamma: {int(t['reproduced_at_eps_config'].sum())}"
                 f" of 4 at eps = {r0.eps_config:g}, {r0.n_reproduced_at_eps_best} of 4 at "
                 f"eps = {r0.eps_best:g} (the most any eps reproduces).")
    return "\n".join(lines)


def when(x):
    """A threshold read off a ramp: 'never' where the ramp did not cross it (NaN)."""
    return "never" if x != x else f"{x:g}"


def ramp_thresholds(tables):
    default = read(tables, "experiment_thresholds.csv", comment="#")
    if not (Path(tables) / "experiment_thresholds_threshold_eps.csv").exists():
        return "(no threshold variant in this run)"
    variant = read(tables, "experiment_thresholds_threshold_eps.csv",
                   comment="#").set_index("transition")
    orbit = read(tables, "orbit_thresholds.csv").set_index("threshold")
    e0, e1 = orbit["eps_config"].iloc[0], orbit["eps_best"].iloc[0]
    lines = [f"| threshold | paper | ramp at eps = {e0:g} | orbit bound at {e0:g} | "
             f"ramp at eps = {e1:g} | orbit bound at {e1:g} |", "|---|---|---|---|---|---|"]

    for r in default.itertuples():
        o = orbit.loc[r.transition]
        lines.append(f"| {r.transition} ({r.direction}) | {r.paper_gamma:g} | "
                     f"{when(r.observed_gamma)} | {o.bound_at_eps_config:.3f} | "
                     f"{when(variant.loc[r.transition, 'observed_gamma'])} | "
                     f"{o.bound_at_eps_best:.3f} |")
    return "\n".join(lines)


def experiment(tables):
    e = read(tables, "experiment_energy.parquet")
    out = [f"{int(e['n_matched'].sum()):,} of {int(e['n_true'].sum()):,} true collisions "
           f"detected, {int(e['n_false'].sum())} false; misses: "
           f"{int(e['missed_close'].sum())} closer than the dead time, "
           f"{int(e['missed_weak'].sum())} below the threshold, "
           f"{int(e['missed_other'].sum())} other; timing jitter (rms over settings) "
           f"{1e6 * (e['timing_error_std_s'] ** 2).mean() ** 0.5:.2f} us."]
    for g in (3.0, 2.0, 1.5, 1.2, 1.0, 0.3):
        r = e[(e["gamma"].round(6) == g) & (e["direction"] == "down")]
        if len(r):
            r = r.iloc[0]
            out.append(f"- Gamma {g:g} (down, {r.true_attractor}): bias of Eq. (5) "
                       f"{100 * r.bias_eq5:+.2f} %, with the plate position "
                       f"{100 * r.bias_plate:+.2f} %")
    q = e["quality"].value_counts()
    out.append(f"- quality: {q.get('ok', 0)} of {len(e)} ok; warnings: "
               + "; ".join(f"Gamma {r.gamma:g} {r.direction}: {r.quality}"
                           for r in e[e["quality"] != "ok"].itertuples()))
    out.append(f"- calibrated ringing {e['ring_frequency'].min():.0f}-"
               f"{e['ring_frequency'].max():.0f} Hz, {1e3 * e['ring_decay'].min():.4f}-"
               f"{1e3 * e['ring_decay'].max():.4f} ms; efficiency at the median amplitude "
               f"min {e['detection_efficiency'].min():.3f}; false rate max "
               f"{e['false_rate'].max():.3g}")
    warn = e[e["quality"] != "ok"]
    if len(warn):
        dev = (warn["mean_E_eq5_corrected_u"] / warn["mean_E_eq5_true_times_u"] - 1).abs().max()
        out.append(f"- settings that warn: \\<E> with the collisions put back within {dev:.1g} "
                   "(relative) of Eq. (5) on the true times")
    return "\n".join(out)


LABELS = {"a0": "a0, Eq. (3)", "b": "b, Eq. (3)", "Gamma_s0": "Gamma_s0, Eq. (3)",
          "nu_c_star_prefactor": "nu_c* prefactor, Eq. (7)",
          "nu_c_star_exponent": "nu_c* exponent, Eq. (7)", "a_star": "a*, Eq. (8)"}
SWEEPS = (("free", "at nu_c = 0"), ("collisions", "with bead-bead events"),
          ("limit", "at large nu_c"), ("deterministic", "with the paper's deterministic release"))


def provenance(tables):
    prov = read(tables, "provenance.json")
    full = prov.get("full_configuration")
    return (f"Run: config hash {prov['config_hash']}, package "
            f"{prov.get('bouncing_bead_version', '?')}"
            + ("" if full is None else f", full configuration: {str(full).lower()}")
            + "; the commit that made it, and each table's SHA-256, are in "
              "[tables/provenance.json](tables/provenance.json).")


def runs(tables):
    """How many runs of each sweep, and the replicates per point (runs.csv, made by --update
    from the run's simulations.parquet)."""
    r = read(tables, "runs.csv").set_index("sweep")
    parts = [f"{r.loc[k, 'runs']} runs {what}" if i == 0 else f"{r.loc[k, 'runs']} {what}"
             for i, (k, what) in enumerate((k, w) for k, w in SWEEPS if k in r.index)]
    n = int(r["replicates"].max())
    conv = read(tables, "convergence.csv")
    return (", ".join(parts) + f", {n} initial conditions per point; the convergence study "
            f"{int(conv['n'].sum())} runs.")


def readme_constants(tables):
    c = read(tables, "constants.csv", keep_default_na=False, na_values=["", "nan", "NaN"])
    lines = ["| constant | paper | ours +- stat. | syst. range | n_sigma (stat.) | verdict |",
             "|---|---|---|---|---|---|"]
    for r in c.itertuples():
        lines.append(f"| {LABELS.get(r.constant, r.constant)} | {r.paper_value:g} +- "
                     f"{r.paper_error:g} | {r.value:.4g} +- {r.se:.2g} | [{r.syst_low:.4g}, "
                     f"{r.syst_high:.4g}] | {r.n_sigma:.1f} | {r.verdict} |")
    return "\n".join(lines)


def _verdicts(c, names):
    """'a0 agrees; b and Gamma_s0 agree within systematics' from the constants' verdicts
    (``names``: constant -> the name to print)."""
    groups = {}
    for name, shown in names.items():
        groups.setdefault(c.loc[name, "verdict"], []).append(shown)
    out = []
    for verdict, members in groups.items():
        who = members[0] if len(members) == 1 else ", ".join(members[:-1]) + " and " + members[-1]
        verb = verdict if len(members) == 1 else verdict.replace("agrees", "agree").replace(
            "disagrees", "disagree")
        out.append(f"{who} {verb}")
    return "; ".join(out)


def gamma_s_per_eps(lines, paper=0.85, near=0.05):
    """Gamma_s per eps of the nu_c = 0 lines: the eps within ``near`` of the paper's value as
    one range, the others one by one (with their error where it is at least 0.05)."""
    close = lines[(lines["gamma_s"] - paper).abs() <= near]
    parts = []
    if len(close):
        low, high = f"{close['gamma_s'].min():.2f}", f"{close['gamma_s'].max():.2f}"
        parts.append((low if low == high else f"{low}-{high}") + " at eps = "
                     + ", ".join(f"{e:g}" for e in close["eps"]))
    for r in lines.drop(close.index).sort_values("eps", ascending=False).itertuples():
        err = f" +- {r.se_gamma_s:.2f}" if r.se_gamma_s >= 0.05 else ""
        parts.append(f"{r.gamma_s:.2f}{err} at {r.eps:g}")
    return "Gamma_s = " + "; ".join(parts)


def readme_claims(tables):
    c = read(tables, "constants.csv").set_index("constant")
    cfg = read(tables, "provenance.json")["config"]
    lo, hi = cfg["fit"]["gamma_range"]
    lines_free = read(tables, "lines_free.csv")
    lines_free = lines_free[lines_free["nu_c"] == 0]
    claims_t = read(tables, "claims.csv")
    orbit = read(tables, "orbit_thresholds.csv")
    variants = read(tables, "model_variants.csv")
    energy = read(tables, "experiment_energy.parquet")
    v = c["value"]
    rows = [
        ("Eq. (3) describes the chaotic bead's <H_b> with a0 = 3.8, b = 4.45, Gamma_s0 = 0.85",
         f"a0 = {v['a0']:.3g}, b = {v['b']:.3g}, Gamma_s0 = {v['Gamma_s0']:.3g}, fitted on "
         f"Gamma in [{lo}, {hi}]",
         _verdicts(c, {"a0": "a0", "b": "b", "Gamma_s0": "Gamma_s0"})),
        ("one Gamma_s0 for every eps", gamma_s_per_eps(lines_free),
         "holds" if ((lines_free["gamma_s"] - 0.85).abs() <= 0.05).all()
         else "depends on eps at low eps"),
        ("Eq. (7): Gamma_s = Gamma_s0 exp(-nu_c / nu_c*)",
         "Gamma_s / Gamma_s0 of every eps collapses on the exponential (Fig. gamma_s_nu_c)",
         "holds"),
        ("nu_c* = 1.4 (1-eps)^1.5 nu",
         f"nu_c* = {v['nu_c_star_prefactor']:.2g} (1-eps)^{v['nu_c_star_exponent']:.3g} nu",
         _verdicts(c, {"nu_c_star_prefactor": "prefactor", "nu_c_star_exponent": "exponent"})),
    ]
    rows += [(r.claim, r.value, r.verdict) for r in claims_t.itertuples()]
    o = orbit.iloc[0]
    at_config = orbit[orbit["reproduced_at_eps_config"]]["threshold"].tolist()
    best = variants["n_reproduced"].max()
    rows.append(("Fig. 3: locks on k = 2 at Gamma ~ 1.5, holds k = 2 down to 0.7, sticks at 0.2, "
                 "leaves k = 1 at 1.07",
                 f"orbit bounds at eps = {o.eps_config:g} reproduce {len(at_config)} of 4 "
                 f"({', '.join(at_config)}); at most {o.n_reproduced_at_eps_best} at any eps; "
                 f"at most {best} of 4 over {len(variants)} model variants "
                 f"({int((variants['n_reproduced'] == best).sum())} of them)",
                 "holds" if len(at_config) == 4 else f"{len(at_config)} of 4 reproduced"))
    found, verdict = eq5_summary(energy)
    rows.append(("Eq. (5): \\<E> from the collision times", found, verdict))
    out = ["| the paper says | what we find | verdict |", "|---|---|---|"]
    out += [f"| {cell(a)} | {cell(b)} | {cell(verdict)} |" for a, b, verdict in rows]
    return "\n".join(out)


#: A bias of Eq. (5) beyond which it is said to fail on a setting of the synthetic experiment.
EQ5_FAILS = 0.05
ATTRACTOR_WORDS = {"chaotic": "chaotic", "sticking_cycle": "sticking cycles",
                   "k1": "the k = 1 orbits", "other_periodic": "other periodic orbits"}


def orbit_groups(energy):
    """Masks of the settings of the experiment's energy table by what the bead settles on
    apart from chaos: a sticking cycle, the k = 1 orbit, another periodic orbit."""
    on_orbit = energy["true_attractor"] == "periodic"
    return {"sticking_cycle": energy["true_attractor"] == "sticking_cycle",
            "k1": on_orbit & (energy["true_orbit_k"] == 1),
            "other_periodic": on_orbit & (energy["true_orbit_k"] != 1)}


def eq5_summary(energy, fails=EQ5_FAILS):
    """What Eq. (5) gives on the synthetic experiment (both ramps), and a verdict that says
    where it holds and where not: the chaotic settings above the last one where its bias
    passes ``fails`` and their largest bias, then each failing setting with its bias, then
    the sticking cycles, the k = 1 orbits and the other periodic orbits, apart (settings where
    the bead is stuck, with no collision to time, are left out)."""
    e = energy[energy["true_attractor"] != "stuck"]
    chaotic = e[e["true_attractor"] == "chaotic"]
    bad = chaotic[chaotic["bias_eq5"].abs() > fails]
    good = chaotic[chaotic["gamma"] > bad["gamma"].max()] if len(bad) else chaotic
    parts, verdict = [], "not tested (no chaotic setting)"
    if len(good):
        worst = 100 * good["bias_eq5"].abs().max()
        parts.append(f"chaotic, Gamma >= {good['gamma'].min():g} ({len(good)} settings): "
                     f"within {worst:.1f} %")
        verdict = f"holds within {worst:.1f} % for Gamma >= {good['gamma'].min():g}"
    if len(bad):
        each = bad.groupby("gamma")["bias_eq5"].agg(["min", "max"])
        cells = [f"{100 * r['min']:+.1f} % at Gamma = {g:g}" if abs(r["max"] - r["min"]) < 5e-4
                 else f"{100 * r['min']:+.1f} % to {100 * r['max']:+.1f} % at Gamma = {g:g}"
                 for g, r in each.iterrows()]
        parts.append("chaotic below it: " + ", ".join(cells))
        verdict += "; fails below it, where the bead is still chaotic"
    groups = orbit_groups(e)
    for kind, sel in groups.items():
        g = e[sel]
        if len(g):
            periods = "" if kind != "other_periodic" else (
                f", {g['true_period'].min()}-{g['true_period'].max()} periods"
                if g["true_period"].nunique() > 1 else f", {g['true_period'].iloc[0]} periods")
            parts.append(f"{ATTRACTOR_WORDS[kind]} (Gamma {g['gamma'].min():g}-"
                         f"{g['gamma'].max():g}{periods}): {100 * g['bias_eq5'].min():+.1f} % "
                         f"to {100 * g['bias_eq5'].max():+.1f} %")
            verdict += f"; fails on {ATTRACTOR_WORDS[kind]}"
    periodic = e[groups["k1"] | groups["other_periodic"]]
    if len(periodic):
        parts.append(f"on the periodic orbits the estimator that keeps the plate position is "
                     f"within {100 * periodic['bias_plate'].abs().max():.2f} %")
    return "bias of Eq. (5) on the synthetic ramps: " + "; ".join(parts), verdict


def per_eps(tables):
    """Gamma_s of the nu_c = 0 line per eps, and nu_c* per eps."""
    lines = read(tables, "lines_free.csv")
    lines = lines[lines["nu_c"] == 0]
    out = ["| eps | Gamma_s (nu_c = 0 line) | slope a |", "|---|---|---|"]
    for r in lines.sort_values("eps").itertuples():
        a = f"{r.alpha:.3g}" if r.alpha == r.alpha else "-"
        out.append(f"| {r.eps:g} | {r.gamma_s:.2f} +- {r.se_gamma_s:.2f} | {a} |")
    n = read(tables, "nu_c_star.csv").sort_values("eps")
    out += ["", "nu_c* per eps (times nu): " + ", ".join(
        f"{r.nu_c_star:.2f} at eps = {r.eps:g}" for r in n.itertuples())
        + "; Gamma_s0 per eps (Eq. 7): " + ", ".join(
        f"{r.gamma_s0:.3g} at {r.eps:g}" for r in n.itertuples())]
    return "\n".join(out)


def deterministic_shift(tables, threshold=0.05):
    """How far the deterministic release's <H_b> is from the regularised one's, per point."""
    d = read(tables, "deterministic_cycles.csv").dropna(subset=["rel_shift"])
    worst = d.loc[d["rel_shift"].abs().idxmax()]
    high = d[d["gamma"] >= 1.5 - 1e-9]["rel_shift"].abs().median()
    return (f"<H_b> of the deterministic release differs from the regularised one by more than "
            f"{100 * threshold:g} % at {int((d['rel_shift'].abs() > threshold).sum())} of "
            f"{len(d)} points, by up to {100 * worst.rel_shift:+.0f} % (eps = {worst.eps:.2f}, "
            f"Gamma = {worst.gamma:g}), with a median of {100 * high:.1f} % for Gamma >= 1.5.")


def random_phase(tables):
    """The nu_c -> oo Markov chain against the random-phase estimate, per eps."""
    r = read(tables, "renewal_limit.csv").assign(
        rel=lambda x: x["mean_H"] / x["random_phase_H"] - 1)
    parts = [f"{100 * g['rel'].min():.1f}-{100 * g['rel'].max():.1f} % at eps = {eps:g}"
             for eps, g in r.groupby("eps")]
    return (f"The chain is above the random-phase estimate by {'; '.join(parts)} (Gamma in "
            f"[{r['gamma'].min():g}, {r['gamma'].max():g}]); {len(r)} points.")


def _candidate(r):
    if r.family == "sinusoid":
        return f"sinusoid, eps = {r.eps:g}"
    parts = []
    if r.harmonic > 0:
        parts.append(f"harmonic {r.harmonic:.0f} of {100 * r.amplitude:g} %, phase "
                     f"{r.phase:.3f}")
    if r.law == "viscoelastic":
        parts.append(f"viscoelastic eps_ref = {r.eps_ref:g} (gamma1 = {r.gamma1_si:.3f} "
                     f"(s/m)^(1/5), eps = {r.eps_at_k2_speed:.3f} at the k = 2 speed)")
    else:
        parts.append(f"eps = {r.eps:g}")
    return f"{r.family}: " + ", ".join(parts)


def model_variants(tables, per_family=3):
    m = read(tables, "model_variants.csv")
    counts = m["n_reproduced"].value_counts().sort_index(ascending=False)
    best = m[m["n_reproduced"] == m["n_reproduced"].max()]
    out = ["| candidate | lock_k2 (1.5) | lock_k1 (0.7) | stick (0.2) | leave_k1 (1.07) | "
           "reproduced |", "|---|---|---|---|---|---|"]
    shown = pd.concat([m[m["family"] == "sinusoid"],
                       *(m[m["family"] == f].sort_values("n_reproduced", ascending=False,
                                                         kind="stable").head(per_family)
                         for f in ("harmonic", "both")),
                       m[m["family"] == "viscoelastic"]])
    for r in shown.itertuples():
        why = f" ({', '.join(str(r.reproduced).split())})" if r.n_reproduced else ""
        out.append(f"| {_candidate(r)} | {r.lock_k2:.3f} | {r.lock_k1:.3f} | {r.stick:.3f} | "
                   f"{r.leave_k1:.3f} | {r.n_reproduced}{why} |")
    out += ["", f"Over all {len(m)} candidates: " + ", ".join(
        f"{n} reproduce {k}" for k, n in counts.items())
        + f"; grazing on a stable piece: {int(m['grazing_k1'].sum() + m['grazing_k2'].sum())}; "
        f"true peak acceleration of the {int((m['n_reproduced'] == m['n_reproduced'].max()).sum())}"
        f" that reproduce the most: {best['peak_acceleration_ratio'].min():.2f}-"
        f"{best['peak_acceleration_ratio'].max():.2f} Gamma."]
    return "\n".join(out)


def model_ramp(tables):
    r = read(tables, "model_ramp.csv")

    out = [f"Candidate: {r['candidate'].iloc[0]}", "",
           "| transition | paper | orbit bound | ramp (setting before) |", "|---|---|---|---|"]
    for q in r.itertuples():
        before = "" if q.previous_gamma != q.previous_gamma else f" ({q.previous_gamma:g})"
        out.append(f"| {q.transition} ({q.direction}) | {q.paper_gamma:.2f} | "
                   f"{q.orbit_bound:.3f} | {when(q.observed_gamma)}{before} |")
    return "\n".join(out)


# --- The pages: generated blocks and bound numbers ------------------------------------------
#
# A page holds two kinds of generated text, both kept by this tool:
#
#   <!--table NAME-->            a whole block, written by the function BLOCKS[NAME]
#   ...
#   <!--/table-->
#
#   <!--v TABLE; QUERY; EXPR; FORMAT-->TEXT<!--/v-->
#                                one number inside a sentence: the rows of TABLE that QUERY
#                                selects (DataFrame.query; empty: all rows), EXPR evaluated over
#                                their columns (pandas Series; min, max, mean, median, abs, len,
#                                first, np; ``config``, the run's config, here and in QUERY
#                                as ``@config``), formatted by FORMAT (a format spec; empty: g)
#
# Both read the committed tables of docs/tables/ (copies of the full run's), so that a test can
# hold every page to them without a run; --update copies the tables from a run and rewrites the
# blocks and the numbers, --check says what differs. Any other decimal number or percentage in
# the prose of a page is refused by --check: a number in a sentence is bound, or it goes.

ROOT = Path(__file__).resolve().parents[1]
COMMITTED = ROOT / "docs" / "tables"
#: The pages this tool keeps, relative to the repository root.
PAGE_GLOBS = ("README.md", "docs/*.md")
#: The largest table that may be committed (the pages quote summaries, not the run's rows).
MAX_TABLE_BYTES = 200_000
#: Tables made here from a run's larger ones, for the pages that need only a summary.
DERIVED = ("runs.csv", "impacts.csv")
#: The columns of impact_statistics.csv that impacts.csv keeps (its rows: the free sweep's, and
#: every sweep's at the Gamma of config impacts.gamma).
IMPACT_COLUMNS = ("sweep", "eps", "nu_c", "gamma", "n_runs", "n_impacts", "resultant",
                  "resultant_se", "mean_cos", "mean_velocity", "mean_velocity_se",
                  "velocity_corr1", "velocity_corr1_se", "rho1_clean", "rho1_clean_se",
                  "clean_fraction", "decay_rate", "decay_rate_se", "decay_curvature", "decay_p",
                  "decay_ratio", "limit_resultant", "limit_mean_cos", "limit_mean_velocity",
                  "limit_velocity_corr1", "flux_map_rho1", "flux_map_decay_rate")
#: Tables that no workflow run writes: measured by a benchmark (``benchmarks/bench_workflow.py
#: --runs 3 --costs docs/tables/run_costs.csv``, ``benchmarks/bench_tests.py --costs
#: docs/tables/test_costs.csv``) and kept by --update as they are.
MEASURED = ("run_costs.csv", "test_costs.csv")

VALUE = re.compile(r"<!--v (?P<spec>.*?)-->(?P<text>.*?)<!--/v-->", re.S)
BLOCK = re.compile(r"<!--table (?P<name>[\w-]+)-->\n(?P<body>.*?)\n?<!--/table-->", re.S)
FENCE = re.compile(r"^ {0,3}(```|~~~)")
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
COMMENT = re.compile(r"<!--.*?-->", re.S)
LINK_TARGET = re.compile(r"\]\([^)]*\)")
#: What the check calls a number of a sentence: a decimal, a percentage, a number written with
#: thousands separators, or one in scientific notation (a version such as 1.2.3 is not one).
NUMBER = re.compile(r"(?<![\w.])[-+−]?(?:\d+(?:\.\d+)?\s?%|\d+\.\d+(?![\w.]|\.\d)"
                    r"|\d{1,3}(?:,\d{3})+(?!\d)|\d+(?:\.\d+)?e[-+]?\d+)")

class PageError(Exception):
    """A marker of a page that cannot be evaluated (its text says which and why)."""


def _mean(x):
    return x.mean()


def _median(x):
    return x.median()


def _first(x):
    return x.iloc[0]


def value_of(tables, spec):
    """The text of one ``<!--v ...-->`` marker: evaluated from the committed tables."""
    parts = [p.strip() for p in spec.split(";")]
    if len(parts) == 3:
        parts.append("")
    if len(parts) != 4 or not parts[0] or not parts[2]:
        raise PageError(f"'{spec}': a marker is 'TABLE; QUERY; EXPR; FORMAT' (FORMAT optional)")
    name, query, expr, fmt = parts
    data = read(tables, name)
    names = {"np": np, "mean": _mean, "median": _median, "first": _first, "abs": abs,
             "min": min, "max": max, "len": len, "sum": sum, "round": round}
    if isinstance(data, dict):
        if query:
            raise PageError(f"'{spec}': {name} is JSON: it takes no QUERY")
        scope = dict(data)
    else:
        provenance = Path(tables) / "provenance.json"
        config = read(tables, "provenance.json").get("config", {}) if provenance.exists() else {}
        try:
            rows = data.query(query, local_dict={"config": config}) if query else data
        except Exception as e:  # noqa: BLE001 (named with the marker)
            raise PageError(f"'{spec}': the query fails: {type(e).__name__}: {e}") from None
        if rows.empty:
            raise PageError(f"'{spec}': the query selects no row of {name}")
        scope = {c: rows[c] for c in rows.columns if isinstance(c, str)}
        scope.update(rows=rows, config=config)
    try:
        out = eval(expr, {"__builtins__": {}, **names}, scope)  # noqa: S307 (the pages' own text)
    except Exception as e:  # noqa: BLE001 (named with the marker)
        raise PageError(f"'{spec}': {type(e).__name__}: {e}") from None
    if isinstance(out, pd.Series | pd.DataFrame | np.ndarray):
        if np.size(out) != 1:
            raise PageError(f"'{spec}': gives {np.size(out)} values; narrow the QUERY or "
                            f"aggregate (min, max, mean, first)")
        out = np.asarray(out).ravel()[0]
    if isinstance(out, np.generic):
        out = out.item()
    try:
        text = format(out, fmt) if fmt else (format(out, "g") if isinstance(out, float)
                                            else str(out))
    except (ValueError, TypeError) as e:
        raise PageError(f"'{spec}': format '{fmt}' does not apply to {out!r}: {e}") from None
    return text.replace("-", "−") if fmt.startswith("+") and text.startswith("-") else text


#: The tables' words for the physical symbols (as the analysis writes them) and how a page
#: shows them; a code name (gamma_s_nu_c, release_noise) is a single word and stays as it is.
SYMBOLS = [(r"\bnu_c_star_prefactor\b", "ν_c* prefactor"),
           (r"\bnu_c_star_exponent\b", "ν_c* exponent"), (r"\\?<H_b>", "⟨H_b⟩"),
           (r"\\?<E>", "⟨E⟩"), (r"\bGamma_s0\b", "Γ_s⁰"),
           (r"\bGamma_s\b", "Γ_s"), (r"\bGamma_k\b", "Γ_k"), (r"\bGamma\b", "Γ"),
           (r"\bnu_c\*", "ν_c*"), (r"\bnu_c\b", "ν_c"), (r"\bnu\b", "ν"), (r"\beps\b", "ε"),
           (r"\ba0\b", "a⁰"), (r"\bb0\b", "b⁰"), (r"\ba_star\b", "a*"), (r"\+-", "±"),
           (r">>", "≫"), (r"<=", "≤"), (r">=", "≥"), (r"\bchi2\b", "χ²"),
           (r"\bn_sigma\b", "n_σ"), (r"-> oo", "→ ∞")]


def symbols(text):
    """A block's text with the tables' ASCII names of the physical symbols shown as symbols."""
    for pattern, shown in SYMBOLS:
        text = re.sub(pattern, shown, text)
    return text


def block_of(tables, name):
    if name not in BLOCKS:
        raise PageError(f"<!--table {name}-->: no such block; blocks: {', '.join(BLOCKS)}")
    return symbols(BLOCKS[name](tables))


#: Code that shows a marker (a fenced block or a code span holding ``<!--``): left as it is.
SHOWN_MARKER = re.compile(r"^ {0,3}```.*?^ {0,3}```|(`+)[^`\n]*?<!--.*?\1", re.S | re.M)


def render(text, tables):
    """``text`` with every block and bound number made anew from ``tables`` (markers shown in
    code, as examples, are left as they are)."""
    shown = []

    def keep(m):
        if "<!--" not in m.group(0):
            return m.group(0)
        shown.append(m.group(0))
        return f"\x00{len(shown) - 1}\x00"

    text = SHOWN_MARKER.sub(keep, text)
    text = BLOCK.sub(lambda m: f"<!--table {m['name']}-->\n{block_of(tables, m['name'])}\n"
                               f"<!--/table-->", text)
    text = VALUE.sub(lambda m: f"<!--v {m['spec']}-->{value_of(tables, m['spec'])}<!--/v-->",
                     text)
    return re.sub("\x00(\\d+)\x00", lambda m: shown[int(m.group(1))], text)


def unbound_numbers(text):
    """(line number, number) of every number in the prose of ``text`` that no marker binds:
    outside fenced code, code spans, HTML comments, link targets, blocks and markers."""
    text = BLOCK.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    text = VALUE.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    text = COMMENT.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    found, fence = [], None
    for number, line in enumerate(text.splitlines(), 1):
        match = FENCE.match(line)
        if fence is None and match:
            fence = match.group(1)
            continue
        if fence is not None:
            if line.strip().startswith(fence):
                fence = None
            continue
        line = LINK_TARGET.sub("]()", CODE_SPAN.sub("", line))
        found += [(number, m.group(0)) for m in NUMBER.finditer(line)]
    return found


def pages(root=ROOT):
    return sorted(p for g in PAGE_GLOBS for p in Path(root).glob(g))


def check(root=ROOT, tables=None):
    """Every problem of the pages against the committed tables, as messages (none: all hold)."""
    tables = Path(tables) if tables else Path(root) / "docs" / "tables"
    problems = []
    for page in pages(root):
        where = page.relative_to(root)
        text = page.read_text(encoding="utf-8")
        problems += [f"{where}:{n}: '{x}' is a number no table binds (bind it with "
                     f"<!--v TABLE; QUERY; EXPR; FORMAT-->, or drop it)"
                     for n, x in unbound_numbers(text)]
        try:
            made = render(text, tables)
        except (PageError, MissingTable) as e:
            problems.append(f"{where}: {e}")
            continue
        if made != text:
            old, new = text.splitlines(), made.splitlines()
            line = next((i for i, (a, b) in enumerate(zip(old, new, strict=False), 1)
                         if a != b), min(len(old), len(new)) + 1)
            shown = new[line - 1] if line <= len(new) else "(end of page)"
            problems.append(f"{where}:{line}: differs from the committed tables; made anew it "
                            f"reads: {shown.strip()[:200]}")
    return problems


def derive(run_tables, out):
    """The summary tables made here from a run's larger ones (``DERIVED``)."""
    s = read(run_tables, "simulations.parquet", columns=["sweep", "replicate"])
    runs = s.groupby("sweep").agg(runs=("replicate", "size"),
                                  replicates=("replicate", "nunique")).reset_index()
    order = {k: i for i, (k, _) in enumerate(SWEEPS)}
    runs = runs.sort_values("sweep", key=lambda x: x.map(order).fillna(len(order)))
    runs.to_csv(out / "runs.csv", index=False)
    if (Path(run_tables) / "impact_statistics.csv").exists():
        imp = read(run_tables, "impact_statistics.csv")
        gamma = read(run_tables, "provenance.json")["config"]["impacts"]["gamma"]
        keep = (imp["sweep"] == "free") | np.isclose(imp["gamma"], gamma)
        imp.loc[keep, list(IMPACT_COLUMNS)].to_csv(out / "impacts.csv", index=False,
                                                   float_format="%.6g")


def update(results, root=ROOT):
    """Copy the tables the pages read from a run's ``results`` into docs/tables/, and its copy
    of each figure they show into docs/figures/ (``_stage_figures``), and rewrite every page's
    blocks and bound numbers from them. Nothing is written unless every page can be made (an
    error names the page and the marker)."""
    run_tables = Path(results) / "tables"
    if not (run_tables / "provenance.json").exists():
        raise MissingTable(f"{run_tables / 'provenance.json'}: no such table (is this a "
                           f"complete run of the workflow? pass its results directory with "
                           f"--results)")
    staged = Path(tempfile.mkdtemp(prefix="doc-tables-"))
    try:
        derive(run_tables, staged)
        for name in MEASURED:
            if (Path(root) / "docs" / "tables" / name).exists():
                shutil.copy2(Path(root) / "docs" / "tables" / name, staged / name)
        for name in sorted({p.name for p in run_tables.iterdir()} - set(DERIVED)
                           - set(MEASURED)):
            if (run_tables / name).is_file():
                shutil.copy2(run_tables / name, staged / name)
        _used.clear()
        _used.add("provenance.json")
        made = {page: render(page.read_text(encoding="utf-8"), staged) for page in pages(root)}
        big = [f"{n} ({(staged / n).stat().st_size:,} bytes)" for n in sorted(_used)
               if (staged / n).stat().st_size > MAX_TABLE_BYTES]
        if big:
            raise PageError(f"the pages read tables too large to commit (limit "
                            f"{MAX_TABLE_BYTES:,} bytes): {', '.join(big)}; quote a summary")
        figures = _stage_figures(Path(results) / "figures", Path(root) / "docs" / "figures",
                                 staged / "figures", read(staged, "provenance.json"))
        dest = Path(root) / "docs" / "tables"
        dest.mkdir(exist_ok=True)
        for old in dest.iterdir():
            if old.name not in _used and old.name != "README.md":
                old.unlink()
        for name in sorted(_used):
            shutil.copy2(staged / name, dest / name)
        for name in figures:
            shutil.copy2(staged / "figures" / name, Path(root) / "docs" / "figures" / name)
        if figures:
            print(f"readme_tables: {len(figures) - 1} figures in docs/figures")
        for page, text in made.items():
            if text != page.read_text(encoding="utf-8"):
                tmp = page.with_name(page.name + ".tmp")
                tmp.write_text(text, encoding="utf-8")
                tmp.replace(page)
                print(f"readme_tables: rewrote {page.relative_to(root)}")
        print(f"readme_tables: {len(_used)} tables in {dest.relative_to(root)}")
    finally:
        shutil.rmtree(staged, ignore_errors=True)


#: What docs/figures/FIGURES_MADE_BY says of the run its figures come from: the keys of the
#: run's provenance.json that must be those of docs/tables/provenance.json.
RUN_KEYS = ("date", "config_hash", "git_commit", "bouncing_bead_version")
FIGURES_MADE_BY = "made_by.json"


def _stage_figures(run_figures, shown, staged, provenance):
    """Stage the run's copy of every figure the pages show (the .png files of docs/figures
    that the run made too) and the record of the run they come from (``FIGURES_MADE_BY``:
    the run's ``RUN_KEYS`` and each figure's SHA-256). Returns the names staged, the record
    last; none where the pages show no figure of the run."""
    names = sorted(p.name for p in Path(shown).glob("*.png")
                   if (Path(run_figures) / p.name).is_file()) if Path(shown).is_dir() else []
    if not names:
        return []
    staged.mkdir()
    for name in names:
        shutil.copy2(Path(run_figures) / name, staged / name)
    record = {"run": {k: provenance.get(k) for k in RUN_KEYS},
              "figures": {name: file_sha256(staged / name) for name in names}}
    (staged / FIGURES_MADE_BY).write_text(json.dumps(record, indent=1) + "\n")
    return names + [FIGURES_MADE_BY]


def check_figures(root=ROOT, tables=None):
    """The problems of docs/figures: a figure changed since ``--update`` copied it, or figures
    of another run than the committed tables' (as messages; none: they hold)."""
    tables = Path(tables) if tables else Path(root) / "docs" / "tables"
    made_by = Path(root) / "docs" / "figures" / FIGURES_MADE_BY
    if not made_by.exists():
        return []
    record = json.loads(made_by.read_text(encoding="utf-8"))
    run = {k: read(tables, "provenance.json").get(k) for k in RUN_KEYS}
    problems = []
    if record["run"] != run:
        problems.append(f"docs/figures come from another run ({record['run']}) than docs/tables "
                        f"({run}): run --update with the tables' run")
    for name, digest in record["figures"].items():
        path = made_by.parent / name
        if not path.exists() or file_sha256(path) != digest:
            problems.append(f"docs/figures/{name} is not the figure --update copied from the "
                            f"run (changed or missing): run --update")
    return problems


def costs(tables):
    """What a full run cost on the reference machine (run_costs.csv, measured: a row per run,
    ``benchmarks/bench_workflow.py --runs N --costs``). With several runs, the median of each
    figure and the range of the wall time and CPU (the machine's speed drifts from run to run);
    the peak memory is the largest of them."""
    c = read(tables, "run_costs.csv")
    for key in ("cores", "configfile"):
        if c[key].nunique() != 1:
            raise PageError(f"run_costs.csv: its runs differ in {key} ({sorted(set(c[key]))}); "
                            "one set of runs of one configuration is expected")
    first = c.iloc[0]
    n = len(c)

    def spread(column, unit):
        lo, hi = c[column].min(), c[column].max()
        return "" if n == 1 else f": the median of {n} runs, which took {lo:.0f}-{hi:.0f} {unit}"

    med = c[["wall_s", "core_s", "kernel_core_s", "results_disk_mb", "compile_core_s"]].median()
    return "\n".join([
        f"| full run (`snakemake -j{first.cores}`, from an empty `results/`) | measured |",
        "|---|---|",
        f"| wall time | {med.wall_s / 60:.1f} min ({med.wall_s:.0f} s) on {first.cores} "
        f"cores{spread('wall_s', 's')} |",
        f"| CPU | {med.core_s:.0f} core-s ({med.core_s / 3600:.2f} core-hours), of which "
        f"{med.kernel_core_s:.0f} in the simulation kernels{spread('core_s', 'core-s')} |",
        f"| peak memory | {c.peak_rss_mb.max():.0f} MB (the largest process) |",
        f"| disk | {med.results_disk_mb:.0f} MB under `results/` |",
        f"| the kernels' compile, first use in a fresh environment | {med.compile_core_s:.0f} "
        f"core-s in each process that compiles first (in the workflow: rule `kernels`, and the "
        f"model variants' own plates) |"])


def test_costs(tables):
    """The fast test tier's wall time in a fresh clone and with the kernels cached
    (test_costs.csv, measured)."""
    c = read(tables, "test_costs.csv").iloc[0]
    return (f"On the reference machine ({int(c.machine_cpus)} cores, "
            "`benchmarks/bench_tests.py`) the fast tier took "
            f"{c.fresh_clone_s:.0f} s in "
            f"a fresh clone, where its first tests compile the kernels, and {c.cached_s:.0f} s "
            f"once they are cached: the compile adds {c.fresh_clone_s - c.cached_s:.0f} s, "
            f"once per clone.")


# --- docs/results.md: blocks of its own -----------------------------------------------------


def _minus(text):
    """A signed number as the pages print it: a minus sign, not a hyphen."""
    return text.replace("-", "−")


def eq3_residuals(tables, within=0.10, high=1.5, shown=3):
    """Eq. (3) with the fitted a0, b, Gamma_s0 against the Fig. 1 points it was fitted to (those
    in the fit range with at least 2 included runs): how many lie within ``within``, the
    ``shown`` largest residuals, and the largest one for Gamma >= ``high``."""
    cfg = read(tables, "provenance.json")["config"]
    lo, hi = cfg["fit"]["gamma_range"]
    c = read(tables, "constants.csv").set_index("constant")["value"]
    p = read(tables, "points_free.csv").dropna(subset=["H"])
    p = p[(p["gamma"] >= lo - 1e-9) & (p["gamma"] <= hi + 1e-9) & (p["n_seeds"] > 1)]
    d = (1 - p["eps"]) + c["b"] * (1 - p["eps"]) ** 2
    p = p.assign(res=c["a0"] * (p["gamma"] - c["Gamma_s0"]) / d / p["H"] - 1)
    size = p["res"].abs()
    worst = p.loc[size.sort_values(ascending=False).index[:shown]]
    top = p[p["gamma"] >= high - 1e-9]["res"].abs()
    n = cfg["sweeps"]["free"]["n_seeds"]
    return (f"Eq. (3) / point − 1 is within ±{100 * within:g} % at {int((size <= within).sum())} "
            f"of the {len(p)} fitted points (median |residual| {100 * size.median():.1f} %). The "
            f"largest residuals: " + "; ".join(
                f"{_minus(f'{100 * r.res:+.0f}')} % at ε = {r.eps:.2f}, Γ = {r.gamma:g} "
                f"({r.n_seeds} of {n} runs included)" for r in worst.itertuples())
            + f". For Γ ≥ {high:g} the largest is {100 * top.max():.0f} %.")


def nu_c_star_units(tables):
    """The paper's nu_c* law times 2 pi (its nu_c read as a rate per unit of omega t) beside
    ours, per eps."""
    c = read(tables, "constants.csv").set_index("constant")
    pref, expo = c.loc["nu_c_star_prefactor", "paper_value"], c.loc["nu_c_star_exponent",
                                                                     "paper_value"]
    n = read(tables, "nu_c_star.csv").sort_values("eps")
    parts = [f"{2 * np.pi * pref * (1 - r.eps) ** expo:.2f} at ε = {r.eps:.2f} (ours "
             f"{r.nu_c_star:.2f})" for r in n.itertuples()]
    return (f"2π × {pref:g} (1 − ε)^{expo:g} = " + ", ".join(parts) + ": the same order, but "
            f"the exponents differ ({c.loc['nu_c_star_exponent', 'value']:.3g} against "
            f"{expo:g}).")


def eq5_bias(tables, far=0.05):
    """Detection, and the bias of Eq. (5) at the chaotic settings of the synthetic ramp: the
    settings above the highest one off by more than ``far``, each chaotic one below, and each
    setting on a periodic orbit other than k = 1."""
    e = read(tables, "experiment_energy.parquet")
    out = (f"{int(e['n_matched'].sum()):,} of {int(e['n_true'].sum()):,} true collisions "
           f"detected, {int(e['n_false'].sum())} false. ")
    ch = e[e["true_attractor"] == "chaotic"].sort_values(["gamma", "direction"])
    off = ch[ch["bias_eq5"].abs() > far]
    above = ch[ch["gamma"] > off["gamma"].max()] if len(off) else ch
    below = ch[ch["gamma"] < above["gamma"].min()]
    out += (f"The bias of Eq. (5) against the true ⟨E⟩ at the {len(above)} chaotic settings with "
            f"Γ ≥ {above['gamma'].min():g}: within ±{100 * above['bias_eq5'].abs().max():.1f} % "
            f"(median |bias| {100 * above['bias_eq5'].abs().median():.1f} %)")
    if len(below):
        out += "; below, chaotic too: " + ", ".join(
            f"{_minus(f'{100 * r.bias_eq5:+.1f}')} % at Γ = {r.gamma:g} ({r.direction})"
            for r in below.sort_values("gamma", ascending=False).itertuples())
    other = e[orbit_groups(e)["other_periodic"]]
    if len(other):
        out += ("; on the periodic orbits other than k = 1: " + ", ".join(
            f"{_minus(f'{100 * r.bias_eq5:+.1f}')} % at Γ = {r.gamma:g} ({r.direction}, "
            f"{r.true_period} periods)"
            for r in other.sort_values(["direction", "gamma"],
                                       ascending=[True, False]).itertuples()))
    return out + (f". The estimator with the plate position is within "
                  f"±{100 * ch['bias_plate'].abs().max():.1f} % at every chaotic setting.")


def model_variants_k2(tables, small=0.02):
    """Every model variant whose orbit bounds reproduce lock_k2, and the highest k = 2
    stability bound that a harmonic of at most ``small`` gives at constant eps."""
    m = read(tables, "model_variants.csv")
    rep = m["reproduced"].fillna("").astype(str).str.split()
    k2 = m[rep.apply(lambda s: "lock_k2" in s)]
    out = ["| candidate | harmonic's share of the acceleration | true peak / Γ | lock_k2 | "
           "lock_k1 | stick | leave_k1 | reproduced |", "|---|---|---|---|---|---|---|---|"]
    for r in k2.itertuples():
        out.append(f"| {_candidate(r)} | {100 * r.acceleration_share:.0f} % | "
                   f"{r.peak_acceleration_ratio:.2f} | {r.lock_k2:.3f} | {r.lock_k1:.3f} | "
                   f"{r.stick:.3f} | {r.leave_k1:.3f} | {r.n_reproduced} "
                   f"({', '.join(str(r.reproduced).split())}) |")
    both = rep.loc[k2.index].apply(lambda s: "lock_k1" in s)
    weak = m[(m["law"] == "constant") & (m["harmonic"] > 0) & (m["amplitude"] <= small + 1e-12)]
    out += ["", f"{len(k2)} of {len(m)} candidates reproduce lock_k2, {int(both.sum())} of them "
            f"lock_k1 too; with a harmonic of at most {100 * small:g} % at constant ε the "
            f"stability bound of k = 2 is {weak['lock_k2'].max():.3f} at most."]
    return "\n".join(out)


BLOCKS = {
    "costs": costs,
    "test_costs": test_costs,
    "readme_runs": lambda t: runs(t),
    "readme_constants": readme_constants,
    "readme_claims": readme_claims,
    "results_run": lambda t: provenance(t) + "\n\n" + runs(t),
    "constants": constants,
    "sensitivity": sensitivity,
    "precision": lambda t: precision(t, read(t, "provenance.json")["config"]),
    "per_eps": per_eps,
    "deterministic_shift": deterministic_shift,
    "claims": claims,
    "random_phase": random_phase,
    "thresholds": thresholds,
    "ramp_thresholds": ramp_thresholds,
    "model_variants": model_variants,
    "model_ramp": model_ramp,
    "convergence": convergence,
    "deterministic": deterministic,
    "experiment": experiment,
    "eq3_residuals": eq3_residuals,
    "nu_c_star_units": nu_c_star_units,
    "eq5_bias": eq5_bias,
    "model_variants_k2": model_variants_k2,
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    what = ap.add_mutually_exclusive_group()
    what.add_argument("--check", action="store_true",
                      help="say where a page differs from the committed tables (docs/tables/) "
                           "or quotes a number no table binds; exit status 1 if any")
    what.add_argument("--update", action="store_true",
                      help="copy the tables the pages read from --results into docs/tables/ "
                           "and rewrite every page's blocks and bound numbers from them")
    what.add_argument("--block", choices=sorted(BLOCKS),
                      help="print one block, made from --results")
    ap.add_argument("--results", type=Path, default=Path("results"),
                    help="the run's results directory, for --update and --block "
                         "(default: results)")
    args = ap.parse_args(argv)
    try:
        if args.update:
            update(args.results)
            return 0
        if args.block:
            print(block_of(args.results / "tables", args.block))
            return 0
        problems = check() + check_figures()
    except (MissingTable, PageError) as e:
        print(f"readme_tables: error: {e}", file=sys.stderr)
        return 2
    for p in problems:
        print(p)
    if not problems:
        print(f"readme_tables: {len(pages())} pages hold to the tables of docs/tables/")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
