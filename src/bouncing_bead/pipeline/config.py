"""The config, checked: its file read, validated against the schemas, and the checks a
schema cannot express, each error naming the key (what the workflow does once at parse time)."""

from __future__ import annotations

import numpy as np

from .. import defaults
from .jobs import gamma_grid, label, model_settings, paper_model, sweep_names, sweep_simulation

__all__ = [
    "load_config_file",
    "check_config_file",
    "validate_config",
    "config_error",
    "config_warnings",
    "shown_path",
    "FITTED_SWEEPS",
    "RECORDING_SUFFIXES",
    "check_recordings",
    "check_config",
    "SINUSOID_ONLY",
]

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
    from ..sim.checks import check_model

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

SINUSOID_ONLY = {
    "sweeps.limit": "the nu_c -> oo limit is compared with the Markov chain of "
                    "analysis/renewal_limit.py, which is derived for the sinusoid with a "
                    "constant eps",
}
"""Parts of a config that assume the paper's model, and why: with another plate motion or
impact law they are refused (check_config) rather than compared with the wrong reference."""
