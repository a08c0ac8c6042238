"""Wall time of the workflow, the share of it spent outside the simulation kernels, the
collisions simulated and the precision reached.

    uv run python benchmarks/bench_workflow.py                       # full config, ~5-10 min
    uv run python benchmarks/bench_workflow.py --configfile config/ci.yaml
    uv run python benchmarks/bench_workflow.py --runs 3 --baseline ../old-checkout   # 3 pairs

Runs `snakemake -j CORES` from an empty results/ in a temporary copy of the project (its own
package, compiled anew as in a fresh clone), then
reads the seconds each simulation job spent inside the kernels (recorded in the metadata of
its parquet file as kernel_seconds) and the per-job wall times of their logs' last lines, and
prints: total wall time, kernel core-seconds, and the share of the available core-seconds
(wall x cores) spent outside the kernels (Snakemake, interpreter start, imports, I/O, fits,
figures, experiment); the collisions of all runs and the plate periods simulated and added
from exact cycles (early stop); and the relative standard error of the Fig. 1 points (free
sweep, fit range) against simulation.target_rel_se.

Then the profile: core-seconds by sweep (the kernels' own seconds), by Gamma band (each job's
kernel seconds shared over its runs in proportion to their events, plate collisions and
bead-bead renewals, with the events of each band), and every core-second of the run counted
once (``account``): the kernels and the Python side of the simulation jobs, the work of the
analysis, experiment and figure jobs, the script jobs' process starts, the kernels' compiles,
Snakemake itself and idle cores, from the last line of each job's log (its CPU, of which its
start and its compiles: ``io.cpu_line``; a job in a thread of Snakemake logs its thread's
CPU); the jobs that finished last and the longest. A run kept with --keep can be printed
again: --from DIR; --source DIR runs another checkout's code (a baseline) the same way.
Asserts nothing.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq

from bouncing_bead.io import CPU_LINE

ROOT = Path(__file__).resolve().parents[1]


GAMMA_BANDS = [(0.0, 1.0), (1.0, 1.3), (1.3, 2.0), (2.0, 3.0), (3.0, 1e9)]
"""Gamma bands (lo, hi] of the profile; (1.0, 1.3] is where the bead chatters."""

RULE_KINDS = {
    "simulation": ("simulate", "convergence"),
    "experiment": ("experiment",),
    "figures": ("figures", "figure", "experiment/figures"),
}
"""Rule kind of a job by the first part of its log's path under results/logs/ (that of its
benchmark file under results/benchmarks/ before 0.9.0; ``experiment/figures`` before
``experiment``; ``figure`` in versions before 0.7.4); every other rule is analysis."""


def rule_kind(rel):
    """The kind of the job ``rel`` (its log's path under results/logs, as ``.tsv``)."""
    name = rel.removesuffix(".tsv")
    for kind in ("figures", "simulation", "experiment"):
        if any(name == k or name.startswith(k + "/") for k in RULE_KINDS[kind]):
            return kind
    return "analysis"


def kernel_seconds(work):
    """{sweep/job: the seconds its simulations spent in the kernels} (each job's parquet
    metadata): their CPU seconds in the job's thread where the job records them (0.7.4 on),
    else their wall seconds, which count the wait for another thread's compile too."""
    kernel = {}
    for p in (work / "results/sims").rglob("*.parquet"):
        meta = pq.read_schema(p).metadata or {}
        kernel[p.relative_to(work / "results/sims").with_suffix("").as_posix()] = float(
            meta.get(b"kernel_cpu_seconds", meta.get(b"kernel_seconds", 0.0)))
    return kernel


def logged_cpu(log):
    """(cpu, start, compile, wall, ended) seconds from the last line of a job's log
    (``io.cpu_line``), or None (no such line, or no log). ``start`` and ``compile`` are 0 in
    the logs of versions before 0.7.4, whose line gave the CPU only: the job counts whole as
    its own work; ``wall`` and ``ended`` (its wall seconds, and when it ended, Unix time) are
    None before 0.9.0, whose jobs had Snakemake's benchmark files for them."""
    try:
        last = log.read_text().rstrip().rsplit("\n", 1)[-1]
    except OSError:
        return None
    if not last.startswith(CPU_LINE):
        return None
    fields = last.split()
    values = dict(zip(fields[2::2], (float(v) for v in fields[3::2]), strict=True))
    return (float(fields[1]), values.get("start_seconds:", 0.0),
            values.get("compile_seconds:", 0.0), values.get("wall_seconds:"),
            values.get("ended:"))


def job_times(work):
    """One row per job: its path (that of its log under results/logs, as ``.tsv``), wall and
    CPU seconds, its process start and compile seconds, whether they came from its log, when
    it ended and its rule kind. All from the last line of its log; in a run of a version before
    0.9.0, the wall seconds and the end (the file's time) from the job's `benchmark:` file
    under results/benchmarks, and the CPU too where its log has no line (the file samples a
    job's CPU every 0.5 s for 15 s, then every 30 s, and keeps the last sample: a long job's
    CPU is short by up to 30 s there)."""
    logs, bench = work / "results/logs", work / "results/benchmarks"
    paths = {p.relative_to(logs).with_suffix(".tsv").as_posix() for p in logs.rglob("*.log")}
    if bench.is_dir():
        paths |= {p.relative_to(bench).as_posix() for p in bench.rglob("*.tsv")}
    rows = []
    for rel in sorted(paths):
        logged = logged_cpu((logs / rel).with_suffix(".log"))
        tsv = bench / rel
        if logged is not None and logged[3] is not None:
            cpu, start, compiled, seconds, ended = logged
        elif tsv.is_file():
            row = pd.read_csv(tsv, sep="\t").iloc[0]
            seconds, ended = float(row["s"]), tsv.stat().st_mtime
            cpu, start, compiled = ((float(row["cpu_time"]), 0.0, 0.0) if logged is None
                                    else logged[:3])
        else:  # a log that a failed job left, without its line
            continue
        rows.append((rel, seconds, cpu, start, compiled, logged is not None, ended))
    jobs = pd.DataFrame(rows, columns=["path", "seconds", "cpu", "start", "compile", "logged",
                                       "ended"])
    # a job in a thread of Snakemake without a log line has the CPU time of the whole process
    # in its benchmark file, more than its wall time allows: its wall time counts
    thread = ~jobs["logged"] & (jobs["cpu"] > jobs["seconds"] + 1.0)
    jobs["cpu"] = jobs["cpu"].where(~thread, jobs["seconds"])
    jobs["rule_kind"] = jobs["path"].map(rule_kind)
    return jobs


def account(jobs, kernel, wall, cpu, cores):
    """[(part, core-seconds)] summing to wall x cores, each core-second counted once: the
    simulation jobs' kernels (their kernel seconds, less what they spent compiling) and their
    Python side (the rest of their thread's CPU); the work of each other kind of job (its
    CPU, less its process's start and compile); the script jobs' process starts (interpreter
    and imports until the job's log opens); the kernels' compiles, in every process that
    compiled them; Snakemake itself (all the CPU of the run less every job's); idle cores.
    ``jobs`` as ``job_times`` gives it, ``kernel`` as ``kernel_seconds``. A log without
    the split (before 0.7.4) counts a job whole as its kind's work; a thread job without a
    log line counts its wall seconds."""
    parts = {"simulation: kernels": 0.0, "simulation: Python side": 0.0, "analysis": 0.0,
             "experiment": 0.0, "figures": 0.0, "process starts (script jobs)": 0.0,
             "kernel compiles": 0.0}
    for job in jobs.itertuples():
        parts["process starts (script jobs)"] += job.start
        parts["kernel compiles"] += job.compile
        if job.rule_kind == "simulation":
            name = job.path.removesuffix(".tsv")  # simulate/SWEEP/JOB or convergence/FORM
            sim = kernel.get(name.split("/", 1)[-1], kernel.get(name, 0.0))
            parts["simulation: kernels"] += sim - job.compile
            parts["simulation: Python side"] += job.cpu - sim
        else:
            parts[job.rule_kind] += job.cpu - job.start - job.compile
    parts["Snakemake itself"] = cpu - jobs["cpu"].sum()
    gaps = free_slots(jobs, cores)
    parts["idle: fewer jobs than cores"] = gaps
    parts["idle: jobs running, no CPU given"] = wall * cores - cpu - gaps
    return list(parts.items())


def free_slots(jobs, cores):
    """Core-seconds without a job: the sum over the run of (cores - jobs running), counted
    from the jobs' start and end (each job's log says when it ended and its wall seconds)."""
    edges = sorted([(e - s, 1) for s, e in zip(jobs["seconds"], jobs["ended"], strict=True)]
                   + [(e, -1) for e in jobs["ended"]])
    free, running, last = 0.0, 0, edges[0][0] if edges else 0.0
    for t, step in edges:
        free += max(cores - running, 0) * (t - last)
        running, last = running + step, t
    return free


BURN = "import time\nt = time.perf_counter()\nwhile time.perf_counter() - t < {s}: pass\n" \
       "print(time.process_time())"


def delivered_cores(cores, seconds=5.0):
    """The cores the machine gives when ``cores`` processes each burn CPU for ``seconds`` of
    wall time at once: the sum of their CPU seconds over the wall time (a shared VM gives less
    than ``cores``, and a run's idle time includes the difference)."""
    procs = [subprocess.Popen([sys.executable, "-c", BURN.format(s=seconds)],
                              stdout=subprocess.PIPE, text=True) for _ in range(cores)]
    return sum(float(p.communicate()[0]) for p in procs) / seconds


def profile(runs, kernel, jobs, wall, cpu, cores):
    """Print core-seconds by sweep, by Gamma band and by rule kind (see the module's doc);
    ``kernel`` and ``jobs`` as ``kernel_seconds`` and ``job_times`` give them."""
    by_sweep = pd.Series(kernel).groupby(lambda k: k.split("/")[0]).sum()
    print("\nprofile: kernel core-s by sweep")
    for sweep, sec in by_sweep.sort_values(ascending=False).items():
        print(f"  {sweep:14s} {sec:8.1f}  ({100 * sec / max(by_sweep.sum(), 1e-9):5.1f} %)")
    r = runs.copy()
    r["job"] = (r["sweep"] + "/eps" + r["eps"].map(lambda e: f"{e:g}") + "_nuc"
                + r["nu_c"].map(lambda n: f"{n:g}"))
    r["events"] = r["n_collisions"] + r["n_bead_events"]
    share = r["events"] / r.groupby("job")["events"].transform("sum").clip(lower=1)
    r["kernel_s"] = share * r["job"].map(kernel).fillna(0.0)
    print("profile: by Gamma band (kernel core-s shared by events within each job)")
    print(f"  {'Gamma':12s} {'core-s':>8} {'collisions':>11} {'share':>6} {'renewals':>10}")
    coll = r["n_collisions"].sum()
    for lo, hi in GAMMA_BANDS:
        band = r[(r["gamma"] > lo + 1e-9) & (r["gamma"] <= hi + 1e-9)]
        if band.empty:
            continue
        label = f"({lo:g}, {hi:g}]" if hi < 1e8 else f"> {lo:g}"
        print(f"  {label:12s} {band['kernel_s'].sum():8.1f} {band['n_collisions'].sum():11.3e} "
              f"{100 * band['n_collisions'].sum() / max(coll, 1):5.1f}% "
              f"{band['n_bead_events'].sum():10.3e}")
    print(f"profile: every core-second of the {wall * cores:.0f} available "
          f"(wall x {cores} cores), once")
    for part, sec in account(jobs, kernel, wall, cpu, cores):
        print(f"  {part:34s} {sec:8.1f}  ({100 * sec / (wall * cores):5.1f} %)")
    heavy = jobs[jobs["rule_kind"] != "simulation"].nlargest(8, "cpu")
    print("profile: the costliest other jobs (CPU s: start, compile, the job's own work)")
    for job in heavy.itertuples():
        print(f"  {job.cpu:8.1f}  {job.start:6.1f} {job.compile:6.1f} "
              f"{job.cpu - job.start - job.compile:8.1f}  {job.path}")
    kern = sum(kernel.values())
    print(f"  outside the kernels: {wall * cores - kern:.1f} core-s "
          f"({100 * (1 - kern / (wall * cores)):.1f} %)")
    # the end of the run: the jobs that finished last, and the longest ones, which set how
    # well two cores can be kept busy
    end = jobs["ended"].max()
    print("profile: the last jobs to finish (seconds before the last one ended, their wall s)")
    for job in jobs.nlargest(6, "ended").itertuples():
        print(f"  {end - job.ended:7.1f} {job.seconds:8.1f}  {job.path}")
    print("profile: the longest jobs (wall s)")
    for job in jobs.nlargest(6, "seconds").itertuples():
        print(f"  {job.seconds:8.1f}  {job.path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--configfile", default="config/config.yaml")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory")
    ap.add_argument("--costs", type=Path, metavar="CSV",
                    help="also write what each run of --source cost (wall, core-seconds, peak "
                         "memory, disk, the kernels' compile) as a row of CSV: the README "
                         "quotes docs/tables/run_costs.csv")
    ap.add_argument("--source", type=Path, default=ROOT, metavar="DIR",
                    help="the checkout whose workflow and package run (default: this one)")
    ap.add_argument("--baseline", type=Path, metavar="DIR",
                    help="another checkout run the same way before each run of --source, "
                         "in turn, with the ratio of each pair's wall times")
    ap.add_argument("--runs", type=int, default=1, metavar="N",
                    help=f"runs of --source (with --baseline: pairs), 1 to {MAX_RUNS}")
    ap.add_argument("--from", dest="kept", type=Path, metavar="DIR",
                    help="print the figures of a run kept with --keep (its bench.json) again")
    args = ap.parse_args()
    if args.kept is not None:
        done = json.loads((args.kept / "bench.json").read_text())
        args.source = done.get("source", "unknown (a run before 0.7.4)")
        report(args.kept, args, done["wall"], done["cpu"], done.get("delivered_cores"))
        return
    if not 1 <= args.runs <= MAX_RUNS:
        ap.error(f"--runs must be 1 to {MAX_RUNS}, not {args.runs}")
    for name, checkout in (("--source", args.source), ("--baseline", args.baseline)):
        if checkout is not None and not (checkout / "Snakefile").is_file():
            ap.error(f"{name} {checkout}: no Snakefile there (a checkout of this repository "
                     "is expected)")
    compile_s = compile_seconds(_env(args.source), args.source) if args.costs else None
    rows, pairs = [], []
    for i in range(args.runs):
        base = None
        if args.baseline is not None:
            print(f"=== baseline run {i + 1} of {args.runs}: {args.baseline}", flush=True)
            base = measure(args.baseline, args, keep=False)
        print(f"=== run {i + 1} of {args.runs}: {args.source}", flush=True)
        wall, row = measure(args.source, args, keep=args.keep, costs=compile_s)
        rows.append(row)
        if base is not None:
            pairs.append((base[0], wall))
    if pairs:
        print_pairs(pairs, args.baseline, args.source)
    if args.costs:
        pd.DataFrame(rows).to_csv(args.costs, index=False)
        print(f"wrote {args.costs} ({len(rows)} row{'s' if len(rows) > 1 else ''})")


MAX_RUNS = 10
"""The most runs (or pairs) one call makes."""


def _env(source):
    """The environment of a run of ``source``: its package, not the one the environment was
    installed from; and no SLURM probe (the SLURM plugin asks scontrol at import, which waits
    ~9 s where SLURM is installed but not running, as on the CI machine between its runs)."""
    return {**os.environ, "SLURM_CONF": "/dev/null", "PYTHONPATH": str(source / "src")}


RUN = ("import resource, subprocess, sys\n"
       "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)\n"
       "r = resource.getrusage(resource.RUSAGE_CHILDREN)\n"
       "print(r.ru_utime + r.ru_stime, r.ru_maxrss)")
"""A run's own CPU seconds and peak memory: Snakemake run as the child of a process of its own,
so that the figures of one run are not those of all the runs of this call."""


def measure(source, args, keep, costs=None):
    """One run of ``source``'s workflow from an empty results/ in a fresh copy (kernels compiled
    anew), its figures printed. Returns (wall seconds, its row of --costs: None unless ``costs``,
    the compile seconds, is given)."""
    work = Path(tempfile.mkdtemp(prefix="bench_workflow_"))
    for name in ("Snakefile", "workflow", "config", "profiles", "src"):
        src = source / name
        if src.is_dir():  # without compiled caches: the kernels compile as in a fresh clone
            shutil.copytree(src, work / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, work / name)
    given = delivered_cores(args.cores)
    started = time.time()
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", RUN, sys.executable, "-m", "snakemake", "-j",
                           str(args.cores), "-q", "--configfile", args.configfile], cwd=work,
                          env=_env(work), check=True, stdout=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    cpu, peak_kib = (float(x) for x in done.stdout.split()[-2:])
    given = [given, delivered_cores(args.cores)]
    (work / "bench.json").write_text(json.dumps({"wall": wall, "cpu": cpu, "cores": args.cores,
                                                 "configfile": args.configfile,
                                                 "delivered_cores": given,
                                                 "source": str(source)}))
    report(work, argparse.Namespace(**{**vars(args), "source": source}), wall, cpu, given)
    row = None if costs is None else cost_row(work, args, wall, cpu, peak_kib, costs, started)
    if keep:
        print(f"kept {work}")
    else:
        shutil.rmtree(work)
    return wall, row


def print_pairs(pairs, baseline, source):
    """The wall times of each pair (baseline, then this code) and their ratios."""
    print(f"\npairs, each run one after the other: baseline {baseline}, this {source}")
    print(f"  {'pair':>4} {'baseline s':>11} {'this s':>8} {'speed-up':>9}")
    for i, (b, n) in enumerate(pairs, 1):
        print(f"  {i:4d} {b:11.1f} {n:8.1f} {b / n:8.2f}x")
    mb = sum(b for b, _ in pairs) / len(pairs)
    mn = sum(n for _, n in pairs) / len(pairs)
    ratios = [b / n for b, n in pairs]
    print(f"  {'mean':>4} {mb:11.1f} {mn:8.1f} {mb / mn:8.2f}x  (pairs' ratios "
          f"{min(ratios):.2f}-{max(ratios):.2f}x)")


def compile_seconds(env, source):
    """CPU seconds that the kernels' compile adds to the first process that needs them: one
    short simulation in a fresh copy of the package (no cache), less the same in a second
    process (cached)."""
    fresh = Path(tempfile.mkdtemp(prefix="bench_compile_"))
    try:
        for name in ("src", "workflow"):  # the package reads its defaults from the schema
            shutil.copytree(source / name, fresh / name,
                            ignore=shutil.ignore_patterns("__pycache__"))
        code = ("import resource, bouncing_bead as bb; bb.simulate(1.5, 0.8, n_periods=100, "
                "seed=1); bb.simulate(1.5, 0.8, nu_c=10.0, n_periods=100, seed=1); "
                "r = resource.getrusage(resource.RUSAGE_SELF); print(r.ru_utime + r.ru_stime)")
        run = {**env, "PYTHONPATH": str(fresh / "src")}
        cpu = [float(subprocess.run([sys.executable, "-c", code], env=run, check=True,
                                    capture_output=True, text=True).stdout.split()[-1])
               for _ in range(2)]
        return cpu[0] - cpu[1]
    finally:
        shutil.rmtree(fresh, ignore_errors=True)


def cost_row(work, args, wall, cpu, peak_kib, compile_s, started):
    """One row of --costs: what the run in ``work`` cost."""
    disk = sum(f.stat().st_size for f in (work / "results").rglob("*") if f.is_file())
    return {
        "configfile": args.configfile, "cores": args.cores, "machine_cpus": os.cpu_count(),
        "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(started)),
        "wall_s": round(wall, 1), "core_s": round(cpu, 1),
        "kernel_core_s": round(sum(kernel_seconds(work).values()), 1),
        "peak_rss_mb": round(peak_kib / 1024), "results_disk_mb": round(disk / 1e6),
        "compile_core_s": round(compile_s, 1)}


def report(work, args, wall, cpu, given=None):
    """Print every figure of the run in ``work`` (wall and CPU seconds given; ``given``: the
    cores the machine delivered to as many busy processes, before and after the run)."""
    kernels = kernel_seconds(work)
    kernel = sum(kernels.values())
    jobs = job_times(work)
    per_rule = jobs.groupby(jobs["path"].map(lambda p: p.split("/")[0].removesuffix(".tsv"))
                            .rename("rule"))["seconds"]
    print(f"config {args.configfile}, {args.cores} cores, {os.cpu_count()} on the machine; "
          f"code of {args.source}")
    print(f"wall time of `snakemake -j{args.cores}` from empty results/: {wall:.1f} s; CPU "
          f"{cpu:.1f} core-s ({cpu / wall:.2f} cores busy on average)")
    if given:
        print(f"the machine gives {args.cores} busy processes {given[0]:.2f} cores before the "
              f"run, {given[1]:.2f} after (a shared VM: the rest is another tenant's)")
    print(f"simulation kernels: {kernel:.1f} core-s in {len(kernels)} jobs")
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
    print(per_rule.agg(["count", "sum"]).to_string())
    profile(runs, kernels, jobs, wall, cpu, args.cores)


if __name__ == "__main__":
    main()
