# Figures: they read only the tables, so restyling one reruns no simulation. Fig. 1 and the
# per-eps Gamma_s need only the free sweep.


rule figure:
    # a thread of Snakemake itself, as rule simulate: no interpreter start per figure
    input:
        unpack(figure_inputs),
        sources=FIGURE_SOURCES,
    output:
        png=report(
            "results/figures/{name}.png",
            caption="../report/figure.rst",
            category="Figures",
            labels={"name": "{name}", "kind": "figure"},
        ),
        pdf="results/figures/{name}.pdf",
    log:
        "results/logs/figures/{name}.log",
    wildcard_constraints:
        name="|".join(plots.names(plots.SIMULATION_INPUTS)),
    params:
        figures=plots.figure_params(config),
    run:
        pipeline.draw_figure_logged(
            wildcards.name,
            dict(input),
            params.figures,
            [output.png, output.pdf],
            log[0],
        )


# A named rule per simulation figure that reproduces one of the paper's.
for _name in plots.names(plots.SIMULATION_INPUTS, paper_only=True):

    rule:
        name:
            _name
        input:
            f"results/figures/{_name}.png",
            f"results/figures/{_name}.pdf",
