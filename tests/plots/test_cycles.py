"""The figures of the sticking-cycle study: written, with the expected axes and series."""

import numpy as np
import pandas as pd

from bouncing_bead.analysis import cycles as analysis
from bouncing_bead.plots import cycles
from tests.analysis.test_cycles import POINTS, synthetic_runs


def test_convergence_figure_has_a_series_per_point_and_form():
    conv = analysis.convergence_table(synthetic_runs(n=5))
    fig = cycles.convergence(conv, pd.DataFrame())
    ax = fig.axes[0]
    assert ax.get_xscale() == "log"
    # one key: a colour per point, then a symbol per form of the release
    key = ax.get_legend()
    labels = [t.get_text() for t in key.get_texts()]
    assert len(labels) == len(POINTS) + 3
    assert labels[-3:] == [cycles.FORMS["release_noise"][1], cycles.FORMS["eps_noise"][1],
                           "deterministic release (at the left)"]
    # 2 forms + the deterministic marker per point
    assert len(ax.containers) == 3 * len(POINTS)


def test_deterministic_figure_shows_shift_and_cycle_length_per_eps(tmp_path):
    det = pd.DataFrame({"eps": [0.7, 0.7, 0.9], "gamma": [1.5, 2.0, 2.0],
                        "rel_shift": [0.03, -0.01, 0.005],
                        "median_cycle_periods": [10.0, 300.0, np.nan]})
    fig = cycles.deterministic(pd.DataFrame(), det)
    ax, bx = fig.axes
    assert len(ax.get_lines()) >= 2 and bx.get_yscale() == "log"
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), [3.0, -1.0])  # in %
    path = tmp_path / "d.png"
    fig.savefig(path)
    assert path.read_bytes()[:4] == b"\x89PNG"
