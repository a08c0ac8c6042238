# Is the nu_c = 0 limit well defined? The convergence study of the regularised release (two
# forms of noise, several levels, a few points) and the deterministic release beside the
# regularised one (sweeps.deterministic), as tables; their figures are drawn by rule figure.


rule convergence_runs:
    input:
        SIM_SOURCES,
        KERNELS,
    output:
        "results/sims/convergence/{form}.parquet",
    log:
        "results/logs/convergence/{form}.log",
    wildcard_constraints:
        form="|".join(pipeline.CONVERGENCE_FORMS),
    group:
        "simulate"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    params:
        job=lambda w: pipeline.convergence_params(config, w.form),
    run:
        pipeline.run_convergence_job_logged(
            params.job, output[0], log[0], threads=threads
        )


rule cycles:
    input:
        sources("analysis"),
        convergence_runs=expand(
            rules.convergence_runs.output[0], form=pipeline.CONVERGENCE_FORMS
        ),
        simulations="results/tables/simulations.parquet",
    output:
        convergence=CYCLE_TABLES["convergence"],
        deterministic=CYCLE_TABLES["deterministic"],
    log:
        "results/logs/cycles.log",
    conda:
        CONDA_ENV
    script:
        "../scripts/cycles.py"
