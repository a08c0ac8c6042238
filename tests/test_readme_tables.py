"""tools/readme_tables.py: every page of README.md and docs/ holds to the committed tables of
docs/tables/ (the check CI runs), and the checker itself is tested on small pages it must
refuse: a bound number that drifted, a number no table binds, a marker that selects several
rows, a missing table; --update copies only what the pages read and writes nothing when a page
cannot be made."""

import importlib.util
import json
import sys
from pathlib import Path

import pandas as pd
import pytest

_PATH = Path(__file__).resolve().parents[1] / "tools" / "readme_tables.py"
_spec = importlib.util.spec_from_file_location("readme_tables", _PATH)
readme_tables = importlib.util.module_from_spec(_spec)
sys.modules["readme_tables"] = readme_tables
_spec.loader.exec_module(readme_tables)


def test_every_page_holds_to_the_committed_tables():
    problems = readme_tables.check()
    assert not problems, "\n".join(problems)


def test_the_pages_read_only_committed_tables_of_a_few_kilobytes():
    tables = readme_tables.COMMITTED
    assert (tables / "provenance.json").exists()
    for f in tables.iterdir():
        assert f.stat().st_size <= readme_tables.MAX_TABLE_BYTES, f


def _tree(tmp_path, page, tables=None):
    """A repository of one page (README.md) and its committed tables."""
    (tmp_path / "docs" / "tables").mkdir(parents=True)
    (tmp_path / "README.md").write_text(page)
    for name, frame in (tables or {}).items():
        frame.to_csv(tmp_path / "docs" / "tables" / name, index=False)
    return tmp_path


CONST = pd.DataFrame({"constant": ["a0", "b"], "value": [3.6912, 4.85], "se": [0.003, 0.006]})


def test_a_bound_number_that_agrees_passes_and_one_that_drifted_is_named(tmp_path):
    ok = 'a0 = <!--v constants.csv; constant == "a0"; value; .3g-->3.69<!--/v--> here.\n'
    root = _tree(tmp_path, ok, {"constants.csv": CONST})
    assert readme_tables.check(root) == []
    (root / "README.md").write_text(ok.replace("3.69<", "3.70<"))
    problems = readme_tables.check(root)
    assert len(problems) == 1 and "README.md:1" in problems[0] and "3.69" in problems[0]


@pytest.mark.parametrize("text, unbound", [
    ("a0 is 3.69 here", ["3.69"]),
    ("a bias of -10.5 % at one point", ["-10.5 %"]),
    ("77,272 periods", ["77,272"]),
    ("cutoff 1e-4", ["1e-4"]),
    ("version 0.7.0 and Eq. (3), k = 2, 8 runs", []),
    ("in code `x = 0.5` and [a link](figs/fig1.5.png)", []),
    ("```\n0.5 in a fence\n```", []),
    ("<!-- a comment 0.5 -->", []),
])
def test_numbers_no_table_binds_are_found_outside_code_links_and_comments(text, unbound):
    assert [n for _, n in readme_tables.unbound_numbers(text)] == unbound


def test_a_marker_must_give_one_value(tmp_path):
    root = _tree(tmp_path, "<!--v constants.csv; ; value; .3g-->?<!--/v-->\n",
                 {"constants.csv": CONST})
    (problem,) = readme_tables.check(root)
    assert "gives 2 values" in problem


def test_a_marker_on_a_missing_table_names_it(tmp_path):
    root = _tree(tmp_path, "<!--v nowhere.csv; ; value-->?<!--/v-->\n")
    (problem,) = readme_tables.check(root)
    assert "nowhere.csv" in problem and "no such table" in problem


def test_a_block_is_made_anew_and_an_unknown_block_is_refused(tmp_path):
    (tmp_path / "docs" / "tables").mkdir(parents=True)
    pd.DataFrame({"sweep": ["free", "limit"], "runs": [10, 4], "replicates": [2, 2]}).to_csv(
        tmp_path / "docs" / "tables" / "runs.csv", index=False)
    pd.DataFrame({"n": [3, 4]}).to_csv(tmp_path / "docs" / "tables" / "convergence.csv",
                                       index=False)
    text = "<!--table readme_runs-->\nstale\n<!--/table-->\n"
    (tmp_path / "README.md").write_text(text)
    made = readme_tables.render(text, tmp_path / "docs" / "tables")
    assert "10 runs at ν_c = 0" in made and "4 at large ν_c" in made and "7 runs" in made
    (tmp_path / "README.md").write_text("<!--table nothing-->\n<!--/table-->\n")
    assert "no such block" in readme_tables.check(tmp_path)[0]


def _results(tmp_path):
    tables = tmp_path / "results" / "tables"
    tables.mkdir(parents=True)
    CONST.to_csv(tables / "constants.csv", index=False)
    pd.DataFrame({"x": range(5)}).to_csv(tables / "unused.csv", index=False)
    pd.DataFrame({"sweep": ["free"] * 4, "replicate": [0, 1, 0, 1]}).to_parquet(
        tables / "simulations.parquet")
    (tables / "provenance.json").write_text(json.dumps({"git_commit": "abc", "config": {}}))
    return tmp_path / "results"


def test_update_copies_what_the_pages_read_and_rewrites_them(tmp_path):
    root = _tree(tmp_path / "repo", 'b = <!--v constants.csv; constant == "b"; value; .3g-->?'
                                    '<!--/v-->\n')
    readme_tables.update(_results(tmp_path), root)
    assert (root / "README.md").read_text().startswith("b = <!--v constants.csv; "
                                                       'constant == "b"; value; .3g-->4.85<')
    assert sorted(p.name for p in (root / "docs" / "tables").iterdir()) == [
        "constants.csv", "provenance.json"]
    assert readme_tables.check(root) == []


def test_update_writes_nothing_when_a_page_cannot_be_made(tmp_path):
    page = "<!--v constants.csv; constant == 'zz'; value-->?<!--/v-->\n"
    root = _tree(tmp_path / "repo", page)
    with pytest.raises(readme_tables.PageError, match="selects no row"):
        readme_tables.update(_results(tmp_path), root)
    assert (root / "README.md").read_text() == page
    assert list((root / "docs" / "tables").iterdir()) == []


def test_update_refuses_a_table_too_large_to_commit(tmp_path, monkeypatch):
    monkeypatch.setattr(readme_tables, "MAX_TABLE_BYTES", 10)
    root = _tree(tmp_path / "repo", "<!--v constants.csv; constant == 'b'; value-->?<!--/v-->\n")
    with pytest.raises(readme_tables.PageError, match="too large to commit"):
        readme_tables.update(_results(tmp_path), root)


def test_no_results_directory_is_an_error_not_a_traceback(tmp_path, capsys):
    assert readme_tables.main(["--update", "--results", str(tmp_path / "none")]) == 2
    assert str(tmp_path / "none" / "tables" / "provenance.json") in capsys.readouterr().err


def test_a_cell_keeps_its_bars_escaped():
    assert readme_tables.cell("|rel. diff.| <= 4 %") == "\\|rel. diff.\\| <= 4 %"


def test_gamma_s_per_eps_groups_the_eps_near_the_papers_value():
    lines = pd.DataFrame({"eps": [0.7, 0.75, 0.88, 0.95], "gamma_s": [0.36, 0.83, 0.76, 0.87],
                          "se_gamma_s": [0.17, 0.01, 0.02, 0.01]})
    assert readme_tables.gamma_s_per_eps(lines) == (
        "Gamma_s = 0.83-0.87 at eps = 0.75, 0.95; 0.76 at 0.88; 0.36 +- 0.17 at 0.7")


def test_a_marker_shown_in_code_is_an_example_and_is_left_as_it_is(tmp_path):
    page = ('Write `<!--v constants.csv; constant == "a0"; value; .3g-->3.0<!--/v-->` to bind '
            'a0, which is <!--v constants.csv; constant == "a0"; value; .3g-->?<!--/v-->.\n'
            '```\n<!--v constants.csv; constant == "b"; value-->1<!--/v-->\n```\n')
    made = readme_tables.render(page, _tree(tmp_path, page, {"constants.csv": CONST})
                                / "docs" / "tables")
    assert made == page.replace("-->?<", "-->3.69<")


def test_a_query_can_read_the_runs_config(tmp_path):
    root = _tree(tmp_path, "<!--v constants.csv; se < @config['fit']['limit']; len(value); d-->"
                           "?<!--/v-->\n", {"constants.csv": CONST})
    (root / "docs" / "tables" / "provenance.json").write_text(
        json.dumps({"config": {"fit": {"limit": 0.005}}}))
    made = readme_tables.render((root / "README.md").read_text(), root / "docs" / "tables")
    assert "-->1<!--/v-->" in made


def test_the_runs_provenance_on_a_page_names_no_commit():
    # a page describes today's project: the commit that made the tables stays in
    # docs/tables/provenance.json, which the block links
    prov = json.loads((readme_tables.COMMITTED / "provenance.json").read_text())
    shown = readme_tables.provenance(readme_tables.COMMITTED)
    assert prov["git_commit"][:7] not in shown and "tables/provenance.json" in shown


def test_the_figures_the_pages_show_are_those_of_the_tables_run():
    assert readme_tables.check_figures() == []


def test_update_copies_the_runs_figures_and_check_names_one_changed_after(tmp_path):
    root = _tree(tmp_path / "repo", 'b = <!--v constants.csv; constant == "b"; value; .3g-->?'
                                    '<!--/v-->\n![f](docs/figures/f.png)\n')
    shown = root / "docs" / "figures"
    shown.mkdir()
    (shown / "f.png").write_bytes(b"old figure")
    (shown / "drawn_by_hand.png").write_bytes(b"not made by the workflow")
    results = _results(tmp_path)
    (results / "figures").mkdir()
    (results / "figures" / "f.png").write_bytes(b"the run's figure")
    (results / "figures" / "g.png").write_bytes(b"a figure no page shows")
    readme_tables.update(results, root)
    assert (shown / "f.png").read_bytes() == b"the run's figure"
    assert sorted(p.name for p in shown.iterdir()) == ["drawn_by_hand.png", "f.png",
                                                       "made_by.json"]
    assert readme_tables.check_figures(root) == []
    # a figure replaced after the update, or tables from another run, are named
    (shown / "f.png").write_bytes(b"edited")
    assert any("f.png" in p for p in readme_tables.check_figures(root))
    readme_tables.update(results, root)
    assert readme_tables.check_figures(root) == []
    prov = json.loads((root / "docs" / "tables" / "provenance.json").read_text())
    (root / "docs" / "tables" / "provenance.json").write_text(
        json.dumps({**prov, "git_commit": "another"}))
    assert any("another run" in p for p in readme_tables.check_figures(root))


def _runs(**columns):
    """run_costs.csv of three runs of one configuration (bench_workflow.py --runs 3 --costs)."""
    frame = pd.DataFrame({"configfile": "config/config.yaml", "cores": 2, "machine_cpus": 2,
                          "started_utc": ["2026-12-25T02:00:00Z", "2026-12-25T02:05:00Z",
                                          "2026-12-25T02:10:00Z"],
                          "wall_s": [214.0, 262.6, 256.2], "core_s": [416.4, 500.2, 480.0],
                          "kernel_core_s": [233.0, 270.0, 259.0], "peak_rss_mb": [707, 750, 720],
                          "results_disk_mb": [171, 171, 171],
                          "compile_core_s": [25.1, 25.1, 25.1]})
    return frame.assign(**columns)


def test_the_costs_of_several_runs_are_their_medians_and_ranges(tmp_path):
    (tmp_path / "run_costs.csv").write_text(_runs().to_csv(index=False))
    text = readme_tables.costs(tmp_path)
    # medians by hand: wall 256.2 s (4.27 min), CPU 480.0, kernels 259; the peak is the largest
    assert "4.3 min (256 s) on 2 cores: the median of 3 runs, which took 214-263 s" in text
    assert "480 core-s (0.13 core-hours), of which 259 in the simulation kernels: the median " \
           "of 3 runs, which took 416-500 core-s" in text
    assert "| peak memory | 750 MB" in text


def test_the_costs_refuse_runs_of_different_configurations(tmp_path):
    runs = _runs(configfile=["config/config.yaml", "config/ci.yaml", "config/config.yaml"])
    (tmp_path / "run_costs.csv").write_text(runs.to_csv(index=False))
    with pytest.raises(readme_tables.PageError, match="configfile"):
        readme_tables.costs(tmp_path)


def test_eq5_summary_gives_the_k1_and_the_other_periodic_orbits_apart():
    energy = pd.DataFrame({
        "gamma": [2.0, 1.5, 1.2, 1.1, 1.0, 0.5, 0.1],
        "true_attractor": ["chaotic", "chaotic", "periodic", "periodic", "periodic", "periodic",
                           "stuck"],
        "true_orbit_k": [0, 0, 0, 0, 1, 1, 0], "true_period": [0, 0, 4, 2, 1, 1, 0],
        "bias_eq5": [0.01, -0.012, -0.105, -0.136, -0.043, -0.166, -1.0],
        "bias_plate": [0.001, 0.002, -0.0008, -0.0006, 0.0, 0.0001, 0.0]})
    found, verdict = readme_tables.eq5_summary(energy)
    assert "chaotic, Gamma >= 1.5 (2 settings): within 1.2 %" in found
    assert "the k = 1 orbits (Gamma 0.5-1): -16.6 % to -4.3 %" in found
    assert "other periodic orbits (Gamma 1.1-1.2, 2-4 periods): -13.6 % to -10.5 %" in found
    assert verdict == ("holds within 1.2 % for Gamma >= 1.5; fails on the k = 1 orbits; "
                       "fails on other periodic orbits")
