"""The Fig. 3 thresholds as orbit bounds of model variants: the tables
(bouncing_bead.analysis.model_variants.write_tables), then their figure
(bouncing_bead.plots.model_variants.save_figure)."""

from bouncing_bead.analysis.model_variants import write_tables
from bouncing_bead.io import log_to
from bouncing_bead.plots.model_variants import save_figure


def main(smk):
    with log_to(smk.log[0]):
        table = write_tables(cfg=smk.params.model_variants, tolerance=smk.params.tolerance,
                             nu=smk.params.nu, g=smk.params.g, table=smk.output.table,
                             ramp=smk.output.ramp, ramp_config=smk.params.ramp,
                             release_noise=smk.params.release_noise, seed=smk.params.seed)
        save_figure(table, float(smk.params.tolerance), smk.output.figures)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
