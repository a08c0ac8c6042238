# Helpers shared by the rule modules: config checks, job lists, package sources, provenance.
import bouncing_bead.pipeline as pipeline

try:
    pipeline.check_config(config)
except ValueError as err:
    raise WorkflowError(str(err)) from None


wildcard_constraints:
    sweep="free|collisions",
    eps=r"[0-9.e+-]+",
    nu_c=r"[0-9.e+-]+",


# Snakemake tracks scripts, not the package they import: the package files each stage runs
# are inputs of its rules, so a changed kernel reruns the simulations.
SRC = "src/bouncing_bead/"
SIM_SOURCES = [SRC + f for f in ("_jit.py", "model.py", "simulate.py", "seeds.py", "pipeline.py")]
FIT_SOURCES = [SRC + f for f in ("fit.py", "tables.py", "io.py")]
FIGURE_SOURCES = [SRC + "figures.py"]
PACKAGE_SOURCES = SIM_SOURCES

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
