"""A user's own study (config/examples/): run end to end in a directory of its own with
Snakemake's --directory, as docs/configuration.md says, in a copy of the project. Nothing is
written under the project's results/; the study's outputs are where it was told to write them,
with the grid its config names and the schema's defaults for every key it leaves out."""

import re

import pandas as pd
import yaml

from bouncing_bead import pipeline
from tests.support import ROOT, copy_project, snakemake

STUDY = "config/examples/collisions.yaml"


def documented_command():
    """The study's command as docs/configuration.md gives it (the page is what a user runs)."""
    page = (ROOT / "docs/configuration.md").read_text()
    found = re.findall(r"^uv run snakemake (.*--configfile " + re.escape(STUDY) + r".*)$",
                       page, flags=re.M)
    assert found, f"docs/configuration.md shows no command for {STUDY}"
    return found[0].split("#")[0].split()


def test_the_example_study_runs_apart_from_results(tmp_path):
    project = copy_project(tmp_path / "project")
    args = documented_command()
    where = args[args.index("--directory") + 1]
    snakemake(project, *args)

    assert not (project / "results").exists()  # the shipped results/ is untouched
    out = project / where / "results"
    assert {"fig1", "fig4", "fig5", "constants"} <= set(args)
    for name in ("fig1", "fig4", "fig5"):
        for ext in ("png", "pdf"):
            assert (out / f"figures/{name}.{ext}").stat().st_size > 0
    # the runs are the grid of the study's own config, not config/config.yaml's
    study = yaml.safe_load((ROOT / STUDY).read_text())
    runs = pd.read_parquet(out / "tables/simulations.parquet")
    for sweep in ("free", "collisions"):
        s = study["sweeps"][sweep]
        rows = runs[runs["sweep"] == sweep]
        assert sorted(rows["eps"].unique()) == sorted(s["eps"])
        assert sorted(rows["nu_c"].unique()) == sorted(s["nu_c"])
        assert sorted(rows["gamma"].round(9).unique()) == list(
            pipeline.gamma_grid(s["gamma"]).round(9))
        assert len(rows) == (len(s["eps"]) * len(s["nu_c"]) * len(pipeline.gamma_grid(s["gamma"]))
                             * s["n_seeds"])
        assert (rows["n_periods"] == s["n_periods"]).all()
    # every key it leaves out takes the schema's default (not config/config.yaml's value)
    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    assert "fit" not in study and "n_bootstrap" in schema["properties"]["fit"]["properties"]
    n_boot = schema["properties"]["fit"]["properties"]["n_bootstrap"]["default"]
    constants = pd.read_csv(out / "tables/constants.csv")
    assert (constants["n_bootstrap"] == n_boot).all()
    assert set(constants["constant"]) >= {"a0", "b", "Gamma_s0", "nu_c_star_prefactor", "a_star"}
    assert constants["value"].notna().all()  # every constant is determined by this grid
    sim_defaults = schema["properties"]["simulation"]["properties"]
    assert (runs["cutoff"] == sim_defaults["cutoff"]["default"]).all()
    assert (runs["n_transient"] == sim_defaults["n_transient"]["default"]).all()


def test_a_cutoff_beyond_a_plate_period_stops_the_workflow_with_the_reason(tmp_path):
    project = copy_project(tmp_path / "project")
    cfg = yaml.safe_load((ROOT / STUDY).read_text())
    cfg["simulation"]["cutoff"] = 10
    path = tmp_path / "cutoff.yaml"
    path.write_text(yaml.safe_dump(cfg))
    res = snakemake(project, "-n", "fig1", "--configfile", str(path), "--directory",
                    "studies/cutoff", check=False)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert "simulation.cutoff" in out and "plate period" in out
    assert not (project / "results").exists()
    assert not (project / "studies/cutoff/results").exists()
