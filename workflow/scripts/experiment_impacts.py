"""Impact statistics from the detections against the truth
(bouncing_bead.experiment.impacts.write_estimates)."""

from bouncing_bead.experiment.impacts import write_estimates
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        write_estimates(events=smk.input.events, settings=smk.input.settings,
                        truth_collisions=smk.input.truth_collisions or None,
                        truth_settings=smk.input.truth_settings or None, g=smk.params.g,
                        eps=smk.params.eps, output=smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
