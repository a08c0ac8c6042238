"""Simulate the Gamma ramp and write its recordings, manifest and ground truth."""

from bouncing_bead.experiment import run_ramp
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        run_ramp(config=smk.params.experiment, recordings=list(smk.output.recordings),
                 manifest=smk.output.manifest, truth_collisions=smk.output.collisions,
                 truth_settings=smk.output.truth, release_noise=smk.params.release_noise)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
