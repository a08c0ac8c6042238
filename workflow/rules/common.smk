# Helpers shared by the other modules: config checks, job lists, package sources.
import glob

import bouncing_bead.pipeline as pipeline

try:
    pipeline.check_config(config)
except ValueError as err:
    raise WorkflowError(str(err)) from None


# Snakemake tracks scripts, not the package they import: the package files each stage runs
# are inputs of its rules, so a changed kernel reruns the simulations. A stage is a subpackage
# of src/bouncing_bead (all its modules, by glob) or one top-level module.
SRC = "src/bouncing_bead"
# Used only with --sdm conda; the default is the uv environment (see the env file).
CONDA_ENV = "../envs/bouncing_bead.yaml"
# Top-level modules every stage imports.
CORE_SOURCES = [f"{SRC}/{f}" for f in ("__init__.py", "_jit.py", "seeds.py", "io.py")]


def sources(*stages):
    """The package files of the given stages: subpackage names ('sim') or modules ('fit.py')."""
    files = list(CORE_SOURCES)
    for stage in stages:
        if stage.endswith(".py"):
            files.append(f"{SRC}/{stage}")
        else:
            files += sorted(glob.glob(f"{SRC}/{stage}/*.py"))
    return list(dict.fromkeys(files))


SIM_SOURCES = sources("sim", "pipeline.py")
FIT_SOURCES = sources("analysis", "paper.py")
FIGURE_SOURCES = sources("analysis", "plots", "paper.py")

SIM_JOBS = pipeline.sweep_jobs(config)


def sim_outputs(sweep=None):
    return [
        f"results/sims/{s}/eps{e}_nuc{n}.parquet"
        for s, e, n in SIM_JOBS
        if sweep is None or s == sweep
    ]


def job_params(wildcards):
    return pipeline.job_params(config, wildcards.sweep, wildcards.eps, wildcards.nu_c)


TABLES = [
    "results/tables/simulations.parquet",
    "results/tables/constants_free.csv",
    "results/tables/constants.csv",
    "results/tables/lines.csv",
    "results/tables/nu_c_star.csv",
    "results/tables/points.csv",
    "results/tables/sensitivity.csv",
]

from bouncing_bead import plots

# The simulation figures of the registry (bouncing_bead.plots.FIGURES), drawn by rule figure.
FIGURES = [
    f"results/figures/{name}.{ext}"
    for name in plots.names(plots.SIMULATION_INPUTS)
    for ext in ("png", "pdf")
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


FIGURE_INPUTS = {"free": FREE_FIGURE_INPUTS, "collisions": COLLISION_FIGURE_INPUTS}


def figure_inputs(wildcards):
    """The tables of the figure's input set in the registry."""
    return FIGURE_INPUTS[plots.FIGURES[wildcards.name].inputs]


def experiment_recordings():
    """Recording files: the synthetic ramp's, or the user's from the config."""
    if config["experiment"]["source"] != "synthetic":
        return [r["file"] for r in config["experiment"]["recordings"]]
    from bouncing_bead.experiment import gamma_ramp, recording_name

    r = config["experiment"]["ramp"]
    ext = config["experiment"]["sensor"]["format"]
    return [
        f"results/experiment/recordings/{recording_name(s.step, s.direction, s.gamma)}.{ext}"
        for s in gamma_ramp(
            r["gamma_max"], r["gamma_min"], r["step"], r["gamma_floor"]
        ).itertuples()
    ]
