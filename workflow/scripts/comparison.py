"""Write the paper-vs-reproduction page of the report (bouncing_bead.report)."""

from bouncing_bead.io import log_to
from bouncing_bead.report import write_comparison


def main(smk):
    with log_to(smk.log[0]):
        write_comparison(constants=smk.input.constants, sensitivity=smk.input.sensitivity,
                         per_eps=smk.input.per_eps, provenance=smk.input.provenance,
                         output=smk.output[0], claims=smk.input.claims,
                         energy=smk.input.energy,
                         limit_constants=smk.input.get("constants_limit"))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
