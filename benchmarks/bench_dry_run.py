"""Time of `snakemake -n` on up-to-date runs, beside Snakemake's own start. Prints; asserts
nothing.

    uv run python benchmarks/bench_workflow.py --keep                 # a full run, kept
    uv run python benchmarks/bench_dry_run.py /tmp/bench_workflow_XXXX [OTHER_RUN ...]

Each RUN is a directory kept by ``bench_workflow.py --keep`` (a copy of the project with its own
package and its results, up to date); several are timed in turn, call by call, so that a
drift of the machine's speed falls on all of them. The floor is the same command on a
Snakefile with one empty rule in a temporary directory: Snakemake's own start (its imports,
its plugins, its command line), which no workflow can go below. Every call is a fresh process
with the environment's Python; byte-compiled files are written on a first call and used after
it, as in a user's checkout (PYTHONDONTWRITEBYTECODE is left out of the calls' environment).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def dry_run(cwd, configfile, env):
    """Seconds of one `snakemake -n` in ``cwd``; fails if it has something to do."""
    cmd = [sys.executable, "-m", "snakemake", "-n", "--quiet"]
    if configfile:
        cmd += ["--configfile", configfile]
    t0 = time.perf_counter()
    res = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    seconds = time.perf_counter() - t0
    if res.returncode != 0 or (configfile and "Nothing to be done" not in res.stdout):
        raise SystemExit(f"{cwd}: `snakemake -n` is not an up-to-date dry run:\n"
                         f"{res.stdout[-2000:]}\n{res.stderr[-2000:]}")
    return seconds


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path, help="runs kept by bench_workflow.py --keep")
    ap.add_argument("--repeat", type=int, default=7, help="calls of each (default 7)")
    args = ap.parse_args()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["SLURM_CONF"] = "/dev/null"  # no scontrol probe (see bench_workflow.py)
    targets = []
    for run in args.runs:
        meta = run / "bench.json"
        if not meta.is_file():
            ap.error(f"{run}: no bench.json (a directory kept by bench_workflow.py --keep)")
        configfile = json.loads(meta.read_text()).get("configfile", "config/config.yaml")
        targets.append((str(run), run, configfile, {**env, "PYTHONPATH": str(run / "src")}))
    with tempfile.TemporaryDirectory(prefix="bench_dry_run_") as floor:
        Path(floor, "Snakefile").write_text("rule all:\n    input: []\n")
        targets.append(("Snakemake's own start (an empty rule)", Path(floor), None, env))
        for _, cwd, configfile, e in targets:  # byte-compile, and check each is up to date
            dry_run(cwd, configfile, e)
        times = {name: [] for name, *_ in targets}
        for _ in range(args.repeat):
            for name, cwd, configfile, e in targets:
                times[name].append(dry_run(cwd, configfile, e))
    print(f"`snakemake -n`, {args.repeat} calls of each in turn, {os.cpu_count()} cores")
    print(f"{'best s':>7} {'median s':>9}  run")
    for name, t in times.items():
        print(f"{min(t):7.2f} {statistics.median(t):9.2f}  {name}")


if __name__ == "__main__":
    main()
