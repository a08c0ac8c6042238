"""The bifurcation diagram's runs (bouncing_bead.analysis.bifurcation): the recorded impacts of runs
settled on the period-1 orbit sit at its closed-form phase, the seeds derive from the point,
the table records what it was made from, and bad config values name their key."""

import math

import numpy as np
import pandas as pd
import pytest
import yaml

from bouncing_bead import pipeline
from bouncing_bead.analysis import bifurcation
from bouncing_bead.io import PROVENANCE_FIELDS, read_metadata
from bouncing_bead.pipeline import gamma_grid
from bouncing_bead.seeds import point_seed
from tests.support import ROOT

PROVENANCE = {"bouncing_bead_version": "test", "git_commit": "abc", "config_hash": "0" * 16,
              "snakemake_version": "none"}


def small_config(ci_config, **block):
    ci_config["bifurcation"] = {"eps": [0.7], "gamma": {"start": 1.1, "stop": 1.1, "step": 0.1},
                                "n_seeds": 8, "n_transient": 2000, "n_impacts": 16, **block}
    return ci_config


@pytest.fixture(scope="module")
def table_path(tmp_path_factory):
    cfg = small_config(yaml.safe_load((ROOT / "config/ci.yaml").read_text()))
    job = pipeline.bifurcation_params(cfg)
    path = tmp_path_factory.mktemp("bif") / "bifurcation.parquet"
    bifurcation.run_bifurcation(job, path, PROVENANCE, threads=1, log=lambda msg: None)
    return path, job, cfg


def test_runs_on_the_period_1_orbit_impact_at_its_closed_form_phase(table_path):
    path, job, _ = table_path
    t = pd.read_parquet(path)
    eps, gamma = 0.7, 1.1
    # written out here: -sin(theta*) = Gamma_1 / Gamma, cos(theta*) > 0
    theta = 2 * math.pi - math.asin(math.pi * (1 - eps) / (1 + eps) / gamma)
    on_k1 = t[(t["attractor"] == "periodic") & (t["period"] == 1) & (t["n_bounces"] == 1)]
    assert on_k1["replicate"].nunique() >= 4  # most drops end there at this point
    assert len(on_k1) == 16 * on_k1["replicate"].nunique()
    np.testing.assert_allclose(on_k1["phase"], theta, atol=1e-9, rtol=0)
    # the take-off velocity of the orbit, v* = pi k / Gamma (a flight of 2 pi k)
    np.testing.assert_allclose(on_k1["v_after"], math.pi / gamma, rtol=1e-9)
    # the runs elsewhere are not at that phase (another attractor coexists: a sticking cycle
    # or a longer orbit), so the test above is not vacuous
    others = t[~t.index.isin(on_k1.index)]
    assert len(others) == 0 or np.max(np.abs(others["phase"] - theta)) > 1e-3
    assert t["phase"].between(0, 2 * math.pi).all()


def test_the_table_records_what_it_was_made_from(table_path):
    path, job, cfg = table_path
    t = pd.read_parquet(path)
    meta = read_metadata(path)
    for key in PROVENANCE_FIELDS:
        assert meta[key] == PROVENANCE[key]
    assert bifurcation.read_job(path) == job
    assert job["base_seed"] == cfg["seed"] and job["cutoff"] == cfg["simulation"]["cutoff"]
    assert job["release_noise"] == cfg["simulation"]["release_noise"]
    assert float(meta["transient_seconds"]) > 0
    runs = t.groupby("replicate")["seed"].first()
    for r, seed in runs.items():
        assert seed == point_seed(0.7, 1.1, 0.0, r, base=cfg["seed"])
    assert list(t.columns) == list(bifurcation.COLUMNS)


def test_a_run_stuck_for_good_is_one_row_without_a_phase(ci_config):
    # Gamma < 1: a bead that sticks never leaves
    cfg = small_config(ci_config, eps=[0.5], gamma={"start": 0.6, "stop": 0.6, "step": 0.1},
                       n_seeds=3, n_transient=200)
    t, _ = bifurcation.simulate_bifurcation(pipeline.bifurcation_params(cfg), threads=1,
                                            log=lambda m: None)
    t = pd.DataFrame(t)
    stuck = t[t["attractor"] == "stuck"]
    assert len(stuck) >= 1 and stuck["phase"].isna().all()
    assert (stuck.groupby("replicate").size() == 1).all()
    assert set(t["replicate"]) == {0, 1, 2}


def test_the_config_files_keep_the_schemas_defaults_as_their_one_home():
    full = yaml.safe_load((ROOT / "config/config.yaml").read_text())["bifurcation"]
    assert full == pipeline.bifurcation_defaults()
    assert full["eps"] == [0.88, 0.95]
    ci = yaml.safe_load((ROOT / "config/ci.yaml").read_text())["bifurcation"]
    n_ci = len(gamma_grid(ci["gamma"])) * ci["n_seeds"] * len(ci["eps"])
    assert n_ci <= 100  # the CI grid stays small


@pytest.mark.parametrize("block, match", [
    ({"gamma": {"start": 2.0, "stop": 1.0, "step": 0.1}}, r"bifurcation\.gamma"),
    ({"eps": [1.2]}, r"bifurcation\.eps"),
    ({"eps": [0.88, 0.8800000001]}, r"bifurcation\.eps: values collide"),
    ({"n_impacts": 0}, r"bifurcation\.n_impacts"),
    ({"n_seeds": 1.5}, r"bifurcation\.n_seeds"),
    ({"n_transient": -1}, r"bifurcation\.n_transient"),
])
def test_bad_values_name_their_key(ci_config, block, match):
    with pytest.raises(ValueError, match=match):
        pipeline.bifurcation_params(small_config(ci_config, **block))


@pytest.mark.parametrize("edit, key, allowed", [
    (lambda b: b.update(n_impacts=0), "bifurcation.n_impacts", "impacts recorded per run"),
    (lambda b: b.update(n_seed=3), "bifurcation", "n_seeds"),
    (lambda b: b.update(eps=[1.5]), "bifurcation.eps", "1.5"),
])
def test_the_schema_names_the_key_of_a_bad_value(tmp_path, edit, key, allowed):

    cfg = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    edit(cfg["bifurcation"])
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError) as err:
        pipeline.check_config_file(path, ROOT / "workflow/schemas")
    msg = str(err.value)
    assert f"key {key}" in msg and allowed in msg, msg


def test_a_config_without_the_block_takes_the_schemas_defaults(tmp_path):

    cfg = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    del cfg["bifurcation"]
    path = tmp_path / "nob.yaml"
    path.write_text(yaml.safe_dump(cfg))
    checked = pipeline.check_config_file(path, ROOT / "workflow/schemas")
    assert checked["bifurcation"] == pipeline.bifurcation_defaults()
    job = pipeline.bifurcation_params(checked)
    assert len(job["gamma"]) == 251 and job["n_impacts"] == 100
    # the block's transient (the schema's 2000 here), not simulation.n_transient
    assert job["n_transient"] == 2000 != checked["simulation"]["n_transient"]
