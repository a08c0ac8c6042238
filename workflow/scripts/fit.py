"""Fit Eqs. (3), (7), (8) to both sweeps and write the fit rule's tables, the sensitivity
included (bouncing_bead.analysis.constants.write_tables)."""

from bouncing_bead.analysis.constants import write_tables
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        write_tables(runs=smk.input.runs, fit_cfg=smk.params.fit,
                     variants=smk.params.sensitivity, seed=smk.params.seed,
                     constants=smk.output.constants, lines=smk.output.lines,
                     per_eps=smk.output.per_eps, points=smk.output.points,
                     sensitivity=smk.output.sensitivity)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
