# Figures: they read only the tables, so restyling one reruns no simulation.


rule figure:
    input:
        FIGURE_SOURCES,
        points="results/tables/points.csv",
        constants="results/tables/constants.csv",
        lines="results/tables/lines.csv",
        per_eps="results/tables/nu_c_star.csv",
        runs="results/tables/simulations.parquet",
    output:
        png=report(
            "results/figures/{name}.png",
            caption="../report/{name}.rst",
            category="Figures",
        ),
        pdf="results/figures/{name}.pdf",
    params:
        figures=config["figures"],
    log:
        "results/logs/figures/{name}.log",
    wildcard_constraints:
        name="fig1|fig4|fig5|gamma_s_nu_c|nu_c_star|gamma_s_eps",
    script:
        "../scripts/figure.py"


for _name in ("fig1", "fig4", "fig5"):

    rule:
        name:
            _name
        input:
            f"results/figures/{_name}.png",
            f"results/figures/{_name}.pdf",
