"""The workflow used as a Snakemake ``module`` of another Snakefile: run from a directory of
the user's own, with the config given by the ``module`` directive, it reads its sources,
schemas, scripts and captions from its own directory, writes its outputs under the user's
results/, and gives the tables of a direct run."""

import importlib.util

import pytest
import yaml

from tests.support import CI_CONFIG, ROOT, copy_project, snakemake

_spec = importlib.util.spec_from_file_location("compare_results",
                                               ROOT / "tools" / "compare_results.py")
compare_results = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compare_results)

WRAPPER = """\
configfile: "my_config.yaml"


module bead:
    snakefile:
        "{snakefile}"
    config:
        config


use rule * from bead
"""


@pytest.fixture(scope="module")
def module_run(tmp_path_factory):
    """The project copied to bead/ (the module, as a user would keep it), a user's directory
    run/ holding only a wrapper Snakefile and its config (config/ci.yaml's content), and the
    run of that wrapper."""
    root = tmp_path_factory.mktemp("module")
    bead = copy_project(root / "bead")
    run = root / "run"
    run.mkdir()
    (run / "my_config.yaml").write_text(yaml.safe_dump(CI_CONFIG))
    (run / "Snakefile").write_text(WRAPPER.format(snakefile=bead / "Snakefile"))
    res = snakemake(run, "-j2")
    return bead, run, res


@pytest.mark.slow
def test_the_workflow_as_a_module_gives_the_tables_of_a_direct_run(module_run, ci_run):
    bead, run, _ = module_run
    assert (run / "results/report/comparison.html").is_file()
    assert not (bead / "results").exists(), "a module must write under the user's directory"
    problems = compare_results.compare(ci_run / "results", run / "results")
    assert problems == []
    assert not compare_results.new_tables(ci_run / "results", run / "results")


@pytest.mark.slow
def test_the_module_records_its_config_and_reads_its_own_files(module_run):
    bead, run, res = module_run
    doc = yaml.safe_load((run / "results/tables/provenance.json").read_text())
    assert doc["config_files"] == ["my_config.yaml"]
    assert doc["full_configuration"] is False  # compared with the module's config/config.yaml
    # the module's package sources are inputs by absolute path: none is looked for in run/
    assert "MissingInputException" not in res.stdout + res.stderr
    for name in ("src", "workflow", "config"):
        assert not (run / name).exists()


@pytest.mark.slow
def test_the_module_is_up_to_date_after_its_run_and_reports(module_run, tmp_path):
    _, run, _ = module_run
    res = snakemake(run, "-n")
    assert "Nothing to be done" in res.stdout + res.stderr
    snakemake(run, "--report", str(tmp_path / "report.html"))
    html = (tmp_path / "report.html").read_text(errors="replace")
    assert "comparison.html" in html and "fig1" in html


@pytest.mark.slow
def test_a_module_config_that_fails_the_schema_names_the_key(tmp_path):
    bead = copy_project(tmp_path / "bead")
    run = tmp_path / "run"
    run.mkdir()
    bad = yaml.safe_load(yaml.safe_dump(CI_CONFIG))
    bad["simulation"]["cutoff"] = "small"
    (run / "my_config.yaml").write_text(yaml.safe_dump(bad))
    (run / "Snakefile").write_text(WRAPPER.format(snakefile=bead / "Snakefile"))
    res = snakemake(run, "-n", check=False)
    assert res.returncode != 0
    assert "simulation.cutoff" in res.stdout + res.stderr
