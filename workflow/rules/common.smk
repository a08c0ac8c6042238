# Helpers shared by the other modules: config checks, job lists, package sources.
import bouncing_bead.pipeline as pipeline

try:
    pipeline.check_config(config)
except ValueError as err:
    raise WorkflowError(str(err)) from None


# Snakemake tracks scripts, not the package they import: the package files each stage runs
# are inputs of its rules, so a changed kernel reruns the simulations.
SRC = "src/bouncing_bead/"
# Used only with --sdm conda; the default is the uv environment (see the env file).
CONDA_ENV = "../envs/bouncing_bead.yaml"
SIM_SOURCES = [
    f"{SRC}{f}"
    for f in ("_jit.py", "model.py", "simulate.py", "seeds.py", "pipeline.py")
]
FIT_SOURCES = [f"{SRC}{f}" for f in ("fit.py", "tables.py", "io.py")]
FIGURE_SOURCES = [f"{SRC}figures.py"]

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
FIGURES = [
    f"results/figures/{name}.{ext}"
    for name in ("fig1", "fig4", "fig5", "gamma_s_nu_c", "nu_c_star", "gamma_s_eps")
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


def figure_inputs(wildcards):
    if wildcards.name in ("fig1", "gamma_s_eps"):
        return FREE_FIGURE_INPUTS
    return COLLISION_FIGURE_INPUTS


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
