# The comparison page of the HTML report: our constants beside the paper's, the sensitivity
# table, the verdicts on the nu_c claims, the experiment's settings that warn, the provenance.


rule provenance:
    input:
        FIT_SOURCES,
        tables=ALL_TABLES,
    output:
        report(
            "results/tables/provenance.json",
            caption="../report/provenance.rst",
            category="Constants",
        ),
    log:
        "results/logs/provenance.log",
    conda:
        CONDA_ENV
    params:
        configfiles=CONFIG_FILES,
        reference=REFERENCE_CONFIG,
    script:
        "../scripts/provenance.py"


rule comparison:
    input:
        sources("report.py"),
        constants="results/tables/constants.csv",
        sensitivity="results/tables/sensitivity.csv",
        per_eps="results/tables/nu_c_star.csv",
        claims=CLAIM_TABLES["claims"],
        energy="results/tables/experiment_energy.parquet",
        provenance=rules.provenance.output[0],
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
