"""The paper-vs-reproduction page of the HTML report: the constants of Eqs. (3), (7), (8) (ours
with bootstrap se and interval, the paper's with its error, n_sigma, verdict), nu_c* per eps
(fits of Eq. 7), the sensitivity of every constant to the open choices, the provenance."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from .io import PROVENANCE_FIELDS, write_text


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


def write_comparison(constants, sensitivity, per_eps, provenance, output):
    """The comparison rule: the page of ``comparison_html`` from the three CSV tables and the
    provenance fields of ``provenance`` (provenance.json), written to ``output``."""
    doc = json.loads(Path(provenance).read_text())
    html = comparison_html(constants, sensitivity, per_eps, {k: doc[k] for k in PROVENANCE_FIELDS})
    write_text(html, output)
