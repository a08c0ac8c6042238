"""Draw fig2, fig3 and the detection figure of the experiment."""

from bouncing_bead.figures_experiment import make_figures
from bouncing_bead.io import log_to


def main(smk):
    stems = {k: smk.output[k][0].rsplit(".", 1)[0] for k in ("fig2", "fig3", "detection")}
    with log_to(smk.log[0]):
        make_figures(smk.input.events, smk.input.energy, smk.input.constants,
                     smk.input.truth or None, smk.params.eps, smk.params.figures["fig2"],
                     smk.params.figures["detection"], stems)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
