"""Draw one figure of the reproduction (bouncing_bead.figures.FIGURES[name])."""

from bouncing_bead.figures import draw
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        inputs = {k: v for k, v in dict(smk.input).items() if k != "sources"}
        draw(smk.wildcards.name, inputs, smk.params.figures,
             [smk.output.png, smk.output.pdf])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
