"""Write the manifest of the user's own recordings (config experiment.recordings)."""

from bouncing_bead.experiment import write_manifest
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        write_manifest(entries=smk.params.recordings, path=smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
