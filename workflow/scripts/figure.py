"""Draw one simulation figure of the registry (bouncing_bead.plots.FIGURES[name]) with
bouncing_bead.plots.paper.draw."""

from bouncing_bead.io import log_to
from bouncing_bead.plots.paper import draw


def main(smk):
    with log_to(smk.log[0]):
        draw(name=smk.wildcards.name, inputs=dict(smk.input), params=smk.params.figures,
             outputs=[smk.output.png, smk.output.pdf])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
