"""Write one table of results/tables as an HTML page of the report
(bouncing_bead.report.write_table_page)."""

from bouncing_bead.io import log_to
from bouncing_bead.report import write_table_page


def main(smk):
    with log_to(smk.log[0]):
        write_table_page(smk.input.table, smk.output[0], smk.params.title)


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
