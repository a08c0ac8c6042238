"""Failure modes of the workflow, end to end through Snakemake's local executor, each in a
temporary copy of the project on a reduced CI config: a run killed with SIGKILL in the middle of
the simulations and rerun, an unwritable results/tables, a missing or corrupt recording, a point
that cannot finish within its event budget, experiment-schema violations, and the provenance of
every table (docs/troubleshooting.md quotes the messages a user sees)."""

import base64
import hashlib
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

import bouncing_bead as bb
from bouncing_bead import io, pipeline
from bouncing_bead.analysis import thresholds
from tests.support import CI_CONFIG, LOCAL_ENV, ROOT, copy_project, wait_until

SMALL = "config/small.yaml"
PROVENANCE_FIELDS = ("bouncing_bead_version", "git_commit", "config_hash", "snakemake_version")


def small_config():
    """The CI config cut down to 4 short simulation jobs, a 3-setting ramp, 5 bootstraps."""
    cfg = yaml.safe_load(yaml.safe_dump(CI_CONFIG))
    grid = {"start": 1.0, "stop": 2.5, "step": 0.5}
    cfg["sweeps"]["free"].update(eps=[0.8, 0.9], gamma=grid, n_periods=1000, n_seeds=2)
    cfg["sweeps"]["collisions"].update(eps=[0.8], nu_c=[0.0, 1.0], gamma=grid,
                                       n_periods=1000, n_seeds=2)
    cfg["sweeps"].pop("limit")  # one eps with collisions: the claims are "undetermined"
    cfg["fit"]["n_bootstrap"] = 5
    cfg["sensitivity"] = cfg["sensitivity"][:1]
    cfg["figures"].update(fig4_eps=0.8, fig5_eps=[0.8], fig5_nu_c=[0.0, 1.0])
    exp = cfg["experiment"]
    exp["ramp"].update(gamma_max=2.0, gamma_min=1.0, step=1.0, duration=0.2, wait=0.1, settle=0.1)
    exp["figures"]["fig2"] = [{"gamma": 2.0, "direction": "down"}]
    exp["figures"]["detection"].update(gamma=2.0, start=0.0, duration=0.1)
    return cfg


@pytest.fixture(scope="session")
def env():
    """Environment of the Snakemake processes: test_workflow's (no ~9 s SLURM probe)."""
    return dict(LOCAL_ENV)


def new_project(dest, cfg=None):
    """A copy of the project with ``cfg`` (default: the small config) as config/small.yaml."""
    copy_project(dest)
    (dest / SMALL).write_text(yaml.safe_dump(cfg or small_config()))
    return dest


def smk_cmd(*args):
    # targets first: --configfile takes every following word
    return [sys.executable, "-m", "snakemake", *args, "--configfile", SMALL]


def smk(cwd, env, *args, check=True, timeout=300):
    res = subprocess.run(smk_cmd(*args), cwd=cwd, env=env, capture_output=True, text=True,
                         timeout=timeout)
    if check and res.returncode != 0:
        raise AssertionError(f"snakemake {args} failed:\n{res.stdout[-3000:]}\n"
                             f"{res.stderr[-3000:]}")
    return res


def jobs_run(res, rule):
    return sum(line.strip() in (f"rule {rule}:", f"localrule {rule}:")
               for line in (res.stdout + res.stderr).splitlines())


def digests(root):
    """SHA-256 of every file under root/results, logs and benchmarks left out."""
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted((root / "results").rglob("*")) if p.is_file()
            and p.relative_to(root).parts[1] not in ("logs", "benchmarks")}


def leftovers(root):
    return sorted(str(p) for p in (root / "results").rglob("*") if ".tmp" in p.name)


TARGETS = ("results/tables/provenance.json", "results/report/comparison.html")


@pytest.fixture(scope="module")
def reference(tmp_path_factory, env):
    """An uninterrupted run of every table, provenance.json and the comparison page."""
    work = new_project(tmp_path_factory.mktemp("reference"))
    smk(work, env, "-j2", *TARGETS)
    return work


# -- interrupted runs -----------------------------------------------------------------------

def recorded_complete(work, output):
    """Snakemake has recorded the job of ``output`` as finished (metadata, no incomplete mark)."""
    key = base64.urlsafe_b64encode(output.encode()).decode()
    return ((work / output).exists() and (work / ".snakemake/metadata" / key).exists()
            and not (work / ".snakemake/incomplete" / key).exists())


def test_sigkill_during_simulations_then_rerun_gives_the_uninterrupted_tables(
        reference, tmp_path, env):
    work = new_project(tmp_path)
    sims = [f"results/sims/{s}/eps{e}_nuc{n}.parquet"
            for s, e, n in pipeline.sweep_jobs(small_config())]
    target = "results/tables/constants.csv"
    proc = subprocess.Popen(smk_cmd("-j2", target), cwd=work, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        wait_until(lambda: any(recorded_complete(work, s) for s in sims), 120,
                   "a simulation job recorded as finished", proc=proc, poll=0.005)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    done = [s for s in sims if recorded_complete(work, s)]
    present = [s for s in sims if (work / s).exists()]
    assert done and len(present) < len(sims), (done, present)
    for s in present:  # whatever lies at an output path is whole
        pq.read_table(work / s)
    mtimes = {s: (work / s).stat().st_mtime_ns for s in done}
    before = digests(work)

    # SIGKILL leaves Snakemake's lock behind: the same command refuses, says how, keeps all
    res = smk(work, env, "-j2", target, check=False)
    assert res.returncode != 0
    assert "--unlock" in res.stdout + res.stderr
    assert digests(work) == before

    smk(work, env, "--unlock")
    res = smk(work, env, "-j2", target)
    assert 0 < jobs_run(res, "simulate") <= len(sims) - len(done)
    assert {s: (work / s).stat().st_mtime_ns for s in done} == mtimes  # not recomputed
    assert leftovers(work) == []
    for table in ("simulations.parquet", "runs_free.parquet", "runs_collisions.parquet"):
        pd.testing.assert_frame_equal(pd.read_parquet(work / "results/tables" / table),
                                      pd.read_parquet(reference / "results/tables" / table),
                                      check_exact=True)
    for table in ("constants.csv", "sensitivity.csv", "nu_c_star.csv", "lines.csv"):
        ours, ref = (root / "results/tables" / table for root in (work, reference))
        assert ours.read_bytes() == ref.read_bytes(), table
        pd.testing.assert_frame_equal(pd.read_csv(ours), pd.read_csv(ref), check_exact=True)


# -- unwritable results ---------------------------------------------------------------------

def test_unwritable_results_tables_names_the_path_and_overwrites_nothing(reference, tmp_path,
                                                                         env):
    """We run as root, for whom permission bits do not count: the directory is made immutable
    (chattr +i) where the file system allows it, else replaced by a file."""
    work = tmp_path / "work"
    shutil.copytree(reference, work, symlinks=True)
    tables = work / "results/tables"
    (tables / "provenance.json").unlink()
    before = digests(work)
    immutable = shutil.which("chattr") is not None and subprocess.run(
        ["chattr", "+i", str(tables)], capture_output=True).returncode == 0
    try:
        if immutable:  # found before any job: one line naming the directory
            target, culprit = "results/tables/provenance.json", "results/tables/"
            expected = "cannot write in results/tables/: Operation not permitted"
        else:  # Snakemake finds a file where a directory should be
            shutil.move(tables, work / "tables.moved")
            tables.write_text("not a directory\n")
            target, culprit = "results/tables/provenance.json", "results/tables/"
            expected = "Not a directory: 'results/tables/"
        res = smk(work, env, "-j1", target, check=False)
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(tables)], check=True)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert expected in out, out[-3000:]
    assert culprit in out
    if immutable:
        assert "Traceback" not in out and len(out.splitlines()) <= 8, out
    if not immutable:
        tables.unlink()
        shutil.move(work / "tables.moved", tables)
    assert digests(work) == before
    assert leftovers(work) == []


# -- tables changed behind the workflow's back ----------------------------------------------

def test_truncated_tables_are_moved_aside_and_one_ordinary_run_rebuilds_them(reference,
                                                                              tmp_path, env):
    """A truncated simulations.parquet and a truncated CSV: the next ordinary run names them,
    moves them to results/corrupt/ (never deleted) and rebuilds every table as it was."""
    work = tmp_path / "work"
    shutil.copytree(reference, work, symlinks=True)
    tables = work / "results/tables"
    broken = {"simulations.parquet": 2000, "constants.csv": 100}
    for name, size in broken.items():
        os.truncate(tables / name, size)
    res = smk(work, env, "-j2", *TARGETS)
    out = res.stdout + res.stderr
    for name, size in broken.items():
        assert f"results/tables/{name} has {size} bytes" in out, out[-3000:]
        kept = list((work / "results/corrupt").glob(f"{name}.*"))
        assert len(kept) == 1 and kept[0].stat().st_size == size
    for p in sorted(tables.iterdir()):
        if p.is_file() and p.name != "provenance.json":
            assert p.read_bytes() == (reference / "results/tables" / p.name).read_bytes(), p
    assert leftovers(work) == []
    # and nothing more to do
    assert "Nothing to be done" in smk(work, env, "-n", *TARGETS).stdout


def tree(root):
    """Every path under root, directories included, with its size and mtime (ns); Snakemake's
    own state (.snakemake/: its I/O cache, written by -n too) left out."""
    return {str(p.relative_to(root)): (p.lstat().st_size, p.lstat().st_mtime_ns)
            for p in sorted(root.rglob("*")) if p.relative_to(root).parts[0] != ".snakemake"}


def test_a_dry_run_changes_no_file_and_names_the_corrupt_table(reference, tmp_path, env):
    """The command a cautious user trusts to change nothing: on a truncated table, -n moves
    nothing (no file or directory of the project changes: not the table, not results/corrupt/,
    not the directories the writability probe would write in), and says on stderr, in one
    line, which table a run would set aside and which rule would rerun."""
    work = tmp_path / "work"
    shutil.copytree(reference, work, symlinks=True)
    os.truncate(work / "results/tables/constants.csv", 100)
    before = tree(work)
    res = smk(work, env, "-n", *TARGETS)
    assert tree(work) == before
    lines = [line for line in res.stderr.splitlines() if "constants.csv has 100 bytes" in line]
    assert len(lines) == 1, res.stderr[-3000:]
    assert "a run would move it to results/corrupt/ and rerun rule fit that writes it" in lines[0]
    assert "this dry run moves nothing" in lines[0]
    assert not (work / "results/corrupt").exists()


# -- bad recordings ---------------------------------------------------------------------------

def recordings_config(files):
    cfg = small_config()
    cfg["experiment"]["source"] = "recordings"
    cfg["experiment"]["recordings"] = [
        {"file": f, "nu": 60.0, "gamma": 1.5, "direction": "down", "mass": 0.004} for f in files]
    return cfg


def test_unknown_recording_path_stops_before_any_job(tmp_path, env):
    work = new_project(tmp_path, recordings_config(["data/no_such_recording.csv"]))
    res = smk(work, env, "-n", "results/tables/experiment_thresholds.csv", check=False)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert ("experiment.recordings[0].file = 'data/no_such_recording.csv': no such file"
            in out)
    assert not (work / "results").exists()


def test_a_missing_recording_after_a_synthetic_run_is_an_error_not_old_results(reference, env,
                                                                                tmp_path):
    """The trap: with the synthetic run's results on disk, a recordings config whose file does
    not exist must stop, never answer 'Nothing to be done' with the synthetic analysis."""
    cfg = recordings_config(["data/typo.csv"])
    path = tmp_path / "user.yaml"
    path.write_text(yaml.safe_dump(cfg))
    res = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--configfile", str(path)],
                         cwd=reference, env=env, capture_output=True, text=True, timeout=300)
    out = res.stdout + res.stderr
    assert res.returncode != 0 and "'data/typo.csv': no such file" in out
    assert "Nothing to be done" not in out
    # a file that exists: the analysis runs on it, under results/experiment/recordings/,
    # never on the synthetic recordings of results/experiment/synthetic/
    (reference / "data").mkdir(exist_ok=True)
    good = reference / "data/typo.csv"
    pd.DataFrame({"time_s": np.arange(6000) / 60000.0, "signal": np.zeros(6000)}).to_csv(
        good, index=False)
    try:
        res = subprocess.run([sys.executable, "-m", "snakemake", "-n",
                              "results/tables/experiment_energy.parquet", "--configfile",
                              str(path)],
                             cwd=reference, env=env, capture_output=True, text=True, timeout=300)
        out = res.stdout + res.stderr
        assert res.returncode == 0, out[-2000:]
        assert "rule experiment_manifest" in out and "rule experiment_analyse" in out
        assert "results/experiment/recordings/analysis/events.parquet" in out
    finally:
        good.unlink()


def test_corrupt_recording_fails_its_job_naming_file_and_problem(tmp_path, env):
    work = new_project(tmp_path, recordings_config(["data/good.csv", "data/bad.csv"]))
    (work / "data").mkdir()
    t = np.arange(3000) / 60000.0
    pd.DataFrame({"time_s": t, "signal": np.sin(2 * np.pi * 60 * t)}).to_csv(
        work / "data/good.csv", index=False)
    bad = pd.DataFrame({"time_s": t, "signal": np.sin(2 * np.pi * 60 * t)})
    bad.loc[17, "signal"] = np.nan
    bad.to_csv(work / "data/bad.csv", index=False)
    res = smk(work, env, "-j1", "results/tables/experiment_thresholds.csv", check=False)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert ("recording 'data/bad.csv': column 'signal' has 1 NaN, infinite or non-numeric "
            "value(s), the first at row 17") in out
    assert "Error in rule experiment_analyse" in out
    for p in ("results/experiment/recordings/analysis/events.parquet",
              "results/experiment/recordings/analysis/settings.parquet",
              "results/tables/experiment_events.parquet",
              "results/tables/experiment_thresholds.csv"):
        assert not (work / p).exists(), p
    assert leftovers(work) == []
    assert (work / "data/bad.csv").exists() and (work / "data/good.csv").exists()


# -- a point that cannot finish -----------------------------------------------------------------

def test_point_over_its_event_budget_fails_its_job_naming_point_and_keys(tmp_path, env):
    """Just above Gamma = 1 a bead dropped from h = 1 chatters, ~60 bounces per period at
    eps = 0.9: a budget of 1 event per period cannot hold it."""
    cfg = small_config()
    cfg["simulation"].update(max_events_per_period=1, h0_range=[1.0, 1.0])
    cfg["sweeps"]["free"].update(eps=[0.9], gamma={"start": 1.01, "stop": 1.01, "step": 0.1},
                                 n_periods=2000, n_seeds=4)
    work = new_project(tmp_path, cfg)
    out_path = "results/sims/free/eps0.9_nuc0.parquet"
    res = smk(work, env, "-j1", out_path, check=False)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert "SimulationBudgetError: sweeps.free job eps=0.9, nu_c=0" in out
    assert "stopped early: event_budget" in out
    assert "gamma=" in out and "1.01" in out
    assert "simulation.max_events_per_period (now 1)" in out and "simulation.cutoff" in out
    assert not (work / out_path).exists()
    assert leftovers(work) == []


# -- schema of the experiment section ---------------------------------------------------------

@pytest.mark.parametrize(
    "edit,key",
    [
        (lambda e: e.update(source="recordings", recordings=[{"nu": 60.0, "gamma": 1.0}]),
         "'file' is a required property"),
    ],
)
def test_bad_experiment_config_stops_before_any_job(tmp_path, env, edit, key):
    cfg = small_config()
    edit(cfg["experiment"])
    work = new_project(tmp_path, cfg)
    res = smk(work, env, "-n", check=False)
    assert res.returncode != 0
    assert key in res.stdout + res.stderr
    assert not (work / "results").exists()


# -- provenance ---------------------------------------------------------------------------------

def used_config():
    """The config Snakemake ran with: the small config alone (--configfile replaces
    config/config.yaml, it is not merged onto it), the schemas' defaults filled in (as
    common.smk does)."""
    from snakemake.utils import validate

    cfg = small_config()
    validate(cfg, str(ROOT / "workflow/schemas/config.schema.yaml"))
    validate(cfg["experiment"], str(ROOT / "workflow/schemas/experiment.schema.yaml"))
    return cfg


def test_every_table_records_its_provenance(reference):
    import snakemake

    tables = reference / "results/tables"
    doc = json.loads((tables / "provenance.json").read_text())
    expected = {
        "bouncing_bead_version": bb.__version__,
        "git_commit": "unknown",  # a temporary copy, outside git
        "config_hash": io.config_hash(used_config()),
        "snakemake_version": snakemake.__version__,
    }
    assert {k: doc[k] for k in PROVENANCE_FIELDS} == expected
    assert io.config_hash(doc["config"]) == expected["config_hash"]
    names = sorted(p.name for p in tables.iterdir()
                   if p.is_file() and p.name != "provenance.json")
    assert sorted(doc["tables"]) == names
    # the threshold variant's tables were made from the config with its own eps
    variant_cfg = used_config()
    variant_cfg["experiment"]["eps"] = thresholds.best_eps(
        tolerance=variant_cfg["claims"]["threshold_tolerance"])[0]
    expected_variant = {**expected, "config_hash": io.config_hash(variant_cfg)}
    assert any("threshold_eps" in name for name in names)
    for name in names:
        entry = doc["tables"][name]
        assert entry["sha256"] == io.file_sha256(tables / name), name
        if name.endswith(".parquet"):
            want = expected_variant if "threshold_eps" in name else expected
            assert io.read_metadata(tables / name) | want == io.read_metadata(tables / name)
            assert entry["embedded"] == want, name
        else:
            pd.read_csv(tables / name)  # CSV readers need nothing special
    html = (reference / "results/report/comparison.html").read_text()
    for k, v in expected.items():
        assert f"<b>{k}</b>: {v}" in html


def test_provenance_outside_git_and_inside(tmp_path):
    assert io.git_commit(tmp_path) == "unknown"
    commit = io.git_commit(ROOT)
    if commit != "unknown":
        assert len(commit.removesuffix("-dirty")) == 40


def test_stale_temporary_file_of_a_killed_writer_is_removed(tmp_path):
    out = tmp_path / "t.csv"
    stale = tmp_path / ".t.csv.abc123.tmp"
    other = tmp_path / ".u.csv.abc123.tmp"
    stale.write_text("half")
    other.write_text("someone else's")
    io.write_csv(pd.DataFrame({"a": [1]}), out)
    assert not stale.exists() and other.exists()
    assert pd.read_csv(out)["a"].tolist() == [1]
    assert not stat.S_ISDIR(out.stat().st_mode)


def test_stale_temporary_record_of_a_killed_writer_is_removed(tmp_path):
    # killed between renaming the output into place and renaming its record (seen in CI)
    out = tmp_path / "t.csv"
    records = io.record_path(out).parent
    records.mkdir()
    stale = records / ".t.csv.json.n0ifcypb.tmp"
    other = records / ".u.csv.json.n0ifcypb.tmp"
    stale.write_text("{")
    other.write_text("{")
    io.write_csv(pd.DataFrame({"a": [1]}), out)
    assert not stale.exists() and other.exists()
    assert sorted(p.name for p in records.iterdir()) == [other.name, "t.csv.json"]
    assert io.check_table(out) is None


# -- Ctrl-C ---------------------------------------------------------------------------------

def test_ctrl_c_stops_the_simulations_at_once_and_keeps_the_finished_jobs(tmp_path, env):
    """Three simulation jobs of ~20 s each, one at a time. After the first has finished, one
    SIGINT (Ctrl-C) must stop the run while the second runs, far sooner than the second would
    end, and the first job must stay finished: a dry run then lists only the other two."""
    cfg = small_config()
    cfg["simulation"].update(target_rel_se=None, extrapolate_cycles=False)
    cfg["sweeps"]["free"].update(eps=[0.9, 0.91, 0.92], n_seeds=2, n_periods=10**8,
                                 gamma={"start": 2.0, "stop": 2.0, "step": 0.1})
    work = new_project(tmp_path, cfg)
    target = "results/tables/runs_free.parquet"
    proc = subprocess.Popen(smk_cmd("-j1", target), cwd=work, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    sims = work / "results/sims/free"
    logs = work / "results/logs/simulate/free"
    try:
        # the first job has finished, and the second has started: its log file is open
        wait_until(lambda: sims.exists() and list(sims.glob("*.parquet")), 240,
                   "the first simulation job to finish", proc=proc, poll=0.05)
        wait_until(lambda: len(list(logs.glob("*.log"))) >= 2, 60,
                   "the second simulation job to start (its log file)", proc=proc)
    except AssertionError:
        proc.kill()
        proc.communicate(timeout=60)
        raise
    assert len(list(sims.glob("*.parquet"))) == 1, "the second job ended before the signal"
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=60)
    stopped = time.monotonic() - t0
    assert proc.returncode != 0
    assert stopped < 10.0, f"took {stopped:.1f} s to stop; a job takes ~20 s"
    finished = sorted(sims.glob("*.parquet"))
    assert len(finished) == 1
    assert recorded_complete(work, str(finished[0].relative_to(work)))
    res = smk(work, env, "-n", target)
    assert jobs_run(res, "simulate") == 2
    assert leftovers(work) == []
