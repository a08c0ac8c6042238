"""Helpers shared by the test modules (imported by them and by conftest.py): the project
copy and the Snakemake call of the end-to-end tests, and the brute-force root search that the
simulator's oracle tests compare against."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
CI_CONFIG = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
COPIED = ["Snakefile", "workflow", "config", "profiles", "src"]


def edited_ci_config(tmp_path, edit, name="edited.yaml"):
    """config/ci.yaml changed by ``edit`` (a function of the dict), written to tmp_path/name."""
    cfg = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    edit(cfg)
    path = tmp_path / name
    path.write_text(yaml.safe_dump(cfg))
    return path


def copy_project(dest):
    dest.mkdir(parents=True, exist_ok=True)
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / name)
    return dest


# The SLURM executor plugin probes `scontrol show config` when Snakemake starts; where the SLURM
# client is installed but no controller answers, that costs ~9 s per call. Local runs do not use
# SLURM, so they point it at an empty config, which makes scontrol fail at once.
LOCAL_ENV = {**os.environ, "SLURM_CONF": "/dev/null"}


def snakemake(cwd, *args, check=True, timeout=600, env=None, python_args=()):
    cmd = [sys.executable, *python_args, "-m", "snakemake", *args]
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                         env=LOCAL_ENV if env is None else env)
    if check and res.returncode != 0:
        raise AssertionError(f"{cmd} failed:\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}")
    return res




def wait_until(condition, timeout, what, proc=None, poll=0.01):
    """Wait until ``condition()`` is true, at most ``timeout`` seconds; fail naming ``what`` was
    awaited (and, if ``proc`` is given, as soon as that process has ended without it). Returns
    the condition's value. No fixed sleep: it returns as soon as the condition holds."""
    import time

    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the process ended (exit status {proc.returncode}) before "
                                 f"{what}")
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(poll)


def read_line(stream, timeout, what):
    """The next line of the pipe ``stream`` (a process's stdout), at most ``timeout`` seconds:
    fails naming ``what`` was awaited if none comes, or if the pipe closes first."""
    import selectors
    import time

    deadline = time.monotonic() + timeout
    with selectors.DefaultSelector() as sel:
        sel.register(stream, selectors.EVENT_READ)
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(f"timed out after {timeout} s waiting for {what}")
            if sel.select(left):
                line = stream.readline()
                if not line:
                    raise AssertionError(f"the pipe closed before {what}")
                return line


def gap(gamma, h, v, theta, s):
    return h + v * s - 0.5 * s * s / gamma - np.cos(theta + s)


def brute_first_root(gamma, h, v, theta, s0, s_max, step=1e-4):
    """First root of the gap in [s0, s_max] by a dense grid, refining every cell whose curvature
    bound |f''| <= 1 + 1/gamma allows a dip below zero between two positive samples."""
    m = 1.0 + 1.0 / gamma
    s = np.arange(s0, s_max + step, step)
    f = gap(gamma, h, v, theta, s)
    suspicious = (f[1:] <= 0) | (np.minimum(f[:-1], f[1:]) - m * step**2 / 8 <= 0)
    for i in np.flatnonzero(suspicious):
        a, b = s[i], s[i + 1]
        if f[i] <= 0:
            return a
        fine = np.linspace(a, b, 2001)
        ff = gap(gamma, h, v, theta, fine)
        neg = np.flatnonzero(ff <= 0)
        if len(neg):
            j = neg[0]
            lo, hi = fine[j - 1], fine[j]
            for _ in range(60):  # bisection to machine precision
                mid = 0.5 * (lo + hi)
                if gap(gamma, h, v, theta, mid) > 0:
                    lo = mid
                else:
                    hi = mid
            return hi
    return -1.0
