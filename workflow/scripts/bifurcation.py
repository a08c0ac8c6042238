"""Simulate the bifurcation diagram's runs into results/tables/bifurcation.parquet
(bouncing_bead.analysis.bifurcation), with the provenance in the file's metadata."""

from pathlib import Path

from bouncing_bead.analysis.bifurcation import run_bifurcation
from bouncing_bead.io import log_to, provenance


def main(smk):
    with log_to(smk.log[0]):
        run_bifurcation(smk.params.job, smk.output[0],
                        provenance(smk.config, Path(smk.scriptdir).parents[1]),
                        threads=smk.threads)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
