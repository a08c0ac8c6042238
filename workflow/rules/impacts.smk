# The statistics at impact, per point of the sweeps: the kernel's per-run statistics averaged
# over each point's runs, with the nu_c -> oo limit (rule renewal_limit) and the fast-bead flux
# map beside them (bouncing_bead.analysis.impacts). The claims C1-C3 read the table (rule
# claims), the figures impact_pdfs, velocity_correlation and phase_memory too.


rule impact_statistics:
    input:
        FIT_SOURCES,
        runs="results/tables/simulations.parquet",
        limit=IMPACT_LIMIT_TABLE,
    output:
        csv=IMPACT_TABLES["csv"],
        parquet=IMPACT_TABLES["parquet"],
    log:
        "results/logs/impact_statistics.log",
    conda:
        CONDA_ENV
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/impact_statistics.py"
