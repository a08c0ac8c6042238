"""Detect the collisions of every recording, measure the detection efficiency (injected pulses)
and compute the energies (Eqs. 4-5)."""

from bouncing_bead.experiment import run_analysis
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        run_analysis(manifest=smk.input.manifest, params=smk.params.detect, eps=smk.params.eps,
                     g=smk.params.g, events=smk.output.events, settings=smk.output.settings,
                     seed=smk.params.seed, injections=smk.output.injections)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
