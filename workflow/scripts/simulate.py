"""Simulate one (sweep, eps, nu_c) line of points: see bouncing_bead.pipeline.run_sweep_job."""

from bouncing_bead.io import log_to
from bouncing_bead.pipeline import run_sweep_job


def main(smk):
    with log_to(smk.log[0]):
        run_sweep_job(smk.params.job, smk.output[0], threads=smk.threads)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
