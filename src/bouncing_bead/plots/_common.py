"""What the figure modules share: matplotlib on the Agg backend, the one figure style
(``bouncing_bead.mplstyle`` beside this file, applied by ``style`` and ``styled``), the figure
widths, the words that stand for the code's category names, atomic saving, the constants table
as a dict."""

from __future__ import annotations

import contextlib
import functools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..io import atomic_path  # noqa: E402

STYLE = Path(__file__).with_name("bouncing_bead.mplstyle")
"""The style file: sizes of text and lines, the colour cycle, constrained layout, savefig dpi."""

WIDTHS = {"single": 3.4, "wide": 5.2, "double": 7.0}
"""Figure widths (inches): a journal's single column, one and a half, both columns."""

WORDS = {
    "sticking_cycle": "sticking cycle",
    "no_collision": "no collision",
    "stuck": "stuck",
    "chaotic": "chaotic",
    "periodic": "periodic",
    "periodic k=1": "period 1",
    "periodic k=2": "period 2",
    "periodic k>=3": "period $\\geq 3$",
    "release_noise": "release delay",
    "eps_noise": "noisy $\\varepsilon$",
    "impact_law": "impact law",
    "down": "down-sweep",
    "up": "up-sweep",
}
"""How a figure says the code's names of categories (attractor labels, sweep directions,
rejection reasons): in words, never as the column's value."""


def words(name):
    """``name`` as a figure shows it: ``WORDS[name]``, else the name with '_' as a space."""
    name = str(name)
    return WORDS.get(name, name.replace("_", " "))


@contextlib.contextmanager
def style():
    """The house style as a context: every figure of the package is created and saved inside
    it (``styled``, ``save``); examples/ draw their own figures inside it too."""
    with plt.style.context(STYLE):
        yield


def styled(function):
    """A drawing function run inside ``style()``: the figure it returns was made in the house
    style (text sizes and the layout engine are fixed when a figure and its artists are
    created)."""

    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with style():
            return function(*args, **kwargs)

    return wrapper


def figsize(width="double", height=None, aspect=0.62):
    """(width, height) in inches: ``width`` a key of WIDTHS or inches; ``height`` in inches,
    else ``aspect`` times the width."""
    w = WIDTHS.get(width, width) if isinstance(width, str) else float(width)
    return (w, height if height is not None else aspect * w)


def colors(n, cmap="viridis", stop=0.9):
    """``n`` colours of ``cmap`` from its dark end to ``stop`` (its palest end, too pale on
    white, left out)."""
    return plt.get_cmap(cmap)(np.linspace(0.0, stop, max(n, 1)))


def save(fig, paths, **savefig_kw):
    """Write ``fig`` to every path of ``paths`` (format from the extension), atomically, then
    close it; the dpi and colours of the house style unless ``savefig_kw`` says otherwise."""
    with style():
        for path in paths:
            with atomic_path(path) as tmp:
                fig.savefig(tmp, format=str(path).rsplit(".", 1)[-1], **savefig_kw)
    plt.close(fig)


def constants_of(table):
    """{constant: value} of a constants table (columns constant, value)."""
    return dict(zip(table["constant"], table["value"], strict=True))
