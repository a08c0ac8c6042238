"""``python -m bouncing_bead``: the command line (``bouncing_bead.cli``)."""

import sys

from .cli import main

sys.exit(main())
