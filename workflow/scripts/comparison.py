"""Write the paper-vs-reproduction page of the report (bouncing_bead.tables.comparison_html)."""

from bouncing_bead.io import log_to, read_metadata, write_text
from bouncing_bead.tables import comparison_html


def main(smk):
    with log_to(smk.log[0]):
        html = comparison_html(smk.input.constants, smk.input.sensitivity, smk.input.per_eps,
                               read_metadata(smk.input.runs))
        write_text(html, smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
