"""The paper-vs-reproduction page of the HTML report: the constants of Eqs. (3), (7), (8) (ours
with bootstrap se and interval, the paper's with its error, n_sigma, verdict), nu_c* per eps
(fits of Eq. 7), the sensitivity of every constant to the open choices, the verdicts on the
paper's nu_c claims, the experiment's settings that warn, the provenance."""

from __future__ import annotations

import json
import re
from html import escape
from pathlib import Path

import pandas as pd

from .io import PROVENANCE_FIELDS, write_text

QUALITY_COLUMNS = ["step", "direction", "gamma", "quality", "detection_efficiency",
                   "false_rate", "lost_fraction", "ring_frequency", "ring_decay"]

UNITS = {"ring_frequency": "Hz", "ring_decay": "s", "ring_frequency_se": "Hz",
         "ring_decay_se": "s", "detection_efficiency": "fraction", "false_rate": "fraction",
         "lost_fraction": "fraction", "duration": "s", "sampling_rate": "Hz", "nu": "Hz"}
"""The units shown in a column's header (the experiment's quantities; the simulation's are in
the paper's reduced units, which the captions name). ring_frequency and ring_decay: the
calibrated ringing of the collision pulses (bouncing_bead.experiment.calibrate), in Hz and s."""

PARAMETER_COLUMNS = {"eps", "gamma", "nu_c", "level", "paper_gamma", "observed_gamma",
                     "previous_gamma", "eps_config", "eps_best", "tolerance", "paper_value",
                     "paper_error", "b0", "random_phase"}
"""Columns of set or quoted values (grid points, the paper's numbers): shown as given
(shortest exact form), not rounded to the significant digits of a result."""

SIGNIFICANT = 4
"""Significant digits of every result column (of its largest value)."""

P_FLOOR = 1e-16
"""A p-value that underflows to 0 is shown as p < P_FLOOR (double precision resolves no
smaller tail from 1 - cdf)."""

STYLE = """<style>
body{font-family:sans-serif;font-size:14px;line-height:1.4;max-width:960px;margin:1em auto;
padding:0 12px;box-sizing:border-box;color:#222}
h1{font-size:1.5em} h2{font-size:1.2em;margin-top:1.6em} h3{font-size:1.05em}
table{border-collapse:collapse;font-size:12px;margin:0.5em 0;max-width:100%}
td,th{border:1px solid #bbb;padding:2px 5px;vertical-align:top}
th{background:#f2f2f2;text-align:left;overflow-wrap:anywhere}
td.num{text-align:right;white-space:nowrap;font-variant-numeric:tabular-nums}
td.text{text-align:left;overflow-wrap:anywhere}
.note{background:#f7f7ee;border-left:4px solid #cc9;padding:4px 10px}
code{overflow-wrap:anywhere}
</style>"""

_P_ZERO = re.compile(r"\bp = 0(?:\.0+)?(?![\d.eE])")


def text_value(text):
    """A text cell as shown: ``p = 0`` (an underflowed p-value) reads ``p < 1e-16``."""
    return _P_ZERO.sub(f"p < {P_FLOOR:.0e}", str(text))


def _is_p_value(name):
    return name == "p" or name.startswith(("p_", "pvalue")) or name.endswith("_p")


def column_formatter(values, name=""):
    """One format for a whole numeric column (a function of one value to its text): integers
    as integers; set or quoted values (PARAMETER_COLUMNS) in their shortest exact form; results
    with SIGNIFICANT digits of the column's largest value, in fixed point when every non-zero
    value then keeps two digits and the largest lies in [1e-3, 1e5), else all in scientific
    notation. NaN is shown as a dash, an exact zero as 0, a zero p-value as < 1e-16."""
    import math

    import numpy as np

    v = np.asarray(values, dtype=float)
    finite = v[np.isfinite(v)]
    nonzero = np.abs(finite[finite != 0])
    p_value = _is_p_value(name)

    def missing(x):
        return "\u2013" if not math.isfinite(x) else None

    if finite.size and np.all(finite == np.round(finite)) and np.all(np.abs(finite) < 1e15) \
            and not p_value and name not in PARAMETER_COLUMNS:
        return lambda x: missing(x) or f"{int(x)}"
    if name in PARAMETER_COLUMNS:
        return lambda x: missing(x) or f"{x:g}"
    if not nonzero.size:
        return lambda x: missing(x) or ("< 1e-16" if p_value else "0")
    top, low = float(nonzero.max()), float(nonzero.min())
    decimals = max(0, SIGNIFICANT - 1 - math.floor(math.log10(top)))
    fixed = 1e-3 <= top < 1e5 and low >= 10.0 ** (1 - decimals) and not p_value

    def fmt(x):
        if missing(x):
            return missing(x)
        if x == 0:
            return f"< {P_FLOOR:.0e}" if p_value else "0"
        return f"{x:.{decimals}f}" if fixed else f"{x:.{SIGNIFICANT - 1}e}"

    return fmt


def _header(name):
    unit = UNITS.get(name)
    text = escape(str(name)).replace("_", "_<wbr>")
    return f"{text} ({unit})" if unit else text


def html_table(df):
    """``df`` as an HTML table: numbers right-aligned, one format per column
    (``column_formatter``), text left-aligned and wrapped, units in the headers."""
    import pandas.api.types as ptypes

    head = "".join(f"<th>{_header(c)}</th>" for c in df.columns)
    columns = []
    for c in df.columns:
        col = df[c]
        if ptypes.is_bool_dtype(col) or not ptypes.is_numeric_dtype(col):
            columns.append(['<td class="text">'
                            + ("" if not isinstance(x, str) and pd.isna(x)
                               else escape(text_value(x))) + "</td>" for x in col])
        else:
            fmt = column_formatter(col.to_numpy(dtype=float), str(c))
            columns.append([f'<td class="num">{fmt(float(x))}</td>' for x in col])
    body = "".join("<tr>" + "".join(row) + "</tr>" for row in zip(*columns, strict=True))
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _claims_section(claims_csv):
    if claims_csv is None:
        return ""
    claims = pd.read_csv(claims_csv)
    return ("<h2>The paper's nu_c claims, tested</h2><p>Each statement of the paper about "
            "bead-bead collisions, our test and what we find (table claims.csv; docs/results.md, "
            "\"What the paper's \u03bd_c claims become\").</p>" + html_table(claims))


def _quality_section(energy_parquet):
    if energy_parquet is None:
        return ""
    energy = pd.read_parquet(energy_parquet)
    if "quality" not in energy:
        return ""
    bad = energy[energy["quality"] != "ok"]
    head = (f"<h2>Experiment: how far each recording can be trusted</h2><p>{len(energy) - len(bad)}"
            f" of {len(energy)} settings are ok; the {len(bad)} below warn (crossed in Fig. 3): "
            "efficiency at the median amplitude below 98 %, or a false rate or lost fraction "
            "above 1 %, each measured on the recording. ring_frequency and ring_decay: the "
            "ringing of the collision pulses calibrated on the recording (the matched "
            "filter's template).</p>")
    cols = [c for c in QUALITY_COLUMNS if c in energy]
    return head + (html_table(bad[cols].reset_index(drop=True)) if len(bad) else "")


def _a_star_section(const, limit_constants_csv):
    """Which a* is which: the page shows up to three, from three computations."""
    rows = const.set_index("constant") if "constant" in const else pd.DataFrame()
    items = []
    if "a_star" in rows.index:
        items.append(f"<li><b>a* of Eq. (8) = {rows.loc['a_star', 'value']:.3f}</b> "
                     "(constants table, row a_star): the large-nu_c asymptote of the fit "
                     "a(nu_c) = a* + (a0 - a*) exp(-nu_c/nu_c*) to the collisions sweep, b held "
                     "at its nu_c = 0 value b0, as in the paper.</li>")
    if limit_constants_csv is not None:
        lim = pd.read_csv(limit_constants_csv).set_index("quantity")["limit"]
        if "a (b free)" in lim:
            items.append(f"<li><b>a of the nu_c &rarr; &infin; limit, b free = "
                         f"{lim['a (b free)']:.3f}</b> (limit_constants.csv, row a (b free); "
                         "the claims' \"one a*\"): Eq. (3) fitted with a, b and Gamma_s free to "
                         "the limit computed as a Markov chain, every eps together.</li>")
        if "a (b = b0)" in lim:
            per = [f"{lim[q]:.3f} ({escape(q.split(', ', 1)[1])})" for q in lim.index
                   if q.startswith("a (b = b0), ")]
            items.append(f"<li><b>a of the limit, b = b0 = {lim['a (b = b0)']:.3f}</b> "
                         "(limit_constants.csv, row a (b = b0)): the same limit with b held at "
                         "b0, the value Eq. (8)'s a* should tend to"
                         + (f"; per eps alone: {', '.join(per)}" if per else "") + ".</li>")
    if not items:
        return ""
    return ("<div class=\"note\"><p><b>Which a*?</b> The page quotes a* from different "
            "computations (the paper's is 1.7 &plusmn; 0.1):</p><ul>" + "".join(items)
            + "</ul></div>")


CONSTANT_COLUMNS = ["constant", "value", "se", "ci_low", "ci_high", "syst_low", "syst_high",
                    "paper_value", "paper_error", "n_sigma", "verdict"]


def summary_line(const):
    """'3 of 6 constants agree with the paper, 1 within the systematics, 2 disagree.'"""
    counts = const["verdict"].value_counts()
    n = len(const)
    if not n:
        return "no constants"
    parts = [f"{counts.get('agrees', 0)} of {n} constants agree with the paper within the "
             "statistical errors",
             f"{counts.get('agrees within systematics', 0)} within the systematic range",
             f"{counts.get('disagrees', 0)} disagree"]
    if counts.get("undetermined", 0):
        parts.append(f"{counts['undetermined']} undetermined")
    return ", ".join(parts) + "."


def made_from(provenance):
    """The paragraph saying what the tables were made from (provenance.json's fields)."""
    files = ", ".join(provenance.get("config_files") or []) or "an unrecorded config file"
    text = (f"Made from <b>{escape(files)}</b> (config hash "
            f"<code>{escape(str(provenance.get('config_hash')))}</code>) on "
            f"{escape(str(provenance.get('date', 'an unrecorded date')))}, commit "
            f"<code>{escape(str(provenance.get('git_commit')))}</code>.")
    if provenance.get("full_configuration") is False:
        text += (" <b>Reduced configuration</b>: its sweeps differ from those of "
                 "config/config.yaml, so these are not the numbers of the full reproduction.")
    return f"<p>{text}</p>"


def comparison_html(constants_csv, sensitivity_csv, per_eps_csv, provenance, claims_csv=None,
                    energy_parquet=None, limit_constants_csv=None):
    """A self-contained HTML page: what it was made from (config files, hash, date; a reduced
    configuration said so), the constants (ours with the statistical and the systematic error,
    the paper's, the verdict, notes), which a* is which (``limit_constants_csv``: the
    limit's), nu_c* per eps, the sensitivity of each constant to the open choices (values, then
    shifts), the verdicts on the paper's nu_c claims (``claims_csv``), the experiment's
    settings whose quality is not ok (``energy_parquet``), and the provenance of the runs.
    Laid out to fit ~1000 px: tables wrap their text, numbers keep one format per column."""
    const = pd.read_csv(constants_csv, keep_default_na=False, na_values=["", "nan", "NaN"])
    sens = pd.read_csv(sensitivity_csv)
    per_eps = pd.read_csv(per_eps_csv)
    shown = const[[c for c in CONSTANT_COLUMNS if c in const]]
    summary = summary_line(const)
    notes = sorted({str(n) for n in const.get("notes", pd.Series(dtype=str)).dropna() if str(n)})
    warn = ("".join(f"<p><b>Warning</b>: {escape(n)}.</p>" for note in notes
                    for n in note.split("; ")) if notes else "")
    prov = "".join(f"<li><b>{k}</b>: {escape(str(provenance.get(k)))}</li>"
                   for k in PROVENANCE_FIELDS + ("config_files", "date", "full_configuration"))
    shifts = [c for c in sens.columns if c.startswith("shift_")]
    keys = [c for c in ("variant", "kind") if c in sens]
    values = sens[[c for c in sens.columns if c not in shifts]]
    shift_table = (f"<p>Shift of each constant from the default (variant - default):</p>"
                   f"{html_table(sens[keys + shifts])}" if shifts else "")
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><meta name="viewport" content="width=device-width">
<title>Paper vs reproduction</title>
{STYLE}</head><body>
<h1>Geminard &amp; Laroche (2003): paper vs reproduction</h1>
{made_from(provenance)}
<p>{summary}</p>{warn}
<p>Two errors. The <b>statistical</b> one (se, the interval ci_low-ci_high) is the bootstrap
over the independent runs of each point, the set of fitted points held fixed. The
<b>systematic</b> range (syst_low-syst_high) is the spread of each constant over the
sensitivity variants that are analysis choices (fit range, statistic over seeds, weights, eps
set); variants that change what is measured or the model are shown below but are not in it.
Verdict: <i>agrees</i> if |ours - paper| &le; agreement_sigmas &times;
sqrt(se<sup>2</sup> + paper_error<sup>2</sup>); <i>agrees within systematics</i> if the
paper's value lies inside the systematic range widened by as many combined errors;
otherwise <i>disagrees</i>.</p>
<h2>Constants</h2>{html_table(shown)}
{_a_star_section(const, limit_constants_csv)}
<h2>nu_c* per eps (fits of Eq. 7)</h2>{html_table(per_eps)}
<h2>Sensitivity to the open choices</h2>
<p>Each row refits every constant under one alternative choice (no bootstrap);
kind says whether the row is an analysis choice (in the systematic range) or an alternative
(outside it).</p>{html_table(values)}{shift_table}
{_claims_section(claims_csv)}
{_quality_section(energy_parquet)}
<h2>Provenance</h2><ul>{prov}</ul></body></html>
"""


def write_comparison(constants, sensitivity, per_eps, provenance, output, claims=None,
                     energy=None, limit_constants=None):
    """The comparison rule: the page of ``comparison_html`` from the tables (CSV; ``energy``:
    the experiment's Parquet) and the provenance fields of ``provenance`` (provenance.json),
    written to ``output``."""
    doc = json.loads(Path(provenance).read_text())
    html = comparison_html(constants, sensitivity, per_eps,
                           {k: v for k, v in doc.items() if k not in ("tables", "config")},
                           claims, energy, limit_constants)
    write_text(html, output)


def table_page_html(path, title, about=""):
    """One table of results/tables as an HTML page of its own (the report shows a CSV only as a
    download): its title, what it is (``about``), where it lies, and the table
    (``html_table``); provenance.json as its fields and the checksums of the tables."""
    path = Path(path)
    if path.suffix == ".json":
        doc = json.loads(path.read_text())
        fields = "".join(f"<li><b>{escape(k)}</b>: {escape(str(doc[k]))}</li>"
                         for k in sorted(doc) if k not in ("tables", "config"))
        tables = pd.DataFrame([{"table": name, "path": e.get("path"), "bytes": e.get("size"),
                                "sha256": e.get("sha256")}
                               for name, e in sorted(doc.get("tables", {}).items())])
        config = escape(json.dumps(doc.get("config", {}), indent=1, sort_keys=True))
        body = (f"<ul>{fields}</ul><h2>Tables</h2>{html_table(tables)}<h2>Config</h2>"
                f"<pre style=\"white-space:pre-wrap\">{config}</pre>")
    else:
        lines = path.read_text().splitlines(keepends=True)
        comments = [ln[1:].strip() for ln in lines if ln.startswith("#")]
        head = "".join(f"<p>{escape(c)}</p>" for c in comments)
        from io import StringIO

        table = pd.read_csv(StringIO("".join(ln for ln in lines if not ln.startswith("#"))),
                            keep_default_na=False, na_values=["", "nan", "NaN"])
        body = head + html_table(table)
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><meta name="viewport" content="width=device-width">
<title>{escape(title)}</title>
{STYLE}</head><body>
<h1>{escape(title)}</h1>
<p>{escape(about)}</p><p>The file: <code>{escape(str(path))}</code>.</p>
{body}</body></html>
"""


def write_table_page(table, output, title, about=""):
    """The table_page rules: ``table_page_html`` of ``table`` written to ``output``."""
    write_text(table_page_html(table, title, about), output)
