# The comparison page of the HTML report: our constants beside the paper's, the sensitivity
# table, the verdicts on the nu_c claims, the experiment's settings that warn, the provenance;
# and each table of the report as an HTML page of its own (a CSV in the report is only a
# download link), registered with the table's caption.


rule provenance:
    input:
        FIT_SOURCES,
        tables=ALL_TABLES,
    output:
        "results/tables/provenance.json",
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
        constants_limit=CLAIM_TABLES["constants_limit"],
    output:
        report(
            "results/report/comparison.html",
            caption="../report/comparison.rst",
            category="Constants",
            labels={"name": "paper vs reproduction", "kind": "page"},
        ),
    log:
        "results/logs/comparison.log",
    conda:
        CONDA_ENV
    script:
        "../scripts/comparison.py"


for _name, _page in TABLE_PAGES.items():

    rule:
        # a thread of Snakemake itself, as rule figure: no interpreter start per page
        name:
            f"table_page_{_name}"
        input:
            sources("report.py"),
            table=_page["table"],
        output:
            report(
                f"results/report/{_name}.html",
                caption=f"../report/{_page['caption']}.rst",
                category=_page["category"],
                labels={"name": os.path.basename(_page["table"]), "kind": "table"},
            ),
        log:
            f"results/logs/report/{_name}.log",
        localrule: True
        params:
            title=_page["title"],
        run:
            pipeline.table_page_logged(input.table, output[0], params.title, log[0])
