"""Wall time of the workflow, the share of it spent outside the simulation kernels, the
collisions simulated and the precision reached.

    uv run python benchmarks/bench_workflow.py                       # full config, ~5-10 min
    uv run python benchmarks/bench_workflow.py --configfile config/ci.yaml

Runs `snakemake -j CORES` from an empty results/ in a temporary copy of the project, then
reads the seconds each simulation job spent inside the kernels (recorded in the metadata of
its parquet file as kernel_seconds) and the per-job wall times of the `benchmark:` files, and
prints: total wall time, kernel core-seconds, and the share of the available core-seconds
(wall x cores) spent outside the kernels (Snakemake, interpreter start, imports, I/O, fits,
figures, experiment); the collisions of all runs and the plate periods simulated and added
from exact cycles (early stop); and the relative standard error of the Fig. 1 points (free
sweep, fit range) against simulation.target_rel_se. Asserts nothing.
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
    kernel = sum(float((pq.read_schema(p).metadata or {}).get(b"kernel_seconds", 0.0))
                 for p in sims)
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
    runs = pd.read_parquet(work / "results/tables/simulations.parquet")
    ext = runs["periods_extrapolated"].sum()
    print(f"runs: {len(runs)}; collisions counted {runs['n_collisions'].sum():.3e}; periods "
          f"averaged {runs['periods_averaged'].sum():.3e}, of which {ext:.3e} "
          f"({100 * ext / runs['periods_averaged'].sum():.1f} %) added from exact cycles")
    import yaml

    cfg = yaml.safe_load((work / args.configfile).read_text())
    lo, hi = cfg["fit"]["gamma_range"]
    pts = pd.read_csv(work / "results/tables/points_free.csv")
    pts = pts[(pts["gamma"] >= lo - 1e-9) & (pts["gamma"] <= hi + 1e-9) & (pts["n_seeds"] > 1)]
    rel = pts["sem"] / pts["H"]
    target = cfg["simulation"].get("target_rel_se")
    print(f"Fig. 1 points in Gamma [{lo}, {hi}] with >= 2 runs: {len(pts)}; relative standard "
          f"error median {100 * rel.median():.2f} %, max {100 * rel.max():.2f} %"
          + (f"; {int((rel <= target).sum())} at or below the target {100 * target:g} %"
             if target else ""))
    print("per rule (jobs, sum of job wall seconds):")
    print(jobs.agg(["count", "sum"]).to_string())
    if args.keep:
        print(f"kept {work}")
    else:
        shutil.rmtree(work)


if __name__ == "__main__":
    main()
