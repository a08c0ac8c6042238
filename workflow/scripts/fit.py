"""Fit the constants and write the tables of the fit rule (bouncing_bead.tables.fit_all)."""

import pandas as pd

from bouncing_bead.io import log_to, write_csv
from bouncing_bead.tables import fit_all


def main(smk):
    with log_to(smk.log[0]):
        out = fit_all(pd.read_parquet(smk.input.runs), smk.params.fit, smk.params.sensitivity,
                      smk.params.seed)
        for key in ("constants", "lines", "per_eps", "points", "sensitivity"):
            write_csv(out[key], smk.output[key])
        print(out["constants"].to_string())


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
