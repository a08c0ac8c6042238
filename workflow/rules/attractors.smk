# The attractor atlas and the bifurcation diagram (docs/attractors.md). The atlas is drawn by
# rule figure from simulations.parquet (the free sweep's attractor labels); the bifurcation
# diagram needs the last impacts of settled runs, which no sweep records (record_events keeps
# a run's first events, and a new column in the sweeps would change their tables): it has runs
# of its own (bouncing_bead.analysis.bifurcation), written to
# results/tables/bifurcation.parquet.

try:
    BIFURCATION_JOB = pipeline.bifurcation_params(config)
except ValueError as err:
    raise WorkflowError(str(err)) from None


rule bifurcation:
    input:
        sources("sim", "pipeline", "analysis/bifurcation.py"),
        KERNELS,
    output:
        report(
            BIFURCATION_TABLE,
            caption="../report/bifurcation.rst",
            category="Attractors",
        ),
    log:
        "results/logs/bifurcation.log",
    priority: PRIORITY_LAST
    conda:
        CONDA_ENV
    threads: 2
    resources:
        mem_mb=1000,
        runtime=30,
    params:
        job=BIFURCATION_JOB,
    script:
        "../scripts/bifurcation.py"


# Both figures of this file: `uv run snakemake -j2 attractors`.
rule attractors:
    input:
        figure_files(["atlas", "bifurcation"]),
