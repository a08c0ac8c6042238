"""<H_b> and the law of the impacts in the nu_c -> infinity limit at every (eps, Gamma) of the
collision sweeps (bouncing_bead.analysis.renewal_limit.write_table)."""

from pathlib import Path

from bouncing_bead.analysis.renewal_limit import write_table
from bouncing_bead.io import log_to, provenance


def main(smk):
    with log_to(smk.log[0]):
        write_table(points=smk.params.points, output=smk.output.limit,
                    impacts_output=smk.output.impacts,
                    provenance=provenance(smk.config, Path(smk.scriptdir).parents[1]))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
