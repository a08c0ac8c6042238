"""The paper-vs-reproduction page of the HTML report: the constants of Eqs. (3), (7), (8) (ours
with bootstrap se and interval, the paper's with its error, n_sigma, verdict), nu_c* per eps
(fits of Eq. 7), the sensitivity of every constant to the open choices, the verdicts on the
paper's nu_c claims, the experiment's settings that warn, the provenance."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from .io import PROVENANCE_FIELDS, write_text

QUALITY_COLUMNS = ["step", "direction", "gamma", "quality", "detection_efficiency",
                   "false_rate", "lost_fraction", "ring_frequency", "ring_decay"]


def _claims_section(claims_csv):
    if claims_csv is None:
        return ""
    claims = pd.read_csv(claims_csv)
    return ("<h2>The paper's nu_c claims, tested</h2><p>Each statement of the paper about "
            "bead-bead collisions, our test and what we find (table claims.csv; README, "
            "\"What the paper's ν_c claims become\").</p>" + claims.to_html(index=False))


def _quality_section(energy_parquet, fmt):
    if energy_parquet is None:
        return ""
    energy = pd.read_parquet(energy_parquet)
    if "quality" not in energy:
        return ""
    bad = energy[energy["quality"] != "ok"]
    head = (f"<h2>Experiment: how far each recording can be trusted</h2><p>{len(energy) - len(bad)}"
            f" of {len(energy)} settings are ok; the {len(bad)} below warn (crossed in Fig. 3): "
            "efficiency at the median amplitude below 98 %, or a false rate or lost fraction "
            "above 1 %, each measured on the recording.</p>")
    cols = [c for c in QUALITY_COLUMNS if c in energy]
    return head + (bad[cols].to_html(index=False, float_format=fmt) if len(bad) else "")


def comparison_html(constants_csv, sensitivity_csv, per_eps_csv, provenance, claims_csv=None,
                    energy_parquet=None):
    """A self-contained HTML page: constants (ours, interval, paper, verdict), nu_c* per eps,
    the sensitivity of each constant to the open choices, the verdicts on the paper's nu_c
    claims (``claims_csv``), the experiment's settings whose quality is not ok
    (``energy_parquet``), and the provenance of the runs."""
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
{_claims_section(claims_csv)}
{_quality_section(energy_parquet, fmt)}
<h2>Provenance</h2><ul>{prov}</ul></body></html>
"""


def write_comparison(constants, sensitivity, per_eps, provenance, output, claims=None,
                     energy=None):
    """The comparison rule: the page of ``comparison_html`` from the tables (CSV; ``energy``:
    the experiment's Parquet) and the provenance fields of ``provenance`` (provenance.json),
    written to ``output``."""
    doc = json.loads(Path(provenance).read_text())
    html = comparison_html(constants, sensitivity, per_eps, {k: doc[k] for k in PROVENANCE_FIELDS},
                           claims, energy)
    write_text(html, output)
