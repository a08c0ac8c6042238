"""What the figure modules share: matplotlib on the Agg backend, atomic saving, the constants
table as a dict."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..io import atomic_path  # noqa: E402


def save(fig, paths, **savefig_kw):
    """Write ``fig`` to every path of ``paths`` (format from the extension), atomically, then
    close it."""
    for path in paths:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=str(path).rsplit(".", 1)[-1], **savefig_kw)
    plt.close(fig)


def constants_of(table):
    """{constant: value} of a constants table (columns constant, value)."""
    return dict(zip(table["constant"], table["value"], strict=True))
