"""The CI config through Snakemake's SLURM executor plugin on a real SLURM cluster, compared
with a local run. Needs the cluster of .ci/slurm/start.sh; run with `uv run pytest -m slurm`."""

import os
import shutil
import subprocess

import pandas as pd
import pytest

from tests.support import ROOT, copy_project, snakemake

pytestmark = pytest.mark.slurm
TARGET = "results/tables/simulations.parquet"


@pytest.fixture(scope="module")
def cluster():
    if shutil.which("sbatch") is None:
        pytest.fail("sbatch not found: run .ci/slurm/install.sh and .ci/slurm/start.sh first")
    res = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True, timeout=20)
    if res.returncode != 0 or not ({"idle", "mixed", "allocated"} & set(res.stdout.split())):
        pytest.fail(f"no idle SLURM node (sinfo: {res.stdout!r} {res.stderr!r}); run "
                    ".ci/slurm/start.sh")


def test_slurm_run_equals_local_run(cluster, tmp_path):
    local = copy_project(tmp_path / "local")
    snakemake(local, "-j2", TARGET, "--configfile", "config/ci.yaml")
    remote = copy_project(tmp_path / "slurm")
    res = subprocess.run(
        ["bash", str(ROOT / ".ci/slurm/run_workflow.sh"), "config/ci.yaml", TARGET],
        cwd=remote, capture_output=True, text=True, timeout=1200,
        env={**os.environ, "BB_SLURM_RUN_TIMEOUT": "900"},
    )
    assert res.returncode == 0, res.stdout[-4000:] + res.stderr[-4000:]
    # the simulations really ran as SLURM jobs, bundled by the group "simulate"
    logs = list((remote / ".snakemake/slurm_logs").rglob("*.log"))
    assert any("group_simulate" in str(p) for p in logs), logs
    a = pd.read_parquet(local / TARGET)
    b = pd.read_parquet(remote / TARGET)
    pd.testing.assert_frame_equal(a, b, check_exact=True)
