"""The gallery's own figures (examples/) in the house style: their texts neither overlap nor
leave the figure, and the wrapper figure of 06 names no machine path (the checkout's or the
temporary directory's)."""

import importlib.util

import matplotlib.pyplot as plt

from bouncing_bead.plots import style
from tests.plots.test_layout import drawn_texts, outside, overlaps
from tests.support import ROOT


def load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_wrapper_figure_shows_no_machine_path(tmp_path):
    ex = load("06_workflow_module")
    snakefile = ex.write_wrapper(tmp_path / "bead_module_x")
    command = f"cd {snakefile.parent} && uv run --project {ex.ROOT} snakemake -j2"
    with style():
        fig = ex._draw(plt, None, snakefile, command, snakefile.parent)
    texts = [t.get_text() for _, t in drawn_texts(fig)]
    assert any("module bead:" in t for t in texts)
    for t in texts:
        assert str(ROOT) not in t and str(tmp_path) not in t and "/tmp" not in t, t
    assert overlaps(fig) == [] and outside(fig) == []
    plt.close(fig)
