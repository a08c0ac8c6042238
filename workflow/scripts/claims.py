"""The tests of the paper's nu_c > 0 statements (bouncing_bead.analysis.claims.write_tables)."""

from bouncing_bead.analysis.claims import write_tables
from bouncing_bead.io import log_to


def main(smk):
    with log_to(smk.log[0]):
        write_tables(runs=smk.input.runs, limit=smk.input.limit,
                     constants=smk.input.constants, fit_cfg=smk.params.fit,
                     claims_cfg=smk.params.claims, seed=smk.params.seed,
                     b_nu_c=smk.output.b_nu_c, comparison=smk.output.comparison,
                     plateau=smk.output.plateau, constants_limit=smk.output.constants_limit,
                     claims=smk.output.claims, impacts=smk.input.impacts,
                     nu_c_star=smk.input.per_eps, impacts_cfg=smk.params.impacts)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
