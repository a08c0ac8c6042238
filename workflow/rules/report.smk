# The comparison page of the HTML report: our constants beside the paper's, the sensitivity
# table and the provenance of the run.


rule comparison:
    input:
        FIT_SOURCES,
        constants="results/tables/constants.csv",
        sensitivity="results/tables/sensitivity.csv",
        per_eps="results/tables/nu_c_star.csv",
        runs="results/tables/simulations.parquet",
    output:
        report(
            "results/report/comparison.html",
            caption="../report/comparison.rst",
            category="Constants",
        ),
    log:
        "results/logs/comparison.log",
    conda:
        CONDA_ENV
    script:
        "../scripts/comparison.py"
