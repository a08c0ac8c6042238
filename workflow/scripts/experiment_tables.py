"""Score the analysis against the ground truth (synthetic only) and write the tables, the
Parquet ones with the run's provenance in their metadata."""

from pathlib import Path

from bouncing_bead.experiment import run_scoring
from bouncing_bead.io import log_to, provenance


def main(smk):
    with log_to(smk.log[0]):
        run_scoring(events=smk.input.events, settings=smk.input.settings,
                    truth_collisions=smk.input.truth_collisions or None,
                    truth_settings=smk.input.truth_settings or None,
                    params=smk.params.detect, gain=smk.params.gain, g=smk.params.g,
                    events_out=smk.output.events, energy_out=smk.output.energy,
                    thresholds_out=smk.output.thresholds,
                    provenance=provenance(smk.config, Path(smk.scriptdir).parents[1]))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
