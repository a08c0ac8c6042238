"""Concatenate the simulation jobs into results/tables/simulations.parquet."""

from pathlib import Path

from bouncing_bead.io import log_to, provenance
from bouncing_bead.pipeline import aggregate


def main(smk):
    with log_to(smk.log[0]):
        runs = [p for p in smk.input if p.endswith(".parquet")]
        aggregate(runs, smk.output[0], provenance(smk.config, Path(smk.scriptdir).parents[1]))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
