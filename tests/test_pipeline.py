"""The workflow's steps as functions (bouncing_bead.pipeline), without Snakemake: the grid, the
config checks, the job parameters, the copy of runs shared by two sweeps, the aggregation."""

import math
import os
import subprocess
import sys

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import bouncing_bead as bb
from bouncing_bead import pipeline
from tests import support


def test_gamma_grid_is_inclusive_and_free_of_arange_drift():
    g = pipeline.gamma_grid({"start": 0.8, "stop": 3.0, "step": 0.05})
    assert len(g) == 45 and g[0] == 0.8 and g[-1] == 3.0
    assert 1.15 in g  # 0.8 + 7 * 0.05 is 1.1500000000000001 without the rounding
    with pytest.raises(ValueError, match="step > 0"):
        pipeline.gamma_grid({"start": 1.0, "stop": 2.0, "step": 0.0})


def test_adaptive_target_of_a_run_is_the_points_target_times_sqrt_n_seeds(ci_config):
    job = pipeline.job_params(ci_config, "free", "0.8", "0")
    n = ci_config["sweeps"]["free"]["n_seeds"]
    assert job["target_rel_se"] == pytest.approx(
        pipeline.RUN_TARGET_MARGIN * ci_config["simulation"]["target_rel_se"] * math.sqrt(n))
    det = pipeline.job_params(ci_config, "deterministic", "0.8", "0")
    assert det["release_noise"] == 0.0 and det["target_rel_se"] is None


def test_the_collisions_sweep_copies_its_nu_c_0_runs_only_from_an_identical_free_job(ci_config):
    assert pipeline.reuse_source(ci_config, "collisions", "0.8", "0") == ("free", "0.8", "0")
    assert pipeline.reuse_source(ci_config, "collisions", "0.8", "0.1") is None
    assert pipeline.reuse_source(ci_config, "free", "0.8", "0") is None
    # the deterministic sweep has other simulation settings: nothing to copy from free
    assert pipeline.reuse_source(ci_config, "deterministic", "0.8", "0") is None
    # shorter runs cannot stand in for longer ones, longer ones can for shorter ones
    ci_config["sweeps"]["collisions"]["n_periods"] += 1
    assert pipeline.reuse_source(ci_config, "collisions", "0.8", "0") is None
    ci_config["sweeps"]["collisions"]["n_periods"] -= 2
    assert pipeline.reuse_source(ci_config, "collisions", "0.8", "0") == ("free", "0.8", "0")
    # other physics (here the impact noise) never
    ci_config["sweeps"]["collisions"]["simulation"] = {"eps_noise": 1e-6}
    assert pipeline.reuse_source(ci_config, "collisions", "0.8", "0") is None


def test_copied_runs_are_the_runs_a_direct_simulation_gives(ci_config, tmp_path):
    for sweep in ("free", "collisions"):
        ci_config["sweeps"][sweep].update(n_periods=500, n_seeds=2)
    ci_config["sweeps"]["free"]["gamma"] = {"start": 1.0, "stop": 2.0, "step": 0.5}
    ci_config["sweeps"]["collisions"]["gamma"] = {"start": 1.5, "stop": 2.5, "step": 0.5}
    free = pipeline.job_params(ci_config, "free", "0.8", "0")
    pipeline.run_sweep_job(free, tmp_path / "free.parquet", log=lambda m: None)
    coll = pipeline.job_params(ci_config, "collisions", "0.8", "0")
    assert coll["reuse"] == ("free", "0.8", "0")
    messages = []
    copied = pipeline.run_sweep_job(coll, tmp_path / "coll.parquet", reuse=tmp_path /
                                    "free.parquet", log=messages.append)
    assert "2 runs simulated, 4 copied" in messages[0]  # gamma 1.5, 2.0 copied; 2.5 not
    direct = pipeline.run_sweep_job({**coll, "reuse": None}, tmp_path / "direct.parquet",
                                    log=lambda m: None)
    for key, col in direct.items():
        np.testing.assert_array_equal(copied[key], col, err_msg=key)
    assert set(copied["sweep"]) == {"collisions"}


def test_check_config_names_the_key(ci_config):
    ci_config["simulation"]["max_periods"] = None
    with pytest.raises(ValueError, match="simulation.max_periods"):
        pipeline.check_config(ci_config)
    ci_config["simulation"]["max_periods"] = 10
    with pytest.raises(ValueError, match=r"max_periods: 10 is below sweeps\.\w+\.n_periods = 3000"):
        pipeline.check_config(ci_config)


def test_the_model_is_checked_by_name_and_the_sinusoid_only_parts_are_refused(ci_config):
    sim = ci_config["simulation"]
    sim["plate_harmonics"] = [{"k": 3, "amplitude": 0.2, "phase": 0.0}]
    with pytest.raises(ValueError, match=r"config key simulation \(plate_harmonics.*sum k\^2"):
        pipeline.check_config(ci_config)
    sim["plate_harmonics"] = [{"k": 3, "amplitude": 0.03, "phase": 0.5}]
    assert "limit" in ci_config["sweeps"]
    with pytest.raises(ValueError, match=r"config key sweeps.limit: .*Markov chain"):
        pipeline.check_config(ci_config)
    del ci_config["sweeps"]["limit"]
    pipeline.check_config(ci_config)
    sim["plate_harmonics"] = []
    sim["restitution"] = {"law": "viscoelastic", "u_ref": None}
    with pytest.raises(ValueError, match="needs the drive frequency nu"):
        pipeline.check_config(ci_config)
    sim["nu"] = 60.0
    pipeline.check_config(ci_config)


def test_a_jobs_runs_are_made_with_the_configs_model(ci_config, tmp_path):
    """The model reaches the kernel: the job's table records it, and its runs are the API's
    with the same model."""
    ci_config["simulation"].update(plate_harmonics=[{"k": 2, "amplitude": 0.02, "phase": 1.0}],
                                   restitution={"law": "viscoelastic", "u_ref": 0.2}, nu=50.0)
    ci_config["sweeps"]["free"].update(n_periods=300, n_seeds=2,
                                       gamma={"start": 1.5, "stop": 2.0, "step": 0.5})
    job = pipeline.job_params(ci_config, "free", "0.8", "0")
    out = pipeline.run_sweep_job({**job, "reuse": None}, tmp_path / "free.parquet",
                                 log=lambda m: None)
    assert set(out["plate_harmonics"]) == {"[[2, 0.02, 1.0]]"}
    same = {k: job[k] for k in ("n_transient", "cutoff", "n_batches", "max_events_per_period",
                                "release_noise", "eps_noise", "extrapolate_cycles",
                                "target_rel_se", "max_periods")}
    r = bb.simulate(float(out["gamma"][0]), 0.8, n_periods=300, seed=int(out["seed"][0]),
                    h0_range=tuple(job["h0_range"]), **same, plate_harmonics=[(2, 0.02, 1.0)],
                    restitution={"law": "viscoelastic", "u_ref": 0.2}, nu=50.0)
    assert r.mean_H == out["mean_H"][0] and r.restitution_b == out["restitution_b"][0]


def test_aggregate_keeps_every_column_sorts_and_refuses_other_schemas(tmp_path):
    rows = dict(sweep=["free", "free"], eps=[0.9, 0.8], nu_c=[0.0, 0.0], gamma=[2.0, 1.0],
                replicate=[0, 0], new_observable=[1.5, 2.5])
    pq.write_table(pa.table(rows), tmp_path / "a.parquet")
    out = tmp_path / "all.parquet"
    pipeline.aggregate([tmp_path / "a.parquet"], out, {"git_commit": "x"})
    table = pq.read_table(out)
    assert table["new_observable"].to_pylist() == [2.5, 1.5]  # sorted by eps, not dropped
    pq.write_table(pa.table({k: v for k, v in rows.items() if k != "new_observable"}),
                   tmp_path / "b.parquet")
    with pytest.raises(ValueError, match="b.parquet has columns"):
        pipeline.aggregate([tmp_path / "a.parquet", tmp_path / "b.parquet"], out, {})


def test_convergence_job_runs_every_level_with_the_deterministic_release_first(ci_config,
                                                                               tmp_path):
    ci_config["convergence"].update(n_seeds=2, n_periods=300)
    job = pipeline.convergence_params(ci_config, "release_noise")
    assert job["levels"][0] == 0.0 and job["levels"][1:] == ci_config["convergence"][
        "release_noise"]
    pipeline.run_convergence_job(job, tmp_path / "c.parquet", log=lambda m: None)
    runs = pq.read_table(tmp_path / "c.parquet").to_pandas()
    assert len(runs) == len(job["levels"]) * len(job["points"]) * 2
    assert set(runs.loc[runs["level"] == 0, "form"]) == {"deterministic"}
    # a row is the simulation of its point at its level
    row = runs[runs["level"] == job["levels"][-1]].iloc[0]
    r = bb.simulate(row.gamma, row.eps, n_periods=300, seed=int(row.seed),
                    n_transient=job["n_transient"], n_batches=job["n_batches"],
                    release_noise=row.level, extrapolate_cycles=job["extrapolate_cycles"])
    assert r.mean_H == row.mean_H


@pytest.mark.parametrize("sweep", ["free", "collisions", "deterministic"])
def test_a_fitted_sweep_with_one_seed_is_refused(ci_config, sweep):
    ci_config["sweeps"][sweep]["n_seeds"] = 1
    with pytest.raises(ValueError, match=rf"sweeps\.{sweep}\.n_seeds: 1 gives no error"):
        pipeline.check_config(ci_config)


def test_a_fit_range_without_points_is_refused_when_parsed(ci_config):
    ci_config["fit"]["gamma_range"] = [2.6, 3.0]  # the CI grids stop at 2.5
    with pytest.raises(ValueError, match=r"fit\.gamma_range: \[2\.6, 3\] holds 0 of the 7 "):
        pipeline.check_config(ci_config)


def test_recordings_are_checked_when_parsed(ci_config, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ci_config["experiment"]["source"] = "recordings"
    ci_config["experiment"]["recordings"] = [{"file": "a.csv"}, {"file": "b.txt"}]
    with pytest.raises(ValueError, match=r"recordings\[0\]\.file = 'a.csv': no such file"):
        pipeline.check_recordings(ci_config)
    (tmp_path / "a.csv").write_text("time_s,signal\n")
    (tmp_path / "b.txt").write_text("")
    with pytest.raises(ValueError, match=r"recordings\[1\]\.file = 'b.txt': unknown format"):
        pipeline.check_recordings(ci_config)
    ci_config["experiment"]["recordings"] = [{"file": "a.csv"}]
    (path, size, mtime), = pipeline.check_recordings(ci_config)
    assert (path, size) == ("a.csv", len("time_s,signal\n"))


# -- issue 16: what a user's own config gets ---------------------------------------------------

def user_config(tmp_path, edit):
    from tests.support import edited_ci_config

    return edited_ci_config(tmp_path, edit, "user.yaml")


def test_a_config_without_a_simulation_block_gets_the_recommended_release(tmp_path):
    """The schema's defaults are config/config.yaml's recommendations, not the paper's
    deterministic release: the CI config without its simulation block runs regularised and
    adaptive, and warns of nothing."""
    from tests.support import ROOT

    path = user_config(tmp_path, lambda c: c.pop("simulation"))
    cfg = pipeline.check_config_file(path, ROOT / "workflow/schemas")
    full = pipeline.load_config_file(ROOT / "config/config.yaml")["simulation"]
    for key in ("release_noise", "eps_noise", "extrapolate_cycles", "target_rel_se",
                "max_periods", "cutoff", "n_transient", "n_batches", "h0_range"):
        assert cfg["simulation"][key] == full[key], key
    assert pipeline.config_warnings(cfg) == []
    # the API and the CLI take the same defaults from the same schema
    from bouncing_bead.sim.api import MODEL_KEYWORDS

    assert MODEL_KEYWORDS["release_noise"] == full["release_noise"]
    assert bb.simulate.__kwdefaults__["extrapolate_cycles"] is full["extrapolate_cycles"]
    from bouncing_bead import cli

    args = cli.build_parser().parse_args(["simulate", "--gamma", "2", "--eps", "0.8"])
    assert (args.release_noise, args.extrapolate_cycles, args.periods) == (
        full["release_noise"], True, bb.simulate.__kwdefaults__["n_periods"])


def test_the_deterministic_release_of_a_fitted_sweep_warns_naming_the_key(tmp_path):
    from tests.support import ROOT

    path = user_config(tmp_path, lambda c: c["simulation"].update(release_noise=0.0))
    cfg = pipeline.check_config_file(path, ROOT / "workflow/schemas")
    warnings = pipeline.config_warnings(cfg)
    assert len(warnings) == 2  # free and collisions; the named deterministic sweep does not
    assert all(w.startswith("simulation.release_noise = 0") for w in warnings)
    assert "sweeps.free" in warnings[0] and "sweeps.collisions" in warnings[1]
    # the shipped CI config: only the named variant is deterministic, no warning
    assert pipeline.config_warnings(pipeline.check_config_file(
        ROOT / "config/ci.yaml", ROOT / "workflow/schemas")) == []


@pytest.mark.parametrize("edit, key, allowed", [
    (lambda c: c.update(sweep=c.pop("sweeps")), "(top level)", "sweeps"),
    (lambda c: c["sweeps"]["free"].update(n_seed=3), "sweeps.free", "n_seeds"),
    (lambda c: c["fit"].update(ensemble="mode"), "fit.ensemble", "median"),
    (lambda c: c["experiment"]["detect"].update(threshold_sigma="six"),
     "experiment.detect.threshold_sigma", "six"),
])
def test_a_config_error_is_a_few_lines_naming_the_key_and_the_file(tmp_path, edit, key, allowed):
    from tests.support import ROOT

    path = user_config(tmp_path, edit)
    with pytest.raises(ValueError) as err:
        pipeline.check_config_file(path, ROOT / "workflow/schemas")
    msg = str(err.value)
    assert len(msg.splitlines()) <= 15, msg
    assert f"key {key}" in msg and str(path) in msg and allowed in msg


@pytest.mark.parametrize("trim", ["none", "blocks", "keys"])
def test_validate_config_fills_and_checks_as_snakemakes_validate(trim):
    """pipeline.validate_config (the schemas read by libyaml) gives the config that
    snakemake.utils.validate gives (the same defaults filled in, the same types), for the two
    shipped configs as they are, without whole blocks, and without keys inside blocks; and it
    refuses what Snakemake's refuses."""
    import copy

    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate

    from tests.support import ROOT

    schemas = ROOT / "workflow/schemas"
    for name in ("config.yaml", "ci.yaml"):
        cfg = pipeline.load_config_file(ROOT / "config" / name)
        if trim == "blocks":
            for block in ("seed", "simulation", "sensitivity", "claims", "bifurcation",
                          "model_variants"):
                cfg.pop(block, None)
            for block in ("bead", "ramp", "sensor", "detect", "figures"):
                cfg["experiment"].pop(block, None)
        elif trim == "keys":
            for block in ("simulation", "claims", "bifurcation"):
                cfg[block] = dict(list(cfg[block].items())[:1])
            cfg["experiment"].pop("detect")
            cfg["experiment"]["sensor"] = {}
        theirs, ours = copy.deepcopy(cfg), copy.deepcopy(cfg)
        validate(theirs, str(schemas / "config.schema.yaml"))
        validate(theirs["experiment"], str(schemas / "experiment.schema.yaml"))
        pipeline.validate_config(ours, schemas)
        assert ours == theirs
        assert repr(ours) == repr(theirs)  # the same types (1 is not 1.0 in a repr)
    bad = pipeline.load_config_file(ROOT / "config/ci.yaml")
    bad["simulation"]["cutoff"] = "small"
    with pytest.raises(WorkflowError):
        validate(copy.deepcopy(bad), str(schemas / "config.schema.yaml"))
    with pytest.raises(ValueError, match="small"):
        pipeline.validate_config(bad, schemas)


BLAS_THREADS = """
import os
import numpy as np
a = np.random.default_rng(0).random((600, 600))
for _ in range(3):
    a = a @ a / 600.0
print(len(os.listdir("/proc/self/task")))
"""


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="counts threads in /proc")
def test_a_job_of_the_workflow_runs_its_blas_in_one_thread():
    """A process with the environment the workflow gives its jobs (``one_blas_thread``) does a
    matrix product in its own thread: no other thread is started. Without it, on more than one
    core, OpenBLAS starts one per core: the variable set is the one this BLAS reads."""
    bare = {k: v for k, v in os.environ.items()
            if k not in pipeline.JOB_ENVIRONMENT and k not in ("OMP_NUM_THREADS",
                                                               "MKL_NUM_THREADS")}

    def threads(env):
        out = subprocess.run([sys.executable, "-c", BLAS_THREADS], env=env, check=True,
                             capture_output=True, text=True, timeout=120).stdout
        return int(out.split()[-1])

    saved = dict(os.environ)
    try:
        pipeline.one_blas_thread()
        job_env = dict(os.environ)
    finally:
        os.environ.clear()
        os.environ.update(saved)
    assert threads(job_env) == 1
    if (os.cpu_count() or 1) > 1:
        assert threads(bare) > 1


REPLACED_METHOD = """
import inspect
from snakemake.scheduling.job_scheduler import JobScheduler
from bouncing_bead import pipeline
original = JobScheduler._schedule_reevalutation
print(inspect.getsource(original))
print("CALLERS", inspect.getsource(JobScheduler.schedule).count("self._schedule_reevalutation("))
pipeline.one_pending_reevaluation()
first = JobScheduler._schedule_reevalutation
pipeline.one_pending_reevaluation()
print("REPLACED", first is not original and JobScheduler._schedule_reevalutation is first)
"""


def test_the_scheduler_method_replaced_is_the_rate_limiters_wake_up():
    """``one_pending_reevaluation`` replaces, once, the method of the pinned Snakemake that
    starts a timer thread releasing the scheduler's semaphore, called by its scheduling loop
    (for the rate limiter and for queue input): if Snakemake changes it, this fails and the
    replacement must be reviewed (in a fresh process, where the class is Snakemake's own)."""
    out = subprocess.run([sys.executable, "-c", REPLACED_METHOD], check=True,
                         capture_output=True, text=True, timeout=120,
                         env=support.LOCAL_ENV).stdout
    body, rest = out.split("CALLERS")
    assert "threading.Timer(" in body and "self._open_jobs.release()" in body
    assert body.count("\n") <= 8  # the whole method: a timer that releases, nothing more
    assert rest.split()[0] == "2"
    assert rest.split()[-1] == "True"


def test_one_pending_reevaluation_per_delay():
    """Fifty requests for the same wake-up while it is pending start one timer and release the
    semaphore once; a request after it fired, or for another delay, starts its own."""
    import threading

    from bouncing_bead.pipeline import run

    class Scheduler:
        def __init__(self):
            self._open_jobs = threading.Semaphore(0)

    s = Scheduler()
    before = threading.active_count()
    for _ in range(50):
        run._reevaluate_once(s, 0.3)
    assert threading.active_count() - before == 1
    assert s._open_jobs.acquire(timeout=10)
    assert not s._open_jobs.acquire(timeout=0.6)  # one release for the fifty
    run._reevaluate_once(s, 0.05)
    run._reevaluate_once(s, 0.1)  # another delay: a wake-up of its own
    assert s._open_jobs.acquire(timeout=10) and s._open_jobs.acquire(timeout=10)
    assert not s._open_jobs.acquire(timeout=0.3)
    run._reevaluate_once(s, 0.05)  # fired: the next request starts a new one
    assert s._open_jobs.acquire(timeout=10)
