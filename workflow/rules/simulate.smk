# Simulation jobs (one per sweep, eps and nu_c: a line of points over Gamma), the table of each
# sweep, and the table of all runs.


rule source_stamp:
    # The SHA-256 of the package files a rule runs, the one input that stands for them
    # (workflow/rules/common.smk, sources()).
    input:
        stamped_files,
    output:
        f"{SOURCE_STAMPS}/{{name}}.sha256",
    log:
        "results/logs/source_stamp/{name}.log",
    wildcard_constraints:
        name=r"[^/]+",
    run:
        pipeline.write_source_stamp(input, output[0], log[0])


rule kernels:
    # The kernels compiled once, first, in Snakemake's process (a thread, as rule simulate),
    # for the jobs that call them: in a fresh checkout each process that needed them before
    # the cache held them compiled them itself (~20 s each). The model variants' plates are
    # their own kernels, compiled in their job, which runs meanwhile.
    input:
        SIM_SOURCES,
    output:
        KERNELS,
    log:
        "results/logs/kernels.log",
    priority: PRIORITY_FIRST
    threads: 1
    run:
        pipeline.compile_kernels_logged(output[0], log[0])


rule simulate:
    # A one-call run: block, not a script: with force-use-threads (profiles/default) it runs in
    # a thread of Snakemake itself, which saves the ~2 s of interpreter start and imports that a
    # script job pays, 52 times in the full config (see docs/development.md, Speed).
    input:
        unpack(reused_runs),
        sources=SIM_SOURCES,
        kernels=KERNELS,
    output:
        "results/sims/{sweep}/eps{eps}_nuc{nu_c}.parquet",
    log:
        "results/logs/simulate/{sweep}/eps{eps}_nuc{nu_c}.log",
    priority: simulate_priority
    group:
        "simulate"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    params:
        job=job_params,
    run:
        pipeline.run_sweep_job_logged(
            params.job, output[0], log[0], threads=threads, reuse=input.get("reuse")
        )


rule aggregate_sweep:
    input:
        lambda w: sim_outputs(w.sweep),
    output:
        "results/tables/runs_{sweep}.parquet",
    log:
        "results/logs/aggregate_{sweep}.log",
    priority: lambda w: PRIORITY_CHAIN if w.sweep == "free" else 0
    run:
        pipeline.aggregate_logged(input, output[0], config, BEAD_DIR, log[0])


rule aggregate:
    input:
        expand("results/tables/runs_{sweep}.parquet", sweep=SWEEP_NAMES),
    output:
        "results/tables/simulations.parquet",
    log:
        "results/logs/aggregate.log",
    run:
        pipeline.aggregate_logged(input, output[0], config, BEAD_DIR, log[0])
