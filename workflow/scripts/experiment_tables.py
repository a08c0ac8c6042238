"""Score the analysis against the ground truth (synthetic only) and write the tables."""

from pathlib import Path

import pyarrow.parquet as pq

from bouncing_bead.experiment import run_scoring
from bouncing_bead.io import log_to, provenance, write_parquet


def main(smk):
    truth = {"collisions": smk.input.truth_collisions or None,
             "settings": smk.input.truth_settings or None}
    with log_to(smk.log[0]):
        run_scoring(smk.input.events, smk.input.settings, truth["collisions"],
                    truth["settings"], smk.params.detect, smk.params.gain, smk.params.g,
                    smk.output.events, smk.output.energy, smk.output.thresholds)
        # The parquet tables carry their provenance in their metadata (rewritten atomically).
        prov = provenance(smk.config, Path(smk.scriptdir).parents[1])
        for path in (smk.output.events, smk.output.energy):
            write_parquet(pq.read_table(path), path, prov)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
