"""Write the paper-vs-reproduction page of the report (bouncing_bead.tables.comparison_html)."""

import json
from pathlib import Path

from bouncing_bead.io import PROVENANCE_FIELDS, log_to, write_text
from bouncing_bead.tables import comparison_html


def main(smk):
    with log_to(smk.log[0]):
        doc = json.loads(Path(smk.input.provenance).read_text())
        html = comparison_html(smk.input.constants, smk.input.sensitivity, smk.input.per_eps,
                               {k: doc[k] for k in PROVENANCE_FIELDS})
        write_text(html, smk.output[0])


if __name__ == "__main__":
    main(snakemake)  # noqa: F821 - injected by Snakemake
