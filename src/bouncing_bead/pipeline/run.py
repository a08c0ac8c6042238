"""The jobs run: a sweep's line of points, the convergence study's runs, and the aggregation of
the jobs' tables (each written atomically, with its provenance); and what the Snakemake process
sets for its jobs as the Snakefile is parsed (their BLAS threads, the scheduler's wake-ups)."""

from __future__ import annotations

import os
import threading
import time

import numpy as np

from ..seeds import point_seed

__all__ = [
    "run_sweep_job",
    "aggregate",
    "run_convergence_job",
    "write_source_stamp",
    "one_blas_thread",
    "JOB_ENVIRONMENT",
    "one_pending_reevaluation",
]

JOB_ENVIRONMENT = {"OPENBLAS_NUM_THREADS": "1"}
"""What the workflow sets in its own environment, which every job it starts inherits (numpy
reads it as it loads, so a job's process takes it, not the Snakemake process that sets it)."""


def one_blas_thread():
    """One BLAS thread in every job the workflow starts (``JOB_ENVIRONMENT``). A threaded
    OpenBLAS splits its sums by the number of cores: the synthetic experiment's analysis of the
    full config's recordings gave events whose SNR and shape statistics differ in their last
    digits (1e-11 relative) between one thread and two, so that its files depended on the
    machine. Run alone on an idle core, that analysis also burnt a second core (55 core-s for
    29 s) with OpenBLAS's thread spinning between calls; inside the workflow, where both cores
    are busy, the thread yields and the time is the same."""
    os.environ.update(JOB_ENVIRONMENT)


_REEVALUATIONS = threading.Lock()


def _reevaluate_once(scheduler, delay):
    """``JobScheduler._schedule_reevalutation`` with at most one wait pending per delay: a
    scheduling round that ends while a wake-up of the same delay is pending asks for none."""
    with _REEVALUATIONS:
        pending = scheduler.__dict__.setdefault("_pending_reevaluations", set())
        if delay in pending:
            return
        pending.add(delay)

    def wake():
        with _REEVALUATIONS:
            pending.discard(delay)
        scheduler._open_jobs.release()

    timer = threading.Timer(delay, wake)
    timer.daemon = True  # it only wakes the scheduler: the process need not wait for it
    timer.start()


def one_pending_reevaluation():
    """Keep Snakemake's scheduler to one pending wake-up of its job-rate limiter.

    Snakemake (9.27, ``scheduling.job_scheduler``) ends every scheduling round by starting a
    thread that, after the rate limiter's timespan (1 s), wakes the scheduler for another
    round, and every job that finishes wakes it too. Each wake-up thus starts one more chain of
    rounds, one a second: after n jobs have finished, n rounds a second, each checking the
    inputs of every job waiting for a core. With this, a round that ends while a wake-up of the
    same delay is pending starts none: the rounds of the finished jobs come at once as before,
    and one wake-up a second remains for the limiter. The jobs and their tables are the same
    (the limiter, 100 jobs a second, never binds here); CHANGELOG.md (0.10.3) has what it
    saves. ``tests/test_pipeline.py`` checks the method replaced against the pinned
    Snakemake."""
    from snakemake.scheduling.job_scheduler import JobScheduler

    if JobScheduler._schedule_reevalutation is not _reevaluate_once:
        JobScheduler._schedule_reevalutation = _reevaluate_once


def write_source_stamp(files, output, log=None):
    """Write ``output``: one line ``<SHA-256>  <path>`` per file of ``files``, in their order
    (the format of ``sha256sum``); and, given ``log``, a line saying how many files. The
    workflow's rules take such a stamp of their package sources as one input, not the sources
    themselves (workflow/rules/common.smk)."""
    from ..io import file_sha256, write_text

    write_text("".join(f"{file_sha256(f)}  {f}\n" for f in files), output)
    if log is not None:
        write_text(f"{output}: the SHA-256 of {len(files)} files\n", log)


def run_sweep_job(job, output, threads=1, log=print, reuse=None):
    """Simulate one line of points and write it to ``output`` (parquet, atomically).

    ``reuse``: the table of the job ``job["reuse"]`` names (same physics, runs at least as
    long): its rows at this job's points are copied whole (their length included), only the
    sweep column is this job's."""
    import pyarrow.parquet as pq

    from ..io import write_parquet
    from ..sim.api import SimulationBudgetError, simulate_columns

    n_g, n_r = len(job["gamma"]), job["n_seeds"]
    gamma = np.repeat(np.asarray(job["gamma"], dtype=float), n_r)
    replicate = np.tile(np.arange(n_r), n_g)
    seeds = np.array([point_seed(job["eps"], g, job["nu_c"], r, base=job["base_seed"])
                      for g, r in zip(gamma, replicate, strict=True)], dtype=np.uint64)
    cols = {
        "sweep": np.full(len(gamma), job["sweep"]),
        "eps": np.full(len(gamma), job["eps"]),
        "nu_c": np.full(len(gamma), job["nu_c"]),
        "gamma": gamma,
        "replicate": replicate,
        "seed": seeds,
        "n_periods": np.full(len(gamma), job["n_periods"]),
        "n_transient": np.full(len(gamma), job["n_transient"]),
        "cutoff": np.full(len(gamma), job["cutoff"]),
    }
    copied = {}
    if reuse is not None:
        other = pq.read_table(reuse).to_pydict()
        index = {(round(g, 9), r): i for i, (g, r) in
                 enumerate(zip(other["gamma"], other["replicate"], strict=True))}
        copied = {i: index[(round(g, 9), r)] for i, (g, r) in
                  enumerate(zip(gamma, replicate, strict=True)) if (round(g, 9), r) in index}
    todo = np.array([i for i in range(len(gamma)) if i not in copied], dtype=np.int64)
    t0, cpu0 = time.perf_counter(), time.thread_time()
    try:
        fresh = simulate_columns(
            {k: v[todo] for k, v in cols.items()}, threads=threads, **job["model"],
            h0_range=tuple(job["h0_range"]), n_batches=job["n_batches"],
            max_events_per_period=job["max_events_per_period"],
            release_noise=job["release_noise"], eps_noise=job["eps_noise"],
            extrapolate_cycles=job["extrapolate_cycles"], target_rel_se=job["target_rel_se"],
            max_periods=job["max_periods"], impact_statistics=job["impact_statistics"])
    except SimulationBudgetError as err:
        # The workflow's user changes the config, not the call: say which keys.
        raise SimulationBudgetError(
            f"sweeps.{job['sweep']} job eps={job['eps']:g}, nu_c={job['nu_c']:g} (nothing "
            f"written to {output}): {err}. In the config, raise "
            f"simulation.max_events_per_period (now {job['max_events_per_period']:g}) or "
            f"simulation.cutoff (now {job['cutoff']:g}), or leave this point out of "
            f"sweeps.{job['sweep']}") from None
    kernel, kernel_cpu = time.perf_counter() - t0, time.thread_time() - cpu0
    res = {}
    for key, col in fresh.items():
        # strings as objects: a copied label may be longer than the fresh ones
        full = np.empty((len(gamma),) + col.shape[1:],
                        dtype=object if col.dtype.kind == "U" else col.dtype)
        full[todo] = col
        if copied:
            mine, theirs = list(copied), list(copied.values())
            full[mine] = (cols[key][mine] if key == "sweep"
                          else np.asarray(other[key], dtype=full.dtype)[theirs])
        res[key] = full.astype(str) if col.dtype.kind == "U" else full
    # the kernels' wall seconds, and their CPU seconds in this thread (one thread per job in
    # the workflow; compiles included, the wait for another thread's compile not)
    write_parquet(res, output, {"kernel_seconds": f"{kernel:.6f}",
                                "kernel_cpu_seconds": f"{kernel_cpu:.6f}"})
    n_coll = int(fresh["n_collisions"].sum())
    log(f"{job['sweep']} eps={job['eps']} nu_c={job['nu_c']}: {len(todo)} runs simulated, "
        f"{len(copied)} copied from {reuse}, {n_coll} collisions, kernel {kernel:.3f} s "
        f"({n_coll / max(kernel, 1e-9) / 1e6:.2f} M collisions/s; kernel_seconds={kernel:.6f})")
    return res

def aggregate(inputs, output, provenance):
    """Concatenate the job tables into one (rows sorted by sweep, eps, nu_c, gamma, replicate)
    and write it with the provenance in the file's metadata. Every column of the job tables is
    kept; tables whose columns differ (written by another version of the code) are refused."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    from ..io import write_parquet

    tables = [pq.read_table(p).replace_schema_metadata(None) for p in inputs]
    if not tables:
        raise ValueError("aggregate: no simulation tables given")
    for path, t in zip(inputs, tables, strict=True):
        if t.schema != tables[0].schema:
            raise ValueError(f"aggregate: {path} has columns {t.schema.names}, but {inputs[0]} "
                             f"has {tables[0].schema.names}; rerun its simulation job")
    table = pa.concat_tables(tables)
    order = pc.sort_indices(table, sort_keys=[(k, "ascending") for k in
                                              ("sweep", "eps", "nu_c", "gamma", "replicate")])
    write_parquet(table.take(order).replace_schema_metadata(None), output, provenance)

def run_convergence_job(job, output, threads=1, log=print):
    """Every (level, point, replicate) of one regularisation; same seeds at every level."""
    from ..io import write_parquet
    from ..sim.api import simulate_columns

    tables = []
    t0, cpu0 = time.perf_counter(), time.thread_time()
    for level in job["levels"]:
        rows = [(e, g, r) for e, g in job["points"] for r in range(job["n_seeds"])]
        eps, gamma, rep = (np.array(c) for c in zip(*rows, strict=True))
        cols = {
            "eps": eps, "gamma": gamma, "replicate": rep,
            "seed": np.array([point_seed(e, g, 0.0, r, base=job["base_seed"]) for e, g, r in rows],
                             dtype=np.uint64),
            "n_periods": np.full(len(rows), job["n_periods"]),
            "n_transient": np.full(len(rows), job["n_transient"]),
            "cutoff": np.full(len(rows), job["cutoff"]),
        }
        noise = {"release_noise": 0.0, "eps_noise": 0.0, job["form"]: level}
        res = simulate_columns(cols, threads=threads, h0_range=tuple(job["h0_range"]),
                               **job["model"],
                               n_batches=job["n_batches"],
                               max_events_per_period=job["max_events_per_period"],
                               extrapolate_cycles=job["extrapolate_cycles"],
                               impact_statistics=0, **noise)
        form = "deterministic" if level == 0.0 else job["form"]
        res["form"] = np.full(len(rows), form)
        res["level"] = np.full(len(rows), level)
        tables.append(res)
    out = {k: np.concatenate([t[k] for t in tables]) for k in tables[0]}
    write_parquet(out, output, {"kernel_seconds": f"{time.perf_counter() - t0:.6f}",
                                "kernel_cpu_seconds": f"{time.thread_time() - cpu0:.6f}"})
    log(f"convergence {job['form']}: {len(out['mean_H'])} runs, "
        f"{int(out['n_collisions'].sum())} collisions, {time.perf_counter() - t0:.2f} s")


def compile_kernels(output, log=print):
    """Compile the kernels of the plain sinusoid that the workflow's jobs call (the sweep's,
    in one thread or several, the recorded run's and the trajectory's) into the kernel cache,
    by a few periods of each, and write ``output``: the cache directory and the compile
    seconds. A job that starts after this loads them from the cache (~0.5 s) instead of
    compiling them again in its own process (~20 s each)."""
    import threading

    from .. import _jit
    from ..io import compile_seconds, write_text
    from ..sim.api import simulate, simulate_columns, trajectory

    me = threading.get_ident()
    cols = {"eps": np.array([0.8, 0.8]), "gamma": np.array([1.5, 2.5]),
            "nu_c": np.array([0.0, 10.0]), "seed": np.array([1, 2], dtype=np.uint64),
            "n_periods": np.array([20, 20]), "n_transient": np.array([0, 0])}
    simulate_columns(cols, threads=1)
    simulate(1.5, 0.8, n_periods=20, seed=1, record_events=1000)
    trajectory(1.5, 0.8, h0=1.5, v0=0.0, phase0=0.0, n_collisions=4)
    compiled = compile_seconds(me)
    write_text(f"cache {_jit.kernel_cache_dir().name}\ncompile_seconds {compiled:.2f}\n",
               output)
    log(f"kernels in {_jit.kernel_cache_dir()}: {compiled:.2f} s compiling")
