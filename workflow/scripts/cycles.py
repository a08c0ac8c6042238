"""Write the convergence and deterministic-release tables (bouncing_bead.analysis.cycles)."""

from bouncing_bead.analysis.cycles import write_cycle_tables
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        write_cycle_tables(convergence_runs=list(smk.input.convergence_runs),
                           simulations=smk.input.simulations,
                           convergence=smk.output.convergence,
                           deterministic=smk.output.deterministic)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
