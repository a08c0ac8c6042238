"""Wall time of the workflow and the share of it spent outside the simulation kernels.

    uv run python benchmarks/bench_workflow.py                       # full config, ~5-10 min
    uv run python benchmarks/bench_workflow.py --configfile config/ci.yaml

Runs `snakemake -j CORES` from an empty results/ in a temporary copy of the project, then
reads the seconds each simulation job spent inside the kernels (recorded in the metadata of
its parquet file as kernel_seconds) and the per-job wall times of the `benchmark:` files, and
prints: total wall time, kernel core-seconds, and the share of the available core-seconds
(wall x cores) spent outside the kernels (Snakemake, interpreter start, imports, I/O, fits,
figures, experiment). Asserts nothing.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--configfile", default="config/config.yaml")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="bench_workflow_"))
    for name in ("Snakefile", "workflow", "config", "profiles", "src"):
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, work / name)
    env = {**os.environ, "SLURM_CONF": "/dev/null"}  # skip the SLURM plugin's scontrol probe
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "snakemake", "-j", str(args.cores), "-q",
                    "--configfile", args.configfile], cwd=work, env=env, check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    sims = list((work / "results/sims").rglob("*.parquet"))
    kernel = sum(float(pq.read_schema(p).metadata[b"kernel_seconds"]) for p in sims)
    rows = []
    for tsv in (work / "results/benchmarks").rglob("*.tsv"):
        rule = tsv.relative_to(work / "results/benchmarks").parts[0].removesuffix(".tsv")
        rows.append((rule, float(pd.read_csv(tsv, sep="\t")["s"].iloc[0])))
    jobs = pd.DataFrame(rows, columns=["rule", "seconds"]).groupby("rule")["seconds"]
    print(f"config {args.configfile}, {args.cores} cores, {os.cpu_count()} on the machine")
    print(f"wall time of `snakemake -j{args.cores}` from empty results/: {wall:.1f} s")
    print(f"simulation kernels: {kernel:.1f} core-s in {len(sims)} jobs")
    print(f"available: {wall * args.cores:.1f} core-s; outside the kernels: "
          f"{100 * (1 - kernel / (wall * args.cores)):.1f} %")
    print("per rule (jobs, sum of job wall seconds):")
    print(jobs.agg(["count", "sum"]).to_string())
    if args.keep:
        print(f"kept {work}")
    else:
        shutil.rmtree(work)


if __name__ == "__main__":
    main()
