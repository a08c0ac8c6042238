"""Print every number that README.md and docs/ quote from a run, read from its tables.

    uv run python tools/readme_tables.py [--results results] [--page README.md]

The output is Markdown, one block per page and section (headed ``## <page>: <section>``), for a
maintainer to paste: the README's headline constants and its one line per claim of the paper;
docs/results.md's run, constants with both errors, sensitivity table, precision of the Fig. 1
points, Gamma_s per eps, nu_c* per eps, the deterministic release beside the regularised one,
the tests of the paper's nu_c claims, the nu_c -> oo limit against the random-phase estimate,
the Fig. 3 thresholds against the orbit bounds and on the ramp, the model variants and the
ramp on the best one; docs/model.md's convergence study and sticking cycles; and
docs/experiment.md's measurements of the synthetic experiment. Reads only; writes nothing. A
table that is absent stops it with an error that names the file (exit status 2).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd


class MissingTable(Exception):
    """A table this tool reads is not in the run's results."""


def read(tables, name, **kwargs):
    """One table of the run: CSV (``#`` lines are comments) or Parquet, by its name."""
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
    lines.append("")
    lines.append(f"Points in the fit range left out (fewer than 2 included runs): {left}; "
                 f"notes: {notes}")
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
        lines.append(f"| {eps:g} | {r.points} | {r.cycle_periods:.0f} | {r.max_cycle:.0f} | "
                     f"{100 * r.median_shift:.1f} % | {r.beyond_2sigma} |")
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
           f"{100 * target:g} %. Above it:"]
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
    path = tables / "experiment_thresholds_threshold_eps.csv"
    if not path.exists():
        return "(no threshold variant in this run)"
    variant = pd.read_csv(path, comment="#").set_index("transition")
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
    return (f"Run: commit {prov['git_commit']}, config hash {prov['config_hash']}, package "
            f"{prov.get('bouncing_bead_version', '?')}"
            + ("" if full is None else f", full configuration: {str(full).lower()}") + ".")


def runs(tables):
    """How many runs of each sweep, and the replicates per point."""
    s = read(tables, "simulations.parquet", columns=["sweep", "replicate"])
    counts = s.groupby("sweep").size()
    parts = [f"{counts[k]} runs {what}" if i == 0 else f"{counts[k]} {what}"
             for i, (k, what) in enumerate((k, w) for k, w in SWEEPS if k in counts)]
    n = int(s["replicate"].nunique())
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
    down = energy[energy["direction"] == "down"].assign(g=lambda x: x["gamma"].round(6))
    cells = []
    for g in (3.0, 2.0, 1.5, 1.0):
        r = down[down["g"] == g]
        if len(r):
            r = r.iloc[0]
            cells.append(f"{100 * r.bias_eq5:+.1f} % at Gamma = {g:g} ({r.true_attractor}"
                         + (f", k = {int(r.locked_k)}" if r.locked_k == r.locked_k
                            and r.locked_k > 0 else "") + ")")
    rows.append(("Eq. (5): \\<E> from the collision times",
                 "bias of Eq. (5) on the synthetic experiment: " + ", ".join(cells),
                 "holds where the bead is chaotic"))
    out = ["| the paper says | what we find | verdict |", "|---|---|---|"]
    out += [f"| {cell(a)} | {cell(b)} | {cell(verdict)} |" for a, b, verdict in rows]
    return "\n".join(out)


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


def sections(tables):
    """(page, section, function) of every block, in the order of the pages."""
    prov = lambda t: read(t, "provenance.json")["config"]  # noqa: E731
    return [
        ("README.md", "Results, the run", runs),
        ("README.md", "Results, the constants", readme_constants),
        ("README.md", "The paper's claims, one line each", readme_claims),
        ("docs/results.md", "The constants: the run", lambda t: provenance(t) + "\n\n" + runs(t)),
        ("docs/results.md", "The constants", constants),
        ("docs/results.md", "The constants: sensitivity", sensitivity),
        ("docs/results.md", "The constants: precision of the Fig. 1 points",
         lambda t: precision(t, prov(t))),
        ("docs/results.md", "The constants: Gamma_s and nu_c* per eps", per_eps),
        ("docs/results.md", "The constants: the deterministic release", deterministic_shift),
        ("docs/results.md", "What the paper's nu_c claims become", claims),
        ("docs/results.md", "What the paper's nu_c claims become: the random-phase estimate",
         random_phase),
        ("docs/results.md", "Fig. 3's thresholds against the orbit bounds", thresholds),
        ("docs/results.md", "Fig. 3's thresholds: the ramp, default and variant",
         ramp_thresholds),
        ("docs/results.md", "Model variants", model_variants),
        ("docs/results.md", "Model variants: the ramp on the best candidate", model_ramp),
        ("docs/model.md", "Sticking cycles: the convergence study", convergence),
        ("docs/model.md", "Sticking cycles: the deterministic release per eps", deterministic),
        ("docs/experiment.md", "Measured on the configuration", experiment),
    ]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", type=Path, default=Path("results"),
                    help="the run's results directory (default: results)")
    ap.add_argument("legacy_results", nargs="?", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--page", action="append",
                    help="print only this page's blocks (README.md, docs/results.md, ...); "
                         "may be repeated")
    args = ap.parse_args(argv)
    results = args.legacy_results or args.results
    tables = results / "tables"
    blocks = [s for s in sections(tables) if not args.page or s[0] in args.page]
    if args.page and not blocks:
        ap.error(f"no blocks for {args.page}; pages: "
                 + ", ".join(dict.fromkeys(s[0] for s in sections(tables))))
    try:
        out = [f"<!-- {provenance(tables)} -->\n"]
        for page, section, make in blocks:
            out.append(f"## {page}: {section}\n\n{make(tables)}\n")
    except MissingTable as e:
        print(f"readme_tables: error: {e}", file=sys.stderr)
        return 2
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
