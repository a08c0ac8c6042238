"""The screening figures (bouncing_bead.plots.screening) from small tables of known content."""

import numpy as np
import pandas as pd
import pytest

from bouncing_bead.experiment.recordings import write_recording
from bouncing_bead.plots import screening


def test_efficiency_curve_is_the_recovered_fraction_per_bin_with_the_threshold_marked():
    x = np.repeat([0.5, 2.0, 8.0], 10)  # amplitude / threshold
    rec = np.concatenate([np.zeros(10), np.r_[np.ones(5), np.zeros(5)], np.ones(10)])
    inj = pd.DataFrame({"file": "a.parquet", "amplitude_over_threshold": x,
                        "recovered": rec.astype(bool)})
    energy = pd.DataFrame({"file": ["a.parquet"], "gamma": [1.5], "direction": ["down"]})
    fig = screening.efficiency_figure(inj, energy)
    ax, bar = fig.axes  # one panel (one direction) and the colour bar of Gamma
    assert bar.get_ylabel() == "$\\Gamma$ of the recording"
    curve = [ln for ln in ax.get_lines() if ln.get_label().startswith("$")][0]
    np.testing.assert_allclose(curve.get_ydata(), [0.0, 0.5, 1.0])
    thr = [ln for ln in ax.get_lines() if ln.get_label() == "detection threshold"][0]
    assert thr.get_xdata()[0] == pytest.approx(1.0)


def test_worst_flights_show_the_rejected_first_then_the_repaired(tmp_path):
    t = np.arange(60000) / 60000.0
    write_recording(t, np.zeros_like(t), tmp_path / "r.parquet")
    events = pd.DataFrame({
        "step": 0, "time_s": [0.1, 0.2, 0.3, 0.4],
        "accepted": [True, False, True, False], "spurious": ["", "shape", "", "impact_law"],
        "hides_collision": [False, False, True, False],
        "shape_chi2": [1.0, 50.0, 1.0, 2.0], "shape_limit": [10.0, 10.0, 10.0, 10.0]})
    energy = pd.DataFrame({"step": [0], "file": [str(tmp_path / "r.parquet")], "nu": [60.0]})
    worst = screening.worst_cases(events, 5)
    assert worst["time_s"].tolist() == [0.2, 0.4, 0.3]
    fig = screening.worst_flights_figure(events, energy, n_panels=5)
    assert len(fig.axes) == 3 and "rejected (shape)" in fig.axes[0].get_title()
