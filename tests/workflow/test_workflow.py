"""The workflow end to end on the CI config, through Snakemake's real local executor, in a
temporary copy of the project; plus dry runs of partial targets and config checks."""

import os
import shutil
import struct
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

import bouncing_bead as bb
from bouncing_bead import paper, pipeline
from bouncing_bead.analysis import fit
from tests.support import CI_CONFIG, ROOT, copy_project, edited_ci_config, snakemake


def expected_runs(config, sweep):
    s = config["sweeps"][sweep]
    return (len(s["eps"]) * len(s["nu_c"]) * len(pipeline.gamma_grid(s["gamma"]))
            * s["n_seeds"])


def test_simulations_table_has_every_run_and_its_provenance(ci_run):
    path = ci_run / "results/tables/simulations.parquet"
    runs = pd.read_parquet(path)
    for sweep in CI_CONFIG["sweeps"]:
        assert (runs["sweep"] == sweep).sum() == expected_runs(CI_CONFIG, sweep)
    assert (runs["status"] == "ok").all()
    assert set(runs["attractor"]) <= {"chaotic", "periodic", "stuck", "sticking_cycle"}
    meta = {k.decode(): v.decode() for k, v in pq.read_schema(path).metadata.items()}
    for key in ("bouncing_bead_version", "git_commit", "config_hash", "snakemake_version"):
        assert meta[key]


def test_rows_are_the_simulation_of_their_own_parameter_point(ci_run):
    """Independent recomputation: seed from the point, the sweep's simulation settings (its
    overrides on top of `simulation`), then bb.simulate, bit for bit; the nu_c = 0 rows that
    the collisions sweep copied from the free sweep included."""
    runs = pd.read_parquet(ci_run / "results/tables/simulations.parquet")
    copied = runs[(runs["sweep"] == "collisions") & (runs["nu_c"] == 0)]
    sample = pd.concat([runs.sample(6, random_state=0), copied.sample(2, random_state=1)])
    for _, row in sample.iterrows():
        sweep = CI_CONFIG["sweeps"][row.sweep]
        sim = {**CI_CONFIG["simulation"], **sweep.get("simulation", {})}
        seed = bb.point_seed(row.eps, row.gamma, row.nu_c, row.replicate, base=CI_CONFIG["seed"])
        assert int(row.seed) == seed
        target = sim["target_rel_se"]
        r = bb.simulate(row.gamma, row.eps, n_periods=int(row.n_periods), nu_c=row.nu_c,
                        seed=seed, n_transient=sim["n_transient"], cutoff=sim["cutoff"],
                        n_batches=sim["n_batches"], h0_range=tuple(sim["h0_range"]),
                        release_noise=sim["release_noise"], eps_noise=sim["eps_noise"],
                        extrapolate_cycles=sim["extrapolate_cycles"],
                        target_rel_se=None if target is None
                        else pipeline.RUN_TARGET_MARGIN * target * sweep["n_seeds"] ** 0.5,
                        max_periods=sim["max_periods"] if target is not None else None)
        assert (r.mean_H, r.sem_H, r.n_collisions, r.attractor, r.periods_averaged) == (
            row.mean_H, row.sem_H, row.n_collisions, row.attractor, row.periods_averaged)


def test_constants_table_compares_every_constant_with_the_paper(ci_run):
    const = pd.read_csv(ci_run / "results/tables/constants.csv")
    assert list(const["constant"]) == list(fit.PAPER)
    assert set(const["verdict"]) <= set(fit.VERDICTS)
    for row in const.itertuples():
        assert (row.paper_value, row.paper_error) == fit.PAPER[row.constant]
        if np.isfinite(row.value):
            assert row.ci_low <= row.ci_high
    free = pd.read_csv(ci_run / "results/tables/constants_free.csv").set_index("constant")
    joint = const.set_index("constant")
    for k in ("a0", "b", "Gamma_s0"):  # the same fit and the same bootstrap draws
        assert free.loc[k, "value"] == pytest.approx(joint.loc[k, "value"], rel=1e-12)
        assert free.loc[k, "se"] == pytest.approx(joint.loc[k, "se"], rel=1e-12)
    sens = pd.read_csv(ci_run / "results/tables/sensitivity.csv")
    assert list(sens["variant"]) == ["default"] + [v["name"] for v in CI_CONFIG["sensitivity"]]


def test_figures_and_report_page_are_written(ci_run):
    for name in ("fig1", "fig4", "fig5", "gamma_s_nu_c", "nu_c_star", "gamma_s_eps", "b_nu_c",
                 "renewal_limit"):
        png = ci_run / f"results/figures/{name}.png"
        head = png.read_bytes()[:24]
        assert head[:8] == b"\x89PNG\r\n\x1a\n"
        width, height = struct.unpack(">II", head[16:24])
        assert width > 300 and height > 300
        assert (ci_run / f"results/figures/{name}.pdf").read_bytes()[:4] == b"%PDF"
    html = (ci_run / "results/report/comparison.html").read_text()
    assert "Provenance" in html and "config_hash" in html


def test_claims_cover_every_point_and_rate_of_the_collision_sweeps(ci_run):
    tables = ci_run / "results/tables"
    limit = pd.read_csv(tables / "renewal_limit.csv")
    sweeps = [CI_CONFIG["sweeps"][s] for s in ("collisions", "limit")]
    wanted = {(round(e, 9), round(g, 9)) for s in sweeps for e in s["eps"]
              for g in pipeline.gamma_grid(s["gamma"])}
    assert set(zip(limit["eps"].round(9), limit["gamma"].round(9), strict=True)) == wanted
    assert (limit["se_H"] < 1e-3 * limit["mean_H"]).all() and (limit["mean_H"] > 0).all()
    b = pd.read_csv(tables / "b_nu_c.csv")
    assert sorted(b["nu_c"]) == sorted({n for s in sweeps for n in s["nu_c"]})
    assert (b["b_ci_low"] <= b["b"]).all() and (b["b"] <= b["b_ci_high"]).all()
    claims = pd.read_csv(tables / "claims.csv")
    assert len(claims) == 8 and claims["verdict"].notna().all()
    impact_claims = claims[claims["claim"].str.match(r"C[123]:")]
    assert len(impact_claims) == 3
    assert impact_claims["verdict"].isin(["agrees", "disagrees", "undetermined"]).all()
    th = pd.read_csv(tables / "orbit_thresholds.csv")
    assert list(th["threshold"]) == list(paper.THRESHOLDS)


def test_second_run_has_nothing_to_do_and_its_planning_imports_no_kernel(ci_run):
    """A dry run on an up-to-date run finds nothing to do; planning it (the config's checks,
    the table checks, the job lists) imports neither numba nor the kernel's modules, which cost
    ~0.3 s at every Snakemake start (a SLURM job's included). -X importtime lists every module
    the real Snakemake process imported."""
    res = snakemake(ci_run, "-n", "--configfile", "config/ci.yaml")
    assert "Nothing to be done" in res.stdout + res.stderr
    res = snakemake(ci_run, "-n", "--configfile", "config/ci.yaml",
                    python_args=("-X", "importtime"))
    imported = {line.rsplit("|", 1)[-1].strip() for line in res.stderr.splitlines()
                if line.startswith("import time:")}
    assert "bouncing_bead.pipeline" in imported  # the listing is the planning's
    assert "numba" not in imported
    assert not imported & {"bouncing_bead.sim.loop", "bouncing_bead.sim.api",
                           "bouncing_bead._jit"}


def _planned_after_edit(run, module):
    """The jobs a dry run on the up-to-date ``run`` plans once the package module ``module``
    (a path under src/bouncing_bead) is edited (a comment added, the file newer than every
    output; Snakemake reruns nothing for a newer file whose content it has seen). The file,
    and its time, are put back after."""
    path = run / "src" / "bouncing_bead" / module
    text, before = path.read_text(), path.stat()
    path.write_text(text + "\n# an edit\n")
    ahead = time.time() + 60.0
    os.utime(path, (ahead, ahead))
    try:
        return jobs_of_dry_run(run)
    finally:
        path.write_text(text)
        os.utime(path, ns=(before.st_atime_ns, before.st_mtime_ns))


@pytest.mark.slow
def test_an_edit_of_a_stages_sources_reruns_its_jobs_and_no_other(ci_run):
    """The rules take their package sources through one stamp each (rule source_stamp): a
    changed plotting module reruns the stamps that hold it and the jobs that read them (the
    figures, the model variants' and the experiment's figures), never a simulation; a changed
    kernel module reruns the simulations."""
    jobs = _planned_after_edit(ci_run, "plots/_common.py")
    assert "figure" in jobs and "source_stamp" in jobs
    assert not {"kernels", "simulate", "fit", "fit_free", "experiment_analyse"} & set(jobs)
    jobs = _planned_after_edit(ci_run, "sim/sinusoid.py")
    assert jobs["simulate"] == len(pipeline.sweep_jobs(CI_CONFIG)) and "kernels" in jobs
    res = snakemake(ci_run, "-n", "--configfile", "config/ci.yaml")
    assert "Nothing to be done" in res.stdout + res.stderr


def test_another_directory_and_one_core_give_identical_rows(ci_run, tmp_path):
    other = copy_project(tmp_path)
    snakemake(other, "-j1", "results/tables/simulations.parquet", "--configfile",
              "config/ci.yaml")
    a = pd.read_parquet(ci_run / "results/tables/simulations.parquet")
    b = pd.read_parquet(other / "results/tables/simulations.parquet")
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def jobs_of_dry_run(cwd, target=None):
    """The jobs, by rule, of a dry run: of ``target`` with every job forced (-F), or (None)
    of the default target, as the outputs stand."""
    args = ("-F", target) if target else ()
    out = snakemake(cwd, "-n", *args, "--configfile", "config/ci.yaml").stdout
    counts = {}
    in_stats = False
    for line in out.splitlines():
        if line.startswith("Job stats"):
            in_stats = True
            continue
        parts = line.split()
        if in_stats and len(parts) == 2 and parts[1].isdigit():
            if parts[0] == "total":
                break
            counts[parts[0]] = int(parts[1])
    return counts


@pytest.fixture(scope="module")
def project(tmp_path_factory):
    return copy_project(tmp_path_factory.mktemp("dry"))


def test_fig1_needs_only_the_free_sweep(project):
    jobs = jobs_of_dry_run(project, "results/figures/fig1.png")
    n_free = len(CI_CONFIG["sweeps"]["free"]["eps"]) * len(CI_CONFIG["sweeps"]["free"]["nu_c"])
    # and the kernels' compile, which every simulation job waits for, and the stamps of the
    # package sources of the three stages (simulation, fit, figure)
    assert jobs == {"source_stamp": 3, "kernels": 1, "simulate": n_free, "aggregate_sweep": 1,
                    "fit_free": 1, "figure": 1}


@pytest.mark.parametrize("target", ["fig4", "constants"])
def test_named_targets_build_the_fits(project, target):
    jobs = jobs_of_dry_run(project, target)
    assert jobs["simulate"] == len(pipeline.sweep_jobs(CI_CONFIG))
    assert jobs["fit"] == 1 and "comparison" not in jobs


def broken_config(tmp_path, edit):
    return edited_ci_config(tmp_path, edit, "bad.yaml")


@pytest.mark.parametrize(
    "edit,key",
    [
        (lambda c: c["sweeps"]["free"].update(n_seed=3), "n_seed"),
        (lambda c: c["sweeps"]["free"].update(eps=[0.8, 1.2]), "1.2"),
        (lambda c: c["sweeps"]["collisions"].update(eps=[]), "eps"),
        (lambda c: c["sweeps"]["free"]["gamma"].update(step="fine"), "step"),
        (lambda c: c["fit"].update(gamma_range=[2.0, 1.0]), "fit.gamma_range"),
        (lambda c: c["figures"].update(fig4_eps=0.33), "figures.fig4_eps"),
        (lambda c: c["claims"].update(alpha=2.0), "alpha"),
    ],
)
def test_bad_config_stops_before_any_job_naming_the_key(project, tmp_path, edit, key):
    bad = broken_config(tmp_path, edit)
    res = snakemake(project, "-n", "--configfile", str(bad), check=False)
    assert res.returncode != 0
    assert key in res.stdout + res.stderr
    assert not (project / "results").exists()


def test_html_report_holds_every_figure_and_table(ci_run):
    snakemake(ci_run, "--report", "results/report.html", "--configfile", "config/ci.yaml")
    html = (ci_run / "results/report.html").read_text(errors="replace")
    for name in ("fig1.png", "fig4.png", "fig5.png", "fig2", "fig3", "constants.csv",
                 "sensitivity.csv", "comparison.html"):
        assert name in html, name


def test_recordings_given_as_user_files_give_the_synthetic_runs_energies(ci_run, tmp_path):
    """The real-recordings path: the CI run's synthetic recordings, copied to a user's data
    directory and listed in the config with their settings, are analysed like the synthetic
    ones (same detection, same Eq. (5) energies), without any ground truth."""
    user = copy_project(tmp_path / "user")
    manifest = pd.read_csv(ci_run / "results/experiment/synthetic/recordings.csv")
    entries = []
    for row in manifest.itertuples():
        dest = user / "data" / Path(row.file).name
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ci_run / row.file, dest)
        entries.append({"file": f"data/{dest.name}", "nu": float(row.nu),
                        "gamma": float(row.gamma), "direction": row.direction,
                        "diameter": float(row.diameter), "density": float(row.density)})
    cfg = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    cfg["experiment"].update(source="recordings", recordings=entries)
    (user / "config/user.yaml").write_text(yaml.safe_dump(cfg))
    snakemake(user, "-j2", "results/tables/experiment_energy.parquet", "--configfile",
              "config/user.yaml")
    assert not (user / "results/experiment/synthetic").exists()
    assert not (user / "results/experiment/recordings/truth").exists()
    ours = pd.read_parquet(user / "results/tables/experiment_energy.parquet")
    synth = pd.read_parquet(ci_run / "results/tables/experiment_energy.parquet")
    assert len(ours) == len(synth) == len(entries)
    for col in ("gamma", "n_detected", "mean_E_eq5", "mean_E_plate", "locked_k"):
        np.testing.assert_array_equal(ours[col].to_numpy(), synth[col].to_numpy(), err_msg=col)
    # the tables say which files, with which content, they were computed from
    import hashlib
    import json

    meta = pq.read_schema(user / "results/tables/experiment_energy.parquet").metadata
    listed = json.loads(meta[b"recordings"])
    assert [e["file"] for e in listed] == [e["file"] for e in entries]
    for e in listed:
        assert e["sha256"] == hashlib.sha256((user / e["file"]).read_bytes()).hexdigest()
    assert list(ours["sha256"]) == [e["sha256"] for e in listed]


def test_a_users_config_replaces_the_full_one_and_takes_the_schema_defaults(project, tmp_path):
    """--configfile is the whole config: a key it leaves out takes the schema's default, not
    config/config.yaml's value; a required key it leaves out stops the run before any job."""
    cfg = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    # schema default 1e-3, the regularised release of config/config.yaml
    del cfg["simulation"]["release_noise"]
    cfg["simulation"]["target_rel_se"] = None
    cfg["sweeps"]["free"].update(eps=[0.8], gamma={"start": 1.3, "stop": 1.3, "step": 0.1},
                                 n_periods=2000, n_seeds=2)
    path = tmp_path / "user.yaml"
    path.write_text(yaml.safe_dump(cfg))
    out = snakemake(project, "-j1", "results/sims/free/eps0.8_nuc0.parquet", "--configfile",
                    str(path))
    assert "extended by additional config" not in out.stdout + out.stderr
    rows = pd.read_parquet(project / "results/sims/free/eps0.8_nuc0.parquet")
    # a point where the bead sticks every few periods, so that the release noise has
    # releases to delay
    stuck = rows[rows["n_sticks"] > 0]
    assert len(stuck) > 0
    row = stuck.iloc[0]
    sim = cfg["simulation"]
    kw = dict(n_periods=2000, seed=int(row.seed), n_transient=sim["n_transient"],
              n_batches=sim["n_batches"], extrapolate_cycles=sim["extrapolate_cycles"])
    assert row.mean_H == bb.simulate(1.3, 0.8, **kw).mean_H  # the API's default: the same
    assert row.mean_H == bb.simulate(1.3, 0.8, **kw, release_noise=1e-3).mean_H
    assert row.mean_H != bb.simulate(1.3, 0.8, **kw, release_noise=0.0).mean_H
    # the row says how it was made
    assert (row.release_noise, row.eps_noise, bool(row.extrapolate_cycles)) == (1e-3, 0.0, True)
    assert np.isnan(row.target_rel_se) and np.isnan(row.max_periods)
    del cfg["sweeps"]["free"]["n_periods"]
    path.write_text(yaml.safe_dump(cfg))
    res = snakemake(project, "-n", "--configfile", str(path), check=False)
    assert res.returncode != 0
    assert "n_periods" in res.stdout + res.stderr
    assert "Nothing to be done" not in res.stdout + res.stderr


# -- issue 16 -------------------------------------------------------------------------------

def test_every_run_records_how_it_was_made(ci_run):
    """The simulation options are columns of the runs table, each run's own: a copied row the
    options of the run it was copied from."""
    runs = pd.read_parquet(ci_run / "results/tables/simulations.parquet")
    for sweep in CI_CONFIG["sweeps"]:
        sim = pipeline.sweep_simulation(CI_CONFIG, sweep)
        rows = runs[runs["sweep"] == sweep]
        assert (rows["release_noise"] == sim["release_noise"]).all(), sweep
        assert (rows["eps_noise"] == sim["eps_noise"]).all(), sweep
        assert (rows["extrapolate_cycles"] == sim["extrapolate_cycles"]).all(), sweep
        assert (rows["cutoff"] == sim["cutoff"]).all(), sweep
    # collisions' nu_c = 0 runs are copies of free's: they record free's run target (the same
    # number as collisions' own in this config), its nu_c > 0 runs that of its own jobs
    coll = runs[runs["sweep"] == "collisions"]
    free_target = pipeline.job_params(CI_CONFIG, "free", "0.8", "0")["target_rel_se"]
    own_target = pipeline.job_params(CI_CONFIG, "collisions", "0.8", "0.1")["target_rel_se"]
    assert (coll.loc[coll["nu_c"] == 0, "target_rel_se"] == free_target).all()
    assert (coll.loc[coll["nu_c"] > 0, "target_rel_se"] == own_target).all()
    det = runs[runs["sweep"] == "deterministic"]
    assert det["target_rel_se"].isna().all() and det["max_periods"].isna().all()


def test_every_estimate_lies_in_the_middle_of_its_bootstrap_distribution(ci_run):
    """With the set of fitted points fixed in every resample, the bootstrap distribution is
    centred on the estimate: each lies inside its central 60 %."""
    const = pd.read_csv(ci_run / "results/tables/constants.csv")
    assert (const["n_bootstrap"] >= 15).all()
    for row in const.itertuples():
        assert 0.2 <= row.percentile <= 0.8, (row.constant, row.percentile)
        assert row.ci_low <= row.value <= row.ci_high, row.constant
        assert row.syst_low <= row.value <= row.syst_high, row.constant
    assert set(const["verdict"]) <= set(fit.VERDICTS)


def test_the_report_says_what_it_was_made_from_and_refuses_another_config(ci_run, tmp_path):
    page = (ci_run / "results/report/comparison.html").read_text()
    head = page.split("<h2>")[0]
    assert "config/ci.yaml" in head and "Reduced configuration" in head
    other = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    other["seed"] = 8
    path = tmp_path / "other.yaml"
    path.write_text(yaml.safe_dump(other))
    res = snakemake(ci_run, "--report", str(tmp_path / "r.html"), "--configfile", str(path),
                    check=False)
    out = res.stdout + res.stderr
    assert res.returncode != 0 and not (tmp_path / "r.html").exists()
    assert "config/ci.yaml" in out and str(path) in out


def recordings_dry_run(project, tmp_path, model_line):
    cfg = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    files = []
    for i, gamma in enumerate((1.2, 2.0)):
        f = tmp_path / f"rec{i}.csv"
        f.write_text("time_s,signal\n")  # only existence and format are checked at parse
        files.append({"file": str(f), "nu": 60.0, "gamma": gamma, "direction": "down",
                      "mass": 0.004})
    cfg["experiment"].update(source="recordings", recordings=files)
    if model_line is not None:
        cfg["experiment"]["model_line"] = model_line
    path = tmp_path / f"rec_{model_line}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    out = snakemake(project, "-n", "-F", "experiment", "--configfile", str(path)).stdout
    return {line.split()[0]: int(line.split()[1]) for line in
            out.split("Job stats")[1].split("total")[0].splitlines()
            if len(line.split()) == 2 and line.split()[1].isdigit()}


@pytest.mark.parametrize("model_line", [None, "paper", "none", "fit"])
def test_own_recordings_run_no_simulation_sweep_unless_the_fit_is_drawn(project, tmp_path,
                                                                        model_line):
    jobs = recordings_dry_run(project, tmp_path, model_line)
    if model_line == "fit":  # only the nu_c = 0 sweep and its fit
        assert jobs["simulate"] == len(CI_CONFIG["sweeps"]["free"]["eps"])
        assert jobs["fit_free"] == 1 and "fit" not in jobs
    else:  # default for recordings: the paper's constants
        assert "simulate" not in jobs and "fit_free" not in jobs and "fit" not in jobs
    assert jobs["experiment_figures"] == 1


def test_a_misspelt_key_is_a_short_error(project, tmp_path):
    bad = broken_config(tmp_path, lambda c: c.update(sweep=c.pop("sweeps")))
    res = snakemake(project, "-n", "--configfile", str(bad), check=False)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert "unknown key(s): sweep" in out and "allowed here" in out and str(bad) in out
    assert len(out.splitlines()) <= 20, out
