"""The workflow's steps as plain functions (the Snakemake scripts only unpack and call these).

Sweeps are described by the config (see config/config.yaml); one simulation job is one
(sweep, eps, nu_c) line of points over the Gamma grid, ``n_seeds`` initial conditions each.
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np

from . import defaults
from .seeds import point_seed

SWEEPS = ("free", "collisions")
"""The sweeps every config has; others (e.g. ``deterministic``) are optional."""

RUN_TARGET_MARGIN = 0.5
"""A run's own error is a batch-means estimate from ~20 batches (itself uncertain by ~16 %,
and at eps = 0.95 below the scatter of independent runs by ~1.6x), and a run that stops when
it first meets its target stops on a low estimate: each run aims below its share of the
point's target by this factor (0.7 left 4 of 166 Fig. 1 points at 0.50-0.64 %)."""


def load_config_file(path):
    """A YAML config file as a dict; a syntax error names the file, the line and the column
    (Snakemake's own message names neither). Raises ValueError."""
    import yaml

    try:
        with open(path) as fh:
            data = yaml.safe_load(fh)
    except OSError as err:
        raise ValueError(f"config file {path}: cannot be read ({err.strerror or err})") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f", line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        what = getattr(err, "problem", None) or str(err)
        raise ValueError(f"config file {path}{where}: not valid YAML: {what}") from None
    if not isinstance(data, dict):
        raise ValueError(f"config file {path}: not a mapping of keys (got "
                         f"{type(data).__name__})")
    return data


def check_config_file(path, schemas):
    """Everything the workflow checks of a config before any job: YAML syntax (file, line),
    the schemas (``schemas``: the directory of config.schema.yaml and experiment.schema.yaml;
    missing keys take their defaults), and ``check_config``. Returns the config with the
    defaults filled in; raises ValueError naming the file and the key."""
    config = load_config_file(path)
    try:
        validate_config(config, schemas)
    except (ValueError, KeyError):
        raise ValueError(config_error(config, schemas, [path])) from None
    try:
        check_config(config)
    except ValueError as err:
        raise ValueError(f"config file {path}: {err}") from None
    return config


def validate_config(config, schemas):
    """Check ``config`` against ``schemas``/config.schema.yaml and its experiment block against
    experiment.schema.yaml (JSON Schema 2020-12), filling in the defaults of the keys it leaves
    out, as ``snakemake.utils.validate`` does: at every object the schema describes, each
    property with a default that the object lacks is set to (a copy of) it before the object
    is checked. The schemas are read with libyaml's loader where it is built (Snakemake's
    validate reads them with a pure-Python one: ~0.3 s of every start). Raises ValueError
    (the first error; ``config_error`` words it for the user)."""
    import copy

    from jsonschema import Draft202012Validator, validators
    from jsonschema.exceptions import ValidationError

    properties = Draft202012Validator.VALIDATORS["properties"]

    def set_defaults(validator, props, instance, schema):
        if validator.is_type(instance, "object"):
            for key, sub in props.items():
                if isinstance(sub, dict) and "default" in sub and key not in instance:
                    instance[key] = copy.deepcopy(sub["default"])
        yield from properties(validator, props, instance, schema)

    filling = validators.extend(Draft202012Validator, {"properties": set_defaults})
    try:
        filling(defaults.read_schema(schemas, "config")).validate(config)
        filling(defaults.read_schema(schemas, "experiment")).validate(config["experiment"])
    except ValidationError as err:
        raise ValueError(err.message) from None


def config_error(config, schemas, files):
    """A short message (a few lines: the key, what is wrong, what is allowed, the file) for a
    config that fails its schemas; Snakemake's own prints the whole config and schema."""
    from pathlib import Path

    import jsonschema
    from jsonschema.exceptions import best_match

    where = ", ".join(str(f) for f in files) or "the config"
    parts = [("config", config, [])]
    if isinstance(config, dict) and isinstance(config.get("experiment"), dict):
        parts.append(("experiment", config["experiment"], ["experiment"]))
    for name, data, prefix in parts:
        schema = defaults.read_schema(schemas, name)
        err = best_match(jsonschema.Draft202012Validator(schema).iter_errors(data))
        if err is None:
            continue
        key = ".".join(str(x) for x in prefix + list(err.absolute_path)) or "(top level)"
        lines = [f"config file {where}: invalid value at key {key}"]
        if err.validator == "additionalProperties":
            extra = sorted(set(err.instance) - set(err.schema.get("properties", {})))
            allowed = sorted(err.schema.get("properties", {}))
            lines.append(f"  unknown key(s): {', '.join(map(str, extra))}")
            lines.append(f"  allowed here: {', '.join(allowed)}")
        elif err.validator == "required":
            lines.append(f"  {err.message}")
        else:
            shown = repr(err.instance)
            shown = shown if len(shown) <= 80 else shown[:77] + "..."
            lines.append(f"  value: {shown}")
            lines.append(f"  {_short(err.message)}")
            desc = err.schema.get("description")
            if desc:
                lines.append(f"  allowed: {_short(' '.join(str(desc).split()))}")
        lines.append(f"  (schema: {Path(schemas) / f'{name}.schema.yaml'})")
        return "\n".join(lines)
    return f"config file {where}: does not match its schema"


def _short(text, n=200):
    text = str(text)
    return text if len(text) <= n else text[: n - 3] + "..."


def _check_model(config):
    """The model of ``simulation`` checked as the API checks it, and the parts of the config
    that assume the paper's model refused with another."""
    from .sim.checks import check_model

    try:
        check_model(**model_settings(config["simulation"]))
    except ValueError as err:
        raise ValueError(f"config key simulation (plate_harmonics, restitution, nu, g): "
                         f"{err}") from None
    if paper_model(config["simulation"]):
        return
    for key, why in SINUSOID_ONLY.items():
        if key.split(".")[1] in config["sweeps"]:
            raise ValueError(f"config key {key}: {why}; with simulation.plate_harmonics or "
                             f"simulation.restitution set, leave {key} out")


def config_warnings(config):
    """What a config chooses that its results must own up to: the sweeps the constants are
    fitted from (fit.free_sweep and collisions) with the paper's deterministic release, whose
    replicates are not independent (the shipped sweeps.deterministic, a named variant, does
    not warn unless it is fitted). Returns a list of messages."""
    fitted = dict.fromkeys([config["fit"].get("free_sweep", "free"), "collisions"])
    out = []
    for name in fitted:
        if name not in config["sweeps"]:
            continue
        sim = sweep_simulation(config, name)
        if sim.get("release_noise", 0.0) == 0 and sim.get("eps_noise", 0.0) == 0:
            where = (f"sweeps.{name}.simulation.release_noise"
                     if "release_noise" in config["sweeps"][name].get("simulation", {})
                     else "simulation.release_noise")
            out.append(f"{where} = 0: sweeps.{name} runs the paper's deterministic release; "
                       "its replicates are not independent (a run that sticks ends on the "
                       "cycle round-off picks), so the error bars of the constants fitted from "
                       "it understate the scatter (constants.csv notes it). The recommended "
                       "value is 1e-3 (the schema's default).")
    return out


def shown_path(path, base):
    """``path`` relative to the directory ``base`` when it lies inside it (a config file named
    as the user names it), else as it is."""
    import os

    rel = os.path.relpath(os.path.abspath(path), os.path.abspath(base))
    return str(path) if rel.startswith("..") else rel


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


FITTED_SWEEPS = ("free", "collisions", "deterministic", "limit")
"""Sweeps whose points enter the fits: their error bars need >= 2 independent runs."""

RECORDING_SUFFIXES = (".csv", ".parquet", ".pq")


def check_recordings(config):
    """With ``experiment.source: recordings``, every listed file must exist, be readable and
    have a known format, before any job runs (an existing result of another input must never
    stand in for it). Returns [(file, size, mtime_ns)] of the files; raises ValueError naming
    the entry and the path."""
    import os

    exp = config["experiment"]
    if exp["source"] == "synthetic":
        return []
    entries = exp.get("recordings") or []
    if not entries:
        raise ValueError("config key experiment.recordings: empty, but experiment.source is "
                         "'recordings'; list your files there, or set source: synthetic")
    out = []
    for i, entry in enumerate(entries):
        path = str(entry.get("file", ""))
        where = f"config key experiment.recordings[{i}].file = {path!r}"
        if not os.path.isfile(path):
            raise ValueError(f"{where}: no such file (paths are relative to the directory "
                             f"Snakemake runs in, {os.getcwd()})")
        if not os.access(path, os.R_OK):
            raise ValueError(f"{where}: the file is not readable")
        if not path.lower().endswith(RECORDING_SUFFIXES):
            raise ValueError(f"{where}: unknown format; use one of {list(RECORDING_SUFFIXES)}")
        st = os.stat(path)
        out.append((path, st.st_size, st.st_mtime_ns))
    return out


def check_config(config):
    """Checks that a JSON schema cannot express; raises ValueError naming the key."""
    _check_model(config)
    for name in FITTED_SWEEPS:
        n_seeds = config["sweeps"].get(name, {}).get("n_seeds", 2)
        if n_seeds < 2:
            raise ValueError(f"config key sweeps.{name}.n_seeds: {n_seeds} gives no error "
                             "estimate (the errors come from the scatter of independent runs); "
                             "use >= 2 (8 in the full config)")
    for name in sweep_names(config):
        sweep = config["sweeps"][name]
        sim = sweep_simulation(config, name)
        where = f"sweeps.{name}.simulation" if "simulation" in sweep else "simulation"
        if sim.get("target_rel_se") is not None:
            if sim.get("max_periods") is None:
                raise ValueError(f"config key {where}.max_periods: required with "
                                 "target_rel_se (the cap of the adaptive run length)")
            if sim["max_periods"] < sweep["n_periods"]:
                raise ValueError(f"config key {where}.max_periods: {sim['max_periods']} is "
                                 f"below sweeps.{name}.n_periods = {sweep['n_periods']}")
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
    for name in ("free", "collisions"):
        grid = gamma_grid(config["sweeps"][name]["gamma"])
        inside = int(np.sum((grid >= lo - 1e-9) & (grid <= hi + 1e-9)))
        if inside == 0:
            raise ValueError(
                f"config key fit.gamma_range: [{lo:g}, {hi:g}] holds {inside} of the "
                f"{len(grid)} Gamma points of sweeps.{name} ({grid[0]:g} ... {grid[-1]:g}), "
                "so every one of its runs would be left out of the fits")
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


SINUSOID_ONLY = {
    "sweeps.limit": "the nu_c -> oo limit is compared with the Markov chain of "
                    "analysis/renewal_limit.py, which is derived for the sinusoid with a "
                    "constant eps",
}
"""Parts of a config that assume the paper's model, and why: with another plate motion or
impact law they are refused (check_config) rather than compared with the wrong reference."""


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
    }
    if reuse:
        job["reuse"] = reuse_source(config, sweep, eps, nu_c)
    return job


def job_path(sweep, eps, nu_c):
    """The table of one simulation job (labels as in ``sweep_jobs``)."""
    return f"results/sims/{sweep}/eps{eps}_nuc{nu_c}.parquet"


def run_sweep_job(job, output, threads=1, log=print, reuse=None):
    """Simulate one line of points and write it to ``output`` (parquet, atomically).

    ``reuse``: the table of the job ``job["reuse"]`` names (same physics, runs at least as
    long): its rows at this job's points are copied whole (their length included), only the
    sweep column is this job's."""
    import pyarrow.parquet as pq

    from .io import write_parquet
    from .sim.api import SimulationBudgetError, simulate_columns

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
    t0 = time.perf_counter()
    try:
        fresh = simulate_columns(
            {k: v[todo] for k, v in cols.items()}, threads=threads, **job["model"],
            h0_range=tuple(job["h0_range"]), n_batches=job["n_batches"],
            max_events_per_period=job["max_events_per_period"],
            release_noise=job["release_noise"], eps_noise=job["eps_noise"],
            extrapolate_cycles=job["extrapolate_cycles"], target_rel_se=job["target_rel_se"],
            max_periods=job["max_periods"])
    except SimulationBudgetError as err:
        # The workflow's user changes the config, not the call: say which keys.
        raise SimulationBudgetError(
            f"sweeps.{job['sweep']} job eps={job['eps']:g}, nu_c={job['nu_c']:g} (nothing "
            f"written to {output}): {err}. In the config, raise "
            f"simulation.max_events_per_period (now {job['max_events_per_period']:g}) or "
            f"simulation.cutoff (now {job['cutoff']:g}), or leave this point out of "
            f"sweeps.{job['sweep']}") from None
    kernel = time.perf_counter() - t0
    res = {}
    for key, col in fresh.items():
        # strings as objects: a copied label may be longer than the fresh ones
        full = np.empty(len(gamma), dtype=object if col.dtype.kind == "U" else col.dtype)
        full[todo] = col
        if copied:
            mine, theirs = list(copied), list(copied.values())
            full[mine] = (cols[key][mine] if key == "sweep"
                          else np.asarray(other[key], dtype=full.dtype)[theirs])
        res[key] = full.astype(str) if col.dtype.kind == "U" else full
    write_parquet(res, output, {"kernel_seconds": f"{kernel:.6f}"})
    n_coll = int(fresh["n_collisions"].sum())
    log(f"{job['sweep']} eps={job['eps']} nu_c={job['nu_c']}: {len(todo)} runs simulated, "
        f"{len(copied)} copied from {reuse}, {n_coll} collisions, kernel {kernel:.3f} s "
        f"({n_coll / max(kernel, 1e-9) / 1e6:.2f} M collisions/s; kernel_seconds={kernel:.6f})")
    return res


def run_sweep_job_logged(job, output, log_path, threads=1, reuse=None):
    """``run_sweep_job`` writing its report, or the traceback of its failure, to ``log_path``.

    The workflow calls this from a ``run:`` block, in a thread of the Snakemake process (the
    default profile sets force-use-threads): the package is imported once per workflow instead
    of once per job, and the kernels release the GIL. So it never touches sys.stdout, which
    the other thread shares."""
    _logged(run_sweep_job, log_path, job, output, threads=threads, reuse=reuse)


_FIGURE_LOCK = threading.Lock()
"""pyplot keeps global state (the current figure): the figures that the workflow draws in
threads of the Snakemake process are drawn one at a time."""


def draw_figure_logged(name, inputs, params, outputs, log_path):
    """``plots.paper.draw`` of the simulation figure ``name``, for the workflow's ``run:``
    block (a thread of the Snakemake process, as ``run_sweep_job_logged``): no interpreter to
    start nor matplotlib and the package to import for each figure (~1.5 s each)."""

    def step(log):
        import matplotlib.pyplot as plt

        from .plots.paper import draw

        with _FIGURE_LOCK:
            try:
                draw(name=name, inputs=inputs, params=params, outputs=outputs)
            finally:  # a drawing that failed leaves no figure in this long-lived process
                plt.close("all")
        log(f"figure {name}: {', '.join(outputs)}")

    _logged(step, log_path)


def aggregate_logged(inputs, output, config, directory, log_path):
    """``aggregate`` for the workflow's ``run:`` block (as ``run_sweep_job_logged``), with the
    provenance of ``config`` and the checkout ``directory``."""
    from .io import provenance

    def step(log):
        runs = [p for p in inputs if str(p).endswith(".parquet")]
        aggregate(runs, output, provenance(config, directory))
        log(f"{len(runs)} tables -> {output}")

    _logged(step, log_path)


def table_page_logged(table, output, title, log_path):
    """``report.write_table_page`` for the workflow's ``run:`` block (as
    ``run_sweep_job_logged``)."""

    def step(log):
        from .report import write_table_page

        write_table_page(table, output, title)
        log(f"{table} -> {output}")

    _logged(step, log_path)


def _logged(step, log_path, *args, **kwargs):
    """Run ``step(*args, log=..., **kwargs)`` with its messages, or the traceback of its
    failure, in the file ``log_path``."""
    import traceback
    from pathlib import Path

    from .io import WriteError

    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    with open(log_path, "w") as fh:
        try:
            step(*args, log=lambda msg: print(msg, file=fh), **kwargs)
        except WriteError as err:  # the path and the cause say it all
            print(f"error: {err}", file=fh)
            raise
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


def run_convergence_job(job, output, threads=1, log=print):
    """Every (level, point, replicate) of one regularisation; same seeds at every level."""
    from .io import write_parquet
    from .sim.api import simulate_columns

    tables = []
    t0 = time.perf_counter()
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
                               extrapolate_cycles=job["extrapolate_cycles"], **noise)
        form = "deterministic" if level == 0.0 else job["form"]
        res["form"] = np.full(len(rows), form)
        res["level"] = np.full(len(rows), level)
        tables.append(res)
    out = {k: np.concatenate([t[k] for t in tables]) for k in tables[0]}
    write_parquet(out, output, {"kernel_seconds": f"{time.perf_counter() - t0:.6f}"})
    log(f"convergence {job['form']}: {len(out['mean_H'])} runs, "
        f"{int(out['n_collisions'].sum())} collisions, {time.perf_counter() - t0:.2f} s")


def run_convergence_job_logged(job, output, log_path, threads=1):
    """``run_convergence_job`` with its report or traceback in ``log_path`` (see
    ``run_sweep_job_logged``)."""
    _logged(run_convergence_job, log_path, job, output, threads=threads)
