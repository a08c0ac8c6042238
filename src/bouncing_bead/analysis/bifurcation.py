"""The bifurcation diagram's runs: the last impacts of settled runs at nu_c = 0.

Each point (eps, Gamma, replicate) of the ``bifurcation`` config block is one run of its own:
``simulate_columns`` runs ``n_transient`` plate periods from the point's initial state (seed
``point_seed(eps, Gamma, 0, replicate)``, as every sweep derives its seeds, so the transient is
the start of the free sweep's run at a common point), then LABEL_PERIODS more, over which the
run's attractor is labelled; ``trajectory`` goes on from the run's final state and records the
next ``n_impacts`` impacts (collisions, and the collisions that end in a stick; releases are
not impacts). The recording draws its release noise from its own
stream of the run's seed (``seeds.BIFURCATION_STREAM``). A run that ends stuck for good (Gamma
<= 1 on the sinusoid) has no impact to record: it is one row with a NaN phase, so that every
run of the grid is in the table.

The table (``results/tables/bifurcation.parquet``) has one row per recorded impact: eps, gamma,
replicate, seed, the attractor the transient run ended on (its period in plate periods and its
bounces per period, 0 unless periodic or a sticking cycle), the impact's index
among the recorded ones, its plate phase mod 2 pi, and the bead's velocity after it; its
metadata record the package's provenance and the job (grid, lengths, simulation settings).
"""

from __future__ import annotations

import json
import math
import time

import numpy as np

from ..seeds import BIFURCATION_STREAM, point_seed, substream_seed

LABEL_PERIODS = 100
"""Plate periods run after the transient and before the recording, over which the run's
attractor label is found (a window of a few periods would label a long flight
'no_collision')."""
COLUMNS = ("eps", "gamma", "replicate", "seed", "attractor", "period", "n_bounces", "impact",
           "phase", "v_after")


def simulate_bifurcation(job, threads=None, log=print):
    """The table of the bifurcation job ``job`` (``pipeline.bifurcation_params``): a dict of
    numpy columns (``COLUMNS``), one row per recorded impact (or per run stuck for good)."""
    from ..sim.api import simulate_columns, trajectory

    rows = [(e, g, r) for e in job["eps"] for g in job["gamma"] for r in range(job["n_seeds"])]
    eps, gamma, rep = (np.array(c) for c in zip(*rows, strict=True))
    seeds = np.array([point_seed(e, g, 0.0, r, base=job["base_seed"]) for e, g, r in rows],
                     dtype=np.uint64)
    n = len(rows)
    t0 = time.perf_counter()
    # the transient: n_transient periods, then LABEL_PERIODS more, over which the run's
    # attractor is labelled (sim.attractors); only the final state and the label are kept
    settled = simulate_columns(
        {"eps": eps, "gamma": gamma, "replicate": rep, "seed": seeds,
         "n_periods": np.full(n, LABEL_PERIODS), "n_transient": np.full(n, job["n_transient"]),
         "cutoff": np.full(n, job["cutoff"])},
        threads=threads, h0_range=tuple(job["h0_range"]), n_batches=2,
        max_events_per_period=job["max_events_per_period"],
        release_noise=job["release_noise"], eps_noise=job["eps_noise"],
        extrapolate_cycles=False, impact_statistics=0, **job["model"])
    t1 = time.perf_counter()
    out = {k: [] for k in COLUMNS}
    for i in range(n):
        attractor, period = str(settled["attractor"][i]), int(settled["period"][i])
        bounces = int(settled["n_bounces"][i])
        if bool(settled["final_stuck"][i]) and attractor == "stuck":
            phases, v_after = np.array([math.nan]), np.array([math.nan])
        else:
            events = trajectory(
                gamma[i], eps[i], h0=float(settled["final_h"][i]),
                v0=float(settled["final_v"][i]), phase0=float(settled["final_phase"][i]),
                stuck=bool(settled["final_stuck"][i]), n_collisions=job["n_impacts"],
                cutoff=job["cutoff"], release_noise=job["release_noise"],
                eps_noise=job["eps_noise"],
                seed=substream_seed(int(seeds[i]), BIFURCATION_STREAM), **job["model"])
            impacts = events[events["event"] != "release"]
            phases = impacts["phase"].to_numpy()[: job["n_impacts"]]
            v_after = impacts["v_after"].to_numpy()[: job["n_impacts"]]
        m = len(phases)
        out["eps"].append(np.full(m, eps[i]))
        out["gamma"].append(np.full(m, gamma[i]))
        out["replicate"].append(np.full(m, rep[i], dtype=np.int64))
        out["seed"].append(np.full(m, seeds[i], dtype=np.uint64))
        out["attractor"].append(np.full(m, attractor, dtype=object))
        out["period"].append(np.full(m, period, dtype=np.int64))
        out["n_bounces"].append(np.full(m, bounces, dtype=np.int64))
        out["impact"].append(np.arange(m, dtype=np.int64))
        out["phase"].append(np.mod(phases, 2.0 * math.pi))
        out["v_after"].append(v_after)
    table = {k: np.concatenate(v) for k, v in out.items()}
    table["attractor"] = table["attractor"].astype(str)
    t2 = time.perf_counter()
    log(f"bifurcation: {n} runs, transient {t1 - t0:.2f} s, {len(table['phase'])} impacts "
        f"recorded in {t2 - t1:.2f} s")
    return table, {"transient_seconds": t1 - t0, "record_seconds": t2 - t1}


def metadata(job, provenance=None, timings=None):
    """The key-value metadata of the table: the provenance (``io.provenance``), the job as JSON
    (what the table was made from) and the timings."""
    meta = dict(provenance or {})
    meta["bifurcation_job"] = json.dumps(job, sort_keys=True)
    meta["closed_forms"] = "bouncing_bead.sim.orbits (paper's model: sinusoid, constant eps)"
    for key, value in (timings or {}).items():
        meta[key] = f"{value:.6f}"
    return meta


def run_bifurcation(job, output, provenance=None, threads=None, log=print):
    """Simulate the bifurcation job and write its table to ``output`` (parquet, atomically),
    with ``metadata`` in the file."""
    from ..io import write_parquet

    table, timings = simulate_bifurcation(job, threads=threads, log=log)
    write_parquet(table, output, metadata(job, provenance, timings))
    return table


def read_job(path):
    """The job a bifurcation table was made from (its metadata), as a dict."""
    from ..io import read_metadata

    return json.loads(read_metadata(path)["bifurcation_job"])
