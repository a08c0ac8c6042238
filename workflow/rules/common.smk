# What the other modules share, read only (nothing here writes a file): the config
# (validated here, once), the package sources of each stage, the simulation jobs, every output
# by stage (final_outputs() is rule all's input), and the input functions. What the workflow
# does at parse time beyond reading (the Ctrl-C handler, the corrupt tables set aside, the
# checks of results/ and of a report) is in startup.smk.
import glob
import os
import re

from snakemake.logging import logger

import bouncing_bead.pipeline as pipeline
from bouncing_bead import plots


# --- config --------------------------------------------------------------------------------
def bead_path(*parts):
    """A file of this workflow (BEAD_DIR, the Snakefile's directory), as Snakemake and the
    messages should name it: relative when it lies under the directory Snakemake runs in (a
    run in the checkout: 'src/bouncing_bead/io.py', as before), else absolute (a `module`
    elsewhere: rule inputs are relative to the working directory)."""
    return pipeline.shown_path(os.path.join(BEAD_DIR, *parts), os.getcwd())


# The file(s) the config came from (config/config.yaml unless --configfile), for every message
# and for the provenance of the tables.
CONFIG_FILES = [pipeline.shown_path(f, os.getcwd()) for f in workflow.configfiles] or [
    (
        "the config of the module directive"
        if BEAD_MODULE_CONFIG
        else bead_path("config", "config.yaml")
    )
]
SCHEMA_DIR = os.path.join(BEAD_DIR, "workflow", "schemas")
# The shipped full config: provenance.json records whether a run's sweeps are its own.
REFERENCE_CONFIG = os.path.join(BEAD_DIR, "config", "config.yaml")
try:
    # snakemake.utils.validate's checks and defaults, with the schemas read by libyaml
    # (pipeline.validate_config); skipped where a module says skip_validation, as Snakemake's
    if not workflow.modifier.skip_validation:
        pipeline.validate_config(config, SCHEMA_DIR)
except (ValueError, KeyError):
    # Snakemake's own message prints the whole config and schema: name the key instead
    raise WorkflowError(
        pipeline.config_error(config, SCHEMA_DIR, CONFIG_FILES)
    ) from None
for _warning in pipeline.config_warnings(config):
    logger.warning(f"warning: {_warning}")
try:
    pipeline.check_config(config)
    # what the user's recordings are, as the manifest rule's params: a changed file reruns it
    USER_RECORDINGS = pipeline.check_recordings(config)
except ValueError as err:
    raise WorkflowError(str(err)) from None


# --- package sources -------------------------------------------------------------------------
# Snakemake tracks scripts, not the package they import: the package files each stage runs
# are inputs of its rules, so a changed kernel reruns the simulations. A stage is a subpackage
# of src/bouncing_bead (all its modules, its subpackages' too, by recursive glob) or one
# top-level module. A rule takes them through one file, their stamp (the files' SHA-256, made
# by the source_stamp rule), which an edit of one of them rewrites, and so reruns the rule's
# jobs as the files themselves would: Snakemake checks every input of every ready job at each
# of its job selections, about once a second, and the 30-40 sources of each job were most of
# that work.
SRC = bead_path("src", "bouncing_bead")
# Used only with --sdm conda; the default is the uv environment (see the env file).
CONDA_ENV = "../envs/bouncing_bead.yaml"
# Top-level modules every stage imports.
CORE_SOURCES = [f"{SRC}/{f}" for f in ("__init__.py", "_jit.py", "seeds.py", "io.py")]
# The stamps and the files of each, by the stamp's name (filled as the rules are read).
SOURCE_STAMPS = "results/.sources"
SOURCE_SETS = {}


def source_files(*stages):
    """The package files of the given stages: subpackages ('sim') or modules ('paper.py')."""
    files = list(CORE_SOURCES)
    for stage in stages:
        if stage.endswith(".py"):
            files.append(f"{SRC}/{stage}")
        else:
            files += sorted(glob.glob(f"{SRC}/{stage}/**/*.py", recursive=True))
    return list(dict.fromkeys(files))


def sources(*stages):
    """The stamp of the package files of the given stages (``source_files``), the input that
    stands for them."""
    name = "+".join(re.sub(r"[^\w.]", ".", stage) for stage in stages) or "core"
    SOURCE_SETS[name] = source_files(*stages)
    return f"{SOURCE_STAMPS}/{name}.sha256"


def stamped_files(wildcards):
    """The files of the stamp ``wildcards.name`` (the source_stamp rule)."""
    try:
        return SOURCE_SETS[wildcards.name]
    except KeyError:
        raise WorkflowError(
            f"{SOURCE_STAMPS}/{wildcards.name}.sha256: no rule reads the sources of "
            f"'{wildcards.name}'; the stamps are {', '.join(sorted(SOURCE_SETS))}"
        ) from None


SIM_SOURCES = sources("sim", "pipeline")
# Written once the kernels are compiled (by the kernels rule), an input of every job that calls
# them in the plain sinusoid's model.
KERNELS = "results/kernels.txt"
FIT_SOURCES = sources("analysis", "paper.py")
FIGURE_SOURCES = sources("analysis", "plots", "paper.py")

# --- simulation jobs ------------------------------------------------------------------------
SIM_JOBS = pipeline.sweep_jobs(config)
SWEEP_NAMES = pipeline.sweep_names(config)


def sim_outputs(sweep=None):
    return [
        pipeline.job_path(s, e, n)
        for s, e, n in SIM_JOBS
        if sweep is None or s == sweep
    ]


def job_params(wildcards):
    return pipeline.job_params(config, wildcards.sweep, wildcards.eps, wildcards.nu_c)


def reused_runs(wildcards):
    """The table of the earlier job whose runs this job copies (see pipeline.reuse_source)."""
    source = job_params(wildcards)["reuse"]
    return {"reuse": pipeline.job_path(*source)} if source else {}


# --- the order of the jobs --------------------------------------------------------------------
# Among the jobs that are ready, Snakemake starts those of higher priority first (default 0).
# On a few cores the run ends when its last long job does, so the long single-core jobs, and
# the chain that leads to one, start first: the recordings (then their analysis), the free
# sweep and its fit (then the threshold variant), the model variants, the Markov chain of the
# limit and the limit sweep's longest lines. The many short simulation jobs then fill the
# cores up to the end, and the bifurcation runs last, beside the final fits and figures. Only
# the order changes, never a number (each run's seed comes from its point).
# PRIORITY_FIRST: the kernels' compile, which the jobs that call them wait for (the model
# variants and the Markov chain of the limit fill the other core meanwhile);
# PRIORITY_CHAIN: experiment_generate, the free sweep, its table and its fit; PRIORITY_LONG:
# experiment_analyse, the threshold variant, model_variants, renewal_limit and the limit
# sweep's lines at nu_c >= 300; PRIORITY_LAST: the bifurcation.
PRIORITY_FIRST = 3
PRIORITY_CHAIN = 2
PRIORITY_LONG = 1
PRIORITY_LAST = -1


def simulate_priority(wildcards):
    """The free sweep first; then the limit sweep's lines at nu_c >= 300 (the longest jobs)."""
    if wildcards.sweep == "free":
        return PRIORITY_CHAIN
    if wildcards.sweep == "limit" and float(wildcards.nu_c) >= 300:
        return PRIORITY_LONG
    return 0


# --- outputs: every file the workflow makes, by stage -----------------------------------------
RUN_TABLES = ["results/tables/simulations.parquet"] + [
    f"results/tables/runs_{sweep}.parquet" for sweep in SWEEP_NAMES
]
FREE_FIGURE_INPUTS = dict(
    points="results/tables/points_free.csv",
    constants="results/tables/constants_free.csv",
    lines="results/tables/lines_free.csv",
    runs="results/tables/runs_free.parquet",
)
COLLISION_FIGURE_INPUTS = dict(
    points="results/tables/points.csv",
    constants="results/tables/constants.csv",
    lines="results/tables/lines.csv",
    per_eps="results/tables/nu_c_star.csv",
)
CYCLE_TABLES = dict(
    convergence="results/tables/convergence.csv",
    deterministic="results/tables/deterministic_cycles.csv",
)
# The nu_c -> oo limit and the tests of the paper's nu_c > 0 statements (claims.smk).
CLAIM_TABLES = dict(
    b_nu_c="results/tables/b_nu_c.csv",
    comparison="results/tables/limit_comparison.csv",
    plateau="results/tables/limit_plateau.csv",
    constants_limit="results/tables/limit_constants.csv",
    claims="results/tables/claims.csv",
)
CLAIM_FIGURE_INPUTS = dict(
    limit="results/tables/renewal_limit.csv",
    **{
        k: CLAIM_TABLES[k]
        for k in ("b_nu_c", "comparison", "plateau", "constants_limit")
    },
)
# The statistics at impact (impacts.smk) and the nu_c -> oo limit's (rule renewal_limit).
IMPACT_LIMIT_TABLE = "results/tables/impact_limit.parquet"
IMPACT_TABLES = dict(
    csv="results/tables/impact_statistics.csv",
    parquet="results/tables/impact_statistics.parquet",
)
THRESHOLD_TABLE = "results/tables/orbit_thresholds.csv"
# The same thresholds as orbit bounds of model variants (model_variants.smk).
MODEL_VARIANT_TABLE = "results/tables/model_variants.csv"
MODEL_RAMP_TABLE = "results/tables/model_ramp.csv"
MODEL_VARIANT_FIGURES = [
    "results/figures/model_variants.png",
    "results/figures/model_variants.pdf",
]
# The synthetic experiment again at the eps that reproduces the most Fig. 3 thresholds
# (claims.threshold_variant; rule experiment_threshold_variant).
THRESHOLD_VARIANT = (
    config["claims"]["threshold_variant"]
    and config["experiment"]["source"] == "synthetic"
)
VARIANT_TABLES = (
    dict(
        events="results/tables/experiment_events_threshold_eps.parquet",
        energy="results/tables/experiment_energy_threshold_eps.parquet",
        thresholds="results/tables/experiment_thresholds_threshold_eps.csv",
    )
    if THRESHOLD_VARIANT
    else {}
)
VARIANT_FIGURES = (
    ["results/figures/fig3_threshold_eps.png", "results/figures/fig3_threshold_eps.pdf"]
    if THRESHOLD_VARIANT
    else []
)
# The tables the report shows, each as an HTML page of its own, results/report/<name>.html
# (rules table_page_<name> in report.smk): the table, the caption (workflow/report/<caption>.rst)
# and category of its report entry, and the page's title.
TABLE_PAGES = {
    "constants": dict(
        table="results/tables/constants.csv",
        caption="constants",
        category="Constants",
        title="Constants of Eqs. (3), (7), (8) beside the paper's (constants.csv)",
    ),
    "sensitivity": dict(
        table="results/tables/sensitivity.csv",
        caption="sensitivity",
        category="Constants",
        title="Sensitivity of the constants to the open choices (sensitivity.csv)",
    ),
    "provenance": dict(
        table="results/tables/provenance.json",
        caption="provenance",
        category="Constants",
        title="Provenance of the tables (provenance.json)",
    ),
    "claims": dict(
        table=CLAIM_TABLES["claims"],
        caption="claims",
        category="nu_c claims",
        title="The paper's nu_c claims, tested (claims.csv)",
    ),
    "renewal_limit": dict(
        table=CLAIM_FIGURE_INPUTS["limit"],
        caption="renewal_limit",
        category="nu_c claims",
        title="The nu_c -> infinity limit as a Markov chain (renewal_limit.csv)",
    ),
    "orbit_thresholds": dict(
        table=THRESHOLD_TABLE,
        caption="orbit_thresholds",
        category="nu_c claims",
        title="The Fig. 3 thresholds against the periodic orbits' bounds (orbit_thresholds.csv)",
    ),
    "convergence": dict(
        table=CYCLE_TABLES["convergence"],
        caption="convergence",
        category="Sticking cycles",
        title="Convergence of the regularised release (convergence.csv)",
    ),
    "deterministic_cycles": dict(
        table=CYCLE_TABLES["deterministic"],
        caption="deterministic",
        category="Sticking cycles",
        title="The deterministic release beside the regularised one (deterministic_cycles.csv)",
    ),
    "experiment_thresholds": dict(
        table="results/tables/experiment_thresholds.csv",
        caption="experiment_thresholds",
        category="Experiment",
        title="Thresholds of the synthetic experiment against Fig. 3 (experiment_thresholds.csv)",
    ),
}
TABLE_PAGE_FILES = [f"results/report/{name}.html" for name in TABLE_PAGES]
# What the two fit rules write: the figures' tables but the runs, and the sensitivity table.
FIT_TABLES = [
    path
    for inputs in (FREE_FIGURE_INPUTS, COLLISION_FIGURE_INPUTS)
    for key, path in inputs.items()
    if key != "runs"
] + ["results/tables/sensitivity.csv"]
# The bifurcation diagram's runs (attractors.smk); the atlas reads simulations.parquet.
BIFURCATION_TABLE = "results/tables/bifurcation.parquet"
# The input set of each registered figure (bouncing_bead.plots.INPUTS) as files.
FIGURE_INPUTS = {
    "free": FREE_FIGURE_INPUTS,
    "collisions": COLLISION_FIGURE_INPUTS,
    "cycles": CYCLE_TABLES,
    "claims": CLAIM_FIGURE_INPUTS,
    "atlas": dict(simulations="results/tables/simulations.parquet"),
    "bifurcation": dict(bifurcation=BIFURCATION_TABLE),
    "impacts": dict(
        impacts=IMPACT_TABLES["parquet"],
        limit=IMPACT_LIMIT_TABLE,
        per_eps=COLLISION_FIGURE_INPUTS["per_eps"],
    ),
}


def figure_files(names):
    return [f"results/figures/{name}.{ext}" for name in names for ext in ("png", "pdf")]


# The simulation figures of the registry, drawn one per job by rule figure.
FIGURES = figure_files(plots.names(plots.SIMULATION_INPUTS))
EXP_FIGURES = figure_files(plots.names(("experiment",)))
EXPERIMENT_IMPACT_TABLE = "results/tables/experiment_impacts.csv"
EXPERIMENT_TABLES = [
    "results/tables/experiment_events.parquet",
    "results/tables/experiment_energy.parquet",
    "results/tables/experiment_thresholds.csv",
    EXPERIMENT_IMPACT_TABLE,
]
# Every table under results/tables: the parquet ones carry their provenance in their metadata,
# provenance.json records it for all of them (with their SHA-256), the CSV ones included.
ALL_TABLES = (
    RUN_TABLES
    + FIT_TABLES
    + list(CYCLE_TABLES.values())
    + [CLAIM_FIGURE_INPUTS["limit"], IMPACT_LIMIT_TABLE]
    + list(IMPACT_TABLES.values())
    + list(CLAIM_TABLES.values())
    + [THRESHOLD_TABLE, MODEL_VARIANT_TABLE, MODEL_RAMP_TABLE]
    + [BIFURCATION_TABLE]
    + EXPERIMENT_TABLES
    + list(VARIANT_TABLES.values())
)


def final_outputs():
    """Every table, figure and the comparison page: the input of the default target."""
    return (
        ALL_TABLES
        + ["results/tables/provenance.json"]
        + FIGURES
        + EXP_FIGURES
        + VARIANT_FIGURES
        + MODEL_VARIANT_FIGURES
        + ["results/report/comparison.html"]
        + TABLE_PAGE_FILES
    )


def figure_inputs(wildcards):
    """The tables of the figure's input set in the registry."""
    return FIGURE_INPUTS[plots.FIGURES[wildcards.name].inputs]


# The experiment's intermediate files live under results/experiment/<source>/, so that the
# results of one source can never be taken for those of the other.
EXP_DIR = f"results/experiment/{config['experiment']['source']}"


def experiment_recordings():
    """Recording files: the synthetic ramp's, or the user's from the config."""
    if config["experiment"]["source"] != "synthetic":
        return [r["file"] for r in config["experiment"]["recordings"]]
    from bouncing_bead.experiment.generate import recording_paths

    return recording_paths(config["experiment"], EXP_DIR)
