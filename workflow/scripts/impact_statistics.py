"""The statistics at impact per point of the sweeps
(bouncing_bead.analysis.impacts.write_tables)."""

from pathlib import Path

from bouncing_bead.analysis.impacts import write_tables
from bouncing_bead.io import log_to, provenance


def main(smk):
    with log_to(smk.log[0]):
        write_tables(runs_path=smk.input.runs, limit_path=smk.input.limit,
                     csv_path=smk.output.csv, parquet_path=smk.output.parquet,
                     provenance=provenance(smk.config, Path(smk.scriptdir).parents[1]))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
