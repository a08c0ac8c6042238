"""The jobs a config asks for and what each one needs: the sweeps' simulation jobs (one job
is one (sweep, eps, nu_c) line of points over the Gamma grid, ``n_seeds`` initial conditions
each), the runs one job may copy from another, and the convergence study's jobs."""

from __future__ import annotations

import math

import numpy as np

from .. import defaults

__all__ = [
    "BIFURCATION_KEY",
    "bifurcation_block",
    "bifurcation_defaults",
    "bifurcation_params",
    "check_bifurcation",
    "SWEEPS",
    "RUN_TARGET_MARGIN",
    "sweep_names",
    "sweep_simulation",
    "gamma_grid",
    "limit_points",
    "label",
    "sweep_jobs",
    "LENGTH_KEYS",
    "reuse_source",
    "model_settings",
    "paper_model",
    "shared_job_settings",
    "job_params",
    "job_path",
    "CONVERGENCE_FORMS",
    "convergence_params",
]

SWEEPS = ("free", "collisions")
"""The sweeps every config has; others (e.g. ``deterministic``) are optional."""

RUN_TARGET_MARGIN = 0.5
"""A run's own error is a batch-means estimate from ~20 batches (itself uncertain by ~16 %,
and at eps = 0.95 below the scatter of independent runs by ~1.6x), and a run that stops when
it first meets its target stops on a low estimate: each run aims below its share of the
point's target by this factor (0.7 left 4 of 166 Fig. 1 points at 0.50-0.64 %)."""

def sweep_names(config):
    """Every sweep of the config, in config order."""
    return list(config["sweeps"])

def sweep_simulation(config, sweep):
    """The simulation settings of one sweep: ``simulation`` with the sweep's overrides."""
    return {**config["simulation"], **config["sweeps"][sweep].get("simulation", {})}

def gamma_grid(spec):
    """Inclusive grid {start, start + step, ..., stop}, rounded to 1e-9 (no arange drift)."""
    start, stop, step = (float(spec[k]) for k in ("start", "stop", "step"))
    if not (step > 0 and start > 0 and stop >= start):
        raise ValueError(f"gamma grid needs start > 0, stop >= start and step > 0, got {spec!r}")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > 100_000:
        raise ValueError(f"gamma grid {spec!r} has {n} points; at most 100000 are allowed")
    return np.round(start + step * np.arange(n), 9)

def limit_points(config):
    """The (eps, Gamma) pairs of the renewal_limit table: every point of the sweeps with bead-bead
    collisions (``collisions`` and, if present, ``limit``), sorted."""
    pairs = set()
    for name in ("collisions", "limit"):
        s = config["sweeps"].get(name)
        if s is not None:
            pairs |= {(round(float(e), 9), round(float(g), 9)) for e in s["eps"]
                      for g in gamma_grid(s["gamma"])}
    return sorted(pairs)

def label(x):
    """Compact, exact-enough text of a parameter value for file names: 0.88 -> '0.88'."""
    return f"{float(x):g}"

def sweep_jobs(config):
    """(sweep, eps label, nu_c label) of every simulation job."""
    return [(name, label(e), label(n)) for name in sweep_names(config)
            for e in config["sweeps"][name]["eps"] for n in config["sweeps"][name]["nu_c"]]

LENGTH_KEYS = ("n_periods", "target_rel_se", "max_periods")
"""How long a run goes on; a longer run of the same point and seed may stand in for it."""

def _run_settings(job):
    """What decides the physics of a run, apart from its point, replicate and length."""
    return {k: v for k, v in job.items()
            if k not in ("sweep", "gamma", "n_seeds", "reuse") + LENGTH_KEYS}

def _at_least_as_long(theirs, mine):
    """Runs of ``theirs`` average at least as long and as precisely as those of ``mine``."""
    if theirs["n_periods"] < mine["n_periods"]:
        return False
    if mine["target_rel_se"] is None:
        return True
    return (theirs["target_rel_se"] is not None
            and theirs["target_rel_se"] <= mine["target_rel_se"]
            and theirs["max_periods"] >= mine["max_periods"])

def reuse_source(config, sweep, eps, nu_c):
    """(sweep, eps label, nu_c label) of an earlier job whose runs include this job's, or None.

    Two sweeps whose physics agree (simulation options, seeds, ...) simulate the same run at a
    common (eps, gamma, nu_c, replicate): the nu_c = 0 column of ``collisions`` is a subset of
    ``free``. Such runs are simulated once and copied, with their own length (``n_periods``,
    ``periods_averaged``), from a sweep whose runs are at least as long and as precise, and
    that comes first in the order free, collisions, then the others by name (a fixed order,
    whatever the config's, so that no two jobs wait on each other)."""
    job = job_params(config, sweep, eps, nu_c, reuse=False)
    mine = _run_settings(job)
    order = [s for s in SWEEPS if s in config["sweeps"]] + sorted(
        s for s in config["sweeps"] if s not in SWEEPS)
    for other in order:
        if other == sweep:
            return None
        labels = config["sweeps"][other]
        if eps in {label(e) for e in labels["eps"]} and nu_c in {label(n) for n in
                                                                    labels["nu_c"]}:
            theirs = job_params(config, other, eps, nu_c, reuse=False)
            if _run_settings(theirs) == mine and _at_least_as_long(theirs, job):
                return (other, eps, nu_c)
    return None

def model_settings(sim):
    """The model of a ``simulation`` block as the API takes it: the plate harmonics as
    [k, amplitude, phase] rows, the impact law's spec, nu and g."""
    return {
        "plate_harmonics": [[int(h["k"]), float(h["amplitude"]), float(h["phase"])]
                            for h in sim.get("plate_harmonics", [])],
        "restitution": dict(sim.get("restitution", defaults.simulation("restitution"))),
        "nu": None if sim.get("nu") is None else float(sim["nu"]),
        "g": float(sim.get("g", defaults.simulation("g"))),
    }

def paper_model(sim):
    """Whether a ``simulation`` block simulates the paper's model: the sinusoid (no harmonic of
    non-zero amplitude) with a constant eps."""
    model = model_settings(sim)
    return (not any(a > 0 for _, a, _ in model["plate_harmonics"])
            and model["restitution"].get("law", "constant") == "constant")

def shared_job_settings(config, sim):
    """The settings every simulation job takes from the config's seed and ``simulation``.

    ``sim``: the job's simulation block (``config["simulation"]``, or a sweep's with its
    overrides, ``sweep_simulation``). Returns a dict: ``model`` (``model_settings``),
    ``base_seed``, ``n_transient``, ``cutoff``, ``n_batches``, ``h0_range`` and
    ``max_events_per_period``; the job's own keys go after it, so that a job's own
    ``n_transient`` (the bifurcation's) wins. Used by the sweep, convergence and bifurcation
    jobs, so that they read these keys one way."""
    return {
        "model": model_settings(sim),
        "base_seed": int(config.get("seed", 0)),
        "n_transient": int(sim["n_transient"]),
        "cutoff": float(sim["cutoff"]),
        "n_batches": int(sim["n_batches"]),
        "h0_range": [float(x) for x in sim["h0_range"]],
        "max_events_per_period": float(sim["max_events_per_period"]),
    }

def job_params(config, sweep, eps, nu_c, reuse=True):
    """Everything one simulation job needs, and nothing else (a change elsewhere in the config
    does not rerun it). With an adaptive length, each run of a point aims at a relative
    standard error of RUN_TARGET_MARGIN * target_rel_se * sqrt(n_seeds), so that the mean of
    the point's n_seeds independent runs reaches target_rel_se."""
    s = config["sweeps"][sweep]
    match_eps = [e for e in s["eps"] if label(e) == eps]
    match_nu = [n for n in s["nu_c"] if label(n) == nu_c]
    if not match_eps or not match_nu:
        raise ValueError(f"no job eps={eps}, nu_c={nu_c} in sweeps.{sweep}")
    sim = sweep_simulation(config, sweep)
    target = sim.get("target_rel_se")
    job = {
        "sweep": sweep,
        "eps": float(match_eps[0]),
        "nu_c": float(match_nu[0]),
        "gamma": [float(g) for g in gamma_grid(s["gamma"])],
        "n_periods": int(s["n_periods"]),
        "n_seeds": int(s["n_seeds"]),
        **shared_job_settings(config, sim),
        "release_noise": float(sim.get("release_noise", 0.0)),
        "eps_noise": float(sim.get("eps_noise", 0.0)),
        "extrapolate_cycles": bool(sim.get("extrapolate_cycles", False)),
        "target_rel_se": None if target is None
        else RUN_TARGET_MARGIN * float(target) * math.sqrt(s["n_seeds"]),
        "max_periods": None if target is None else int(sim["max_periods"]),
        "impact_statistics": int(sim.get("impact_statistics",
                                         defaults.simulation("impact_statistics"))),
    }
    if reuse:
        job["reuse"] = reuse_source(config, sweep, eps, nu_c)
    return job

def job_path(sweep, eps, nu_c):
    """The table of one simulation job (labels as in ``sweep_jobs``)."""
    return f"results/sims/{sweep}/eps{eps}_nuc{nu_c}.parquet"

CONVERGENCE_FORMS = ("release_noise", "eps_noise")
"""The two regularisations of the convergence study (keys of the ``convergence`` config)."""

def convergence_params(config, form):
    """What one job of the convergence study needs: the points, the levels of ``form`` (with
    level 0, the deterministic release, in the release_noise job), the replicates, and the
    simulation settings (no adaptive length: every level runs the same periods)."""
    if form not in CONVERGENCE_FORMS:
        raise ValueError(f"unknown regularisation {form!r}; known: {CONVERGENCE_FORMS}")
    conv, sim = config["convergence"], config["simulation"]
    levels = [float(x) for x in conv[form]]
    if form == "release_noise":
        levels = [0.0] + levels
    return {
        "form": form,
        "levels": levels,
        "points": [(float(p["eps"]), float(p["gamma"])) for p in conv["points"]],
        "n_seeds": int(conv["n_seeds"]),
        "n_periods": int(conv["n_periods"]),
        **shared_job_settings(config, sim),
        "extrapolate_cycles": bool(sim.get("extrapolate_cycles", False)),
    }


# --- the bifurcation diagram's job (its runs: analysis.bifurcation) ---------------------------
BIFURCATION_KEY = "bifurcation"


def bifurcation_defaults():
    """The defaults of the ``bifurcation`` block, from their one home: the config schema
    (workflow/schemas/config.schema.yaml), as the workflow fills them in."""
    return defaults.block(BIFURCATION_KEY)


def bifurcation_block(config):
    """The ``bifurcation`` block of ``config`` with the schema's defaults for the keys it
    leaves out."""
    return {**bifurcation_defaults(), **(config.get(BIFURCATION_KEY) or {})}


def check_bifurcation(config):
    """Checks of the ``bifurcation`` block that the schema cannot express: ValueError naming
    the key."""
    block = bifurcation_block(config)
    try:
        gamma_grid(block["gamma"])
    except ValueError as err:
        raise ValueError(f"config key {BIFURCATION_KEY}.gamma: {err}") from None
    eps = [float(e) for e in block["eps"]]
    if not eps or not all(0.0 <= e < 1.0 for e in eps):
        raise ValueError(f"config key {BIFURCATION_KEY}.eps: each value must be in [0, 1), got "
                         f"{block['eps']!r}")
    if len({label(e) for e in eps}) != len(eps):
        raise ValueError(f"config key {BIFURCATION_KEY}.eps: values collide at 6 significant "
                         f"digits: {block['eps']}")
    for key, low in (("n_seeds", 1), ("n_transient", 0), ("n_impacts", 1)):
        value = block[key]
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise ValueError(f"config key {BIFURCATION_KEY}.{key}: must be an integer >= {low}, "
                             f"got {value!r}")


def bifurcation_params(config):
    """Everything the bifurcation job (``analysis.bifurcation``) needs from the config, and
    nothing else: its block (with the defaults of keys it leaves out), the simulation settings
    shared by every run (``simulation``: cutoff, h0_range, release noise, model, ...) and the
    base seed."""
    check_bifurcation(config)
    block = bifurcation_block(config)
    sim = config["simulation"]
    # the block's own keys after the shared settings: its n_transient, not simulation's, wins
    return {
        **shared_job_settings(config, sim),
        "eps": [float(e) for e in block["eps"]],
        "gamma": [float(g) for g in gamma_grid(block["gamma"])],
        "n_seeds": int(block["n_seeds"]),
        "n_transient": int(block["n_transient"]),
        "n_impacts": int(block["n_impacts"]),
        "release_noise": float(sim.get("release_noise", 0.0)),
        "eps_noise": float(sim.get("eps_noise", 0.0)),
    }
