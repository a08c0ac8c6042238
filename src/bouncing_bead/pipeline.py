"""The workflow's steps as plain functions (the Snakemake scripts only unpack and call these).

Sweeps are described by the config (see config/config.yaml); one simulation job is one
(sweep, eps, nu_c) line of points over the Gamma grid, ``n_seeds`` initial conditions each.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .seeds import point_seed

SWEEPS = ("free", "collisions")


def gamma_grid(spec):
    """Inclusive grid {start, start + step, ..., stop}, rounded to 1e-9 (no arange drift)."""
    start, stop, step = (float(spec[k]) for k in ("start", "stop", "step"))
    if not (step > 0 and start > 0 and stop >= start):
        raise ValueError(f"gamma grid needs start > 0, stop >= start and step > 0, got {spec!r}")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > 100_000:
        raise ValueError(f"gamma grid {spec!r} has {n} points; at most 100000 are allowed")
    return np.round(start + step * np.arange(n), 9)


def label(x):
    """Compact, exact-enough text of a parameter value for file names: 0.88 -> '0.88'."""
    return f"{float(x):g}"


def check_config(config):
    """Checks that a JSON schema cannot express; raises ValueError naming the key."""
    for name in SWEEPS:
        sweep = config["sweeps"][name]
        try:
            gamma_grid(sweep["gamma"])
        except ValueError as err:
            raise ValueError(f"config key sweeps.{name}.gamma: {err}") from None
        for key in ("eps", "nu_c"):
            if len({label(x) for x in sweep[key]}) != len(sweep[key]):
                raise ValueError(f"config key sweeps.{name}.{key}: values collide at 6 "
                                 f"significant digits: {sweep[key]}")
    lo, hi = config["fit"]["gamma_range"]
    if not lo < hi:
        raise ValueError(f"config key fit.gamma_range: need low < high, got {[lo, hi]}")
    for i, variant in enumerate(config.get("sensitivity", [])):
        if "gamma_range" in variant and not variant["gamma_range"][0] < variant["gamma_range"][1]:
            raise ValueError(f"config key sensitivity[{i}].gamma_range: need low < high")
    lo, hi = config["simulation"]["h0_range"]
    if not lo <= hi:
        raise ValueError(f"config key simulation.h0_range: need low <= high, got {[lo, hi]}")
    coll = config["sweeps"]["collisions"]
    if config["figures"]["fig4_eps"] not in coll["eps"]:
        raise ValueError(f"config key figures.fig4_eps: {config['figures']['fig4_eps']} is not "
                         f"in sweeps.collisions.eps {coll['eps']}")
    for key, pool in (("fig5_eps", coll["eps"]), ("fig5_nu_c", coll["nu_c"])):
        missing = [x for x in config["figures"][key] if x not in pool]
        if missing:
            raise ValueError(f"config key figures.{key}: {missing} not in sweeps.collisions")


def sweep_jobs(config):
    """(sweep, eps label, nu_c label) of every simulation job."""
    return [(name, label(e), label(n)) for name in SWEEPS
            for e in config["sweeps"][name]["eps"] for n in config["sweeps"][name]["nu_c"]]


def job_params(config, sweep, eps, nu_c):
    """Everything one simulation job needs, and nothing else (a change elsewhere in the config
    does not rerun it)."""
    s = config["sweeps"][sweep]
    match_eps = [e for e in s["eps"] if label(e) == eps]
    match_nu = [n for n in s["nu_c"] if label(n) == nu_c]
    if not match_eps or not match_nu:
        raise ValueError(f"no job eps={eps}, nu_c={nu_c} in sweeps.{sweep}")
    sim = config["simulation"]
    return {
        "sweep": sweep,
        "eps": float(match_eps[0]),
        "nu_c": float(match_nu[0]),
        "gamma": [float(g) for g in gamma_grid(s["gamma"])],
        "n_periods": int(s["n_periods"]),
        "n_seeds": int(s["n_seeds"]),
        "base_seed": int(config.get("seed", 0)),
        "n_transient": int(sim["n_transient"]),
        "cutoff": float(sim["cutoff"]),
        "n_batches": int(sim["n_batches"]),
        "h0_range": [float(x) for x in sim["h0_range"]],
        "max_events_per_period": float(sim["max_events_per_period"]),
    }


def run_sweep_job(job, output, threads=1, log=print):
    """Simulate one line of points and write it to ``output`` (parquet, atomically)."""
    from .io import write_parquet
    from .sim.simulate import SimulationBudgetError, simulate_columns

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
    t0 = time.perf_counter()
    try:
        res = simulate_columns(cols, threads=threads, h0_range=tuple(job["h0_range"]),
                               n_batches=job["n_batches"],
                               max_events_per_period=job["max_events_per_period"])
    except SimulationBudgetError as err:
        # The workflow's user changes the config, not the call: say which keys.
        raise SimulationBudgetError(
            f"sweeps.{job['sweep']} job eps={job['eps']:g}, nu_c={job['nu_c']:g} (nothing "
            f"written to {output}): {err}. In the config, raise "
            f"simulation.max_events_per_period (now {job['max_events_per_period']:g}) or "
            f"simulation.cutoff (now {job['cutoff']:g}), or leave this point out of "
            f"sweeps.{job['sweep']}") from None
    kernel = time.perf_counter() - t0
    write_parquet(res, output, {"kernel_seconds": f"{kernel:.6f}"})
    log(f"{job['sweep']} eps={job['eps']} nu_c={job['nu_c']}: {len(gamma)} runs, "
        f"{int(res['n_collisions'].sum())} collisions, kernel {kernel:.3f} s "
        f"(kernel_seconds={kernel:.6f})")
    return res


def run_sweep_job_logged(job, output, log_path, threads=1):
    """``run_sweep_job`` writing its report, or the traceback of its failure, to ``log_path``.

    The workflow calls this from a ``run:`` block, in a thread of the Snakemake process (the
    default profile sets force-use-threads): the package is imported once per workflow instead
    of once per job, and the kernels release the GIL. So it never touches sys.stdout, which
    the other thread shares."""
    import traceback
    from pathlib import Path

    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "w") as fh:
        try:
            run_sweep_job(job, output, threads=threads, log=lambda msg: print(msg, file=fh))
        except BaseException:
            traceback.print_exc(file=fh)
            raise


def aggregate(inputs, output, provenance):
    """Concatenate the job tables into one (rows sorted by sweep, eps, nu_c, gamma, replicate)
    and write it with the provenance in the file's metadata. Every column of the job tables is
    kept; tables whose columns differ (written by another version of the code) are refused."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    from .io import write_parquet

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
