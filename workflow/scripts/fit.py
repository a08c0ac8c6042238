"""Fit the constants and write the tables of the fit rules (bouncing_bead.tables): the free
sweep alone when the rule has no sensitivity parameter, both sweeps otherwise."""

import pandas as pd

from bouncing_bead.io import log_to, write_csv
from bouncing_bead.tables import fit_all, fit_free_all


def main(smk):
    with log_to(smk.log[0]):
        runs = pd.read_parquet(smk.input.runs)
        if hasattr(smk.params, "sensitivity"):
            out = fit_all(runs, smk.params.fit, smk.params.sensitivity, smk.params.seed)
        else:
            out = fit_free_all(runs, smk.params.fit, smk.params.seed)
        for key, table in out.items():
            write_csv(table, smk.output[key])
        print(out["constants"].to_string())


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
