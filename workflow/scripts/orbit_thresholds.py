"""The Fig. 3 thresholds against the bounds of the periodic orbits
(bouncing_bead.analysis.thresholds.write_table)."""

from bouncing_bead.analysis.thresholds import write_table
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        write_table(eps_config=smk.params.eps, tolerance=smk.params.tolerance,
                    output=smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
