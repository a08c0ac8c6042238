# Figures: they read only the tables, so restyling one reruns no simulation. Fig. 1 and the
# per-eps Gamma_s need only the free sweep.


rule figure:
    input:
        unpack(figure_inputs),
        sources=FIGURE_SOURCES,
    output:
        png=report(
            "results/figures/{name}.png",
            caption="../report/figure.rst",
            category="Figures",
        ),
        pdf="results/figures/{name}.pdf",
    log:
        "results/logs/figures/{name}.log",
    wildcard_constraints:
        name="fig1|fig4|fig5|gamma_s_nu_c|nu_c_star|gamma_s_eps",
    conda:
        CONDA_ENV
    params:
        figures=config["figures"],
    script:
        "../scripts/figure.py"


for _name in ("fig1", "fig4", "fig5"):

    rule:
        name:
            _name
        input:
            f"results/figures/{_name}.png",
            f"results/figures/{_name}.pdf",
