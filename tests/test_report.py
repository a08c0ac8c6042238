"""The comparison page of the report (bouncing_bead.report) shows what the tables hold."""

import json
import re

import pandas as pd

from bouncing_bead import report
from bouncing_bead.io import PROVENANCE_FIELDS

CONSTANTS = pd.DataFrame(dict(
    constant=["a0", "b"], value=[3.67219, 4.77713], se=[0.0371, 0.0544],
    ci_low=[3.6541, 4.7432], ci_high=[3.7903, 4.9571], paper_value=[3.8, 4.45],
    paper_error=[0.1, 0.02], difference=[-0.12781, 0.32713], n_sigma=[1.2016, 5.6839],
    verdict=["agrees", "disagrees"], n_bootstrap=[20, 20]))
SENSITIVITY = pd.DataFrame(dict(variant=["default", "median over seeds"], a0=[3.67219, 3.66581],
                                b=[4.77713, 4.7699], shift_a0=[0.0, -0.00638],
                                shift_b=[0.0, -0.00723]))
PER_EPS = pd.DataFrame(dict(eps=[0.8, 0.9], gamma_s0=[0.7712, 0.8411],
                            nu_c_star=[0.5523, 0.2817]))


def write_tables(tmp_path):
    paths = {k: tmp_path / f"{k}.csv" for k in ("constants", "sensitivity", "per_eps")}
    for path, df in zip(paths.values(), (CONSTANTS, SENSITIVITY, PER_EPS), strict=True):
        df.to_csv(path, index=False)
    return paths


def cells(html):
    """The text of every table cell (<td> or <td class=...>)."""
    return [m.strip() for m in re.findall(r"<td[^>]*>(.*?)</td>", html, flags=re.S)]


def test_page_shows_every_value_of_the_tables(tmp_path):
    paths = write_tables(tmp_path)
    html = report.comparison_html(paths["constants"], paths["sensitivity"], paths["per_eps"],
                                  {"git_commit": "abc123", "config_hash": "f00d"})
    shown = cells(html)
    # results with 4 significant digits of the column's largest value, the paper's as quoted
    for value in ("3.672", "4.777", "0.03710", "0.05440", "3.654", "4.957", "3.8", "4.45",
                  "0.1", "0.02", "1.202", "5.684", "agrees", "disagrees", "a0", "b",  # constants
                  "0.7712", "0.8411", "0.5523", "0.2817",  # nu_c* per eps
                  "median over seeds", "3.666", "-0.007230", "-0.006380"):  # sensitivity
        assert value in shown, value
    assert "1 of 2 constants agree with the paper" in html and "1 disagree" in html
    assert "<li><b>config_hash</b>: f00d</li>" in html
    assert "<li><b>git_commit</b>: abc123</li>" in html
    assert html.startswith("<!DOCTYPE html>") and html.rstrip().endswith("</html>")


def test_write_comparison_shows_only_the_provenance_fields(tmp_path):
    paths = write_tables(tmp_path)
    doc = {k: f"value-of-{k}" for k in PROVENANCE_FIELDS} | {"tables": {"secret.csv": "sha"}}
    (tmp_path / "provenance.json").write_text(json.dumps(doc))
    report.write_comparison(**paths, provenance=tmp_path / "provenance.json",
                            output=tmp_path / "page" / "comparison.html")
    html = (tmp_path / "page" / "comparison.html").read_text()
    for k in PROVENANCE_FIELDS:
        assert f"<li><b>{k}</b>: value-of-{k}</li>" in html
    assert "secret.csv" not in html


def test_page_shows_the_claims_and_the_settings_that_warn(tmp_path):
    paths = write_tables(tmp_path)
    claims = tmp_path / "claims.csv"
    pd.DataFrame(dict(claim=["b unchanged"], test=["chi^2"], value=["p = 0.3"],
                      verdict=["unchanged"])).to_csv(claims, index=False)
    energy = tmp_path / "energy.parquet"
    pd.DataFrame(dict(step=[0, 1, 2], direction="down", gamma=[2.0, 1.5, 1.0],
                      quality=["ok", "warn: lost fraction 1.41 % > 1 %", "ok"],
                      detection_efficiency=1.0, false_rate=0.0,
                      lost_fraction=[0.0, 0.0141, 0.0], ring_frequency=6000.0,
                      ring_decay=1.5e-4)).to_parquet(energy)
    html = report.comparison_html(paths["constants"], paths["sensitivity"], paths["per_eps"],
                                  {"git_commit": "abc123"}, claims, energy)
    shown = cells(html)
    assert "unchanged" in shown and "p = 0.3" in shown
    assert any(c.startswith("warn: lost fraction 1.41 %") for c in shown)
    quality = html[html.index("how far each recording"):]
    # only those that warn
    assert ">ok</td>" not in quality and quality.count('<td class="text">warn') == 1
    assert "2 of 3 settings are ok" in html


def test_page_says_what_it_was_made_from_and_a_reduced_configuration(tmp_path):
    paths = write_tables(tmp_path)
    prov = {"git_commit": "abc123", "config_hash": "f00d", "config_files": ["config/ci.yaml"],
            "date": "2026-12-16T07:00:00+00:00", "full_configuration": False}
    html = report.comparison_html(paths["constants"], paths["sensitivity"], paths["per_eps"],
                                  prov)
    head = html.split("<h2>")[0]
    assert "config/ci.yaml" in head and "f00d" in head and "2026-12-16T07:00:00" in head
    assert "Reduced configuration" in head
    full = report.comparison_html(paths["constants"], paths["sensitivity"], paths["per_eps"],
                                  prov | {"full_configuration": True,
                                          "config_files": ["config/config.yaml"]})
    assert "Reduced configuration" not in full and "config/config.yaml" in full


def test_summary_counts_the_three_verdicts():
    const = pd.DataFrame({"verdict": ["agrees", "agrees within systematics", "disagrees",
                                      "disagrees", "undetermined"]})
    line = report.summary_line(const)
    assert line.startswith("1 of 5 constants agree")
    assert "1 within the systematic range" in line and "2 disagree" in line
    assert "1 undetermined" in line


def test_one_format_per_column_and_zero_p_values_as_a_bound():
    fmt = report.column_formatter([-1.542e-05, -0.0002331, 0.0], "shift_b")
    shown = [fmt(x) for x in (-1.542e-05, -0.0002331, 0.0)]
    assert shown == ["-1.542e-05", "-2.331e-04", "0"]  # one notation, 4 significant digits
    fmt = report.column_formatter([3.808, 0.4492, 12.5], "value")
    # fixed point, the decimals of the largest value's 4 significant digits
    assert [fmt(x) for x in (3.808, 0.4492, 12.5)] == ["3.81", "0.45", "12.50"]
    fmt = report.column_formatter([0.0, 0.03, 1.2e-9], "p_value")
    assert fmt(0.0) == "< 1e-16" and fmt(0.03) == "3.000e-02"
    assert report.column_formatter([20, 20], "n_bootstrap")(20.0) == "20"
    assert report.column_formatter([0.8, 0.9], "eps")(0.8) == "0.8"
    assert report.column_formatter([float("nan"), 1.0], "se")(float("nan")) == "\u2013"
    assert report.text_value("chi2/dof = 90/4, p = 0; b from 1 to 2") == (
        "chi2/dof = 90/4, p < 1e-16; b from 1 to 2")
    assert report.text_value("p = 0.3, p = 0.0") == "p = 0.3, p < 1e-16"


def test_tables_align_numbers_right_and_text_left_with_units():
    df = pd.DataFrame(dict(quality=["warn: x"], ring_frequency=[6012.3], ring_decay=[1.49e-4]))
    html = report.html_table(df)
    assert '<td class="text">warn: x</td>' in html
    assert '<td class="num">6012</td>' in html
    assert "ring_<wbr>frequency (Hz)" in html and "ring_<wbr>decay (s)" in html
    assert '<td class="num">1.490e-04</td>' in html
    assert "td.text{text-align:left" in report.STYLE and "max-width" in report.STYLE


def test_page_says_which_a_star_is_which(tmp_path):
    paths = write_tables(tmp_path)
    const = pd.concat([CONSTANTS, pd.DataFrame(dict(constant=["a_star"], value=[2.17],
                                                    verdict=["disagrees"]))])
    const.to_csv(paths["constants"], index=False)
    limit = tmp_path / "limit_constants.csv"
    pd.DataFrame(dict(quantity=["a (b free)", "a (b = b0)", "a (b = b0), eps = 0.8"],
                      limit=[1.472, 2.141, 2.5])).to_csv(limit, index=False)
    html = report.comparison_html(paths["constants"], paths["sensitivity"], paths["per_eps"],
                                  {}, limit_constants_csv=limit)
    note = html[html.index("Which a*?"):]
    assert "a* of Eq. (8) = 2.170" in note and "b free = 1.472" in note
    assert "b = b0 = 2.141" in note and "2.500 (eps = 0.8)" in note


def test_a_table_page_shows_the_table_and_its_file(tmp_path):
    table = tmp_path / "claims.csv"
    pd.DataFrame(dict(claim=["b unchanged"], value=["p = 0"], n=[3])).to_csv(table, index=False)
    out = tmp_path / "page" / "claims.html"
    report.write_table_page(table, out, "The claims")
    html = out.read_text()
    assert "<h1>The claims</h1>" in html and str(table) in html
    assert cells(html) == ["b unchanged", "p &lt; 1e-16", "3"]
    prov = tmp_path / "provenance.json"
    prov.write_text(json.dumps({"git_commit": "abc", "config": {"seed": 7},
                                "tables": {"t.csv": {"path": "results/tables/t.csv",
                                                     "size": 10, "sha256": "ff00"}}}))
    html = report.table_page_html(prov, "Provenance")
    assert "<li><b>git_commit</b>: abc</li>" in html and "ff00" in cells(html)
    assert "&quot;seed&quot;: 7" in html
