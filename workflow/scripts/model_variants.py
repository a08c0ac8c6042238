"""The Fig. 3 thresholds as orbit bounds of model variants
(bouncing_bead.analysis.model_variants.write_outputs)."""

from bouncing_bead.analysis.model_variants import write_outputs
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        write_outputs(cfg=smk.params.model_variants, tolerance=smk.params.tolerance,
                      nu=smk.params.nu, g=smk.params.g, table=smk.output.table,
                      figures=smk.output.figures, ramp=smk.output.ramp,
                      ramp_config=smk.params.ramp, release_noise=smk.params.release_noise,
                      seed=smk.params.seed)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
