"""The impact statistics of the recordings (``experiment.impacts``) against what is known: the
plate phase that the pickup gives against the plate position it gives, exact sequences
(a periodic orbit, a known correlation), and a tiny synthetic ramp whose detections are
compared with the generator's true collisions."""

import math

import numpy as np
import pandas as pd
import pytest

from bouncing_bead.experiment import generate as gen
from bouncing_bead.experiment import impacts as ex
from bouncing_bead.experiment import run_analysis, run_ramp
from bouncing_bead.experiment.energy import plate_phase, plate_position
from tests.experiment.common import DETECT, EPS, NU, RAMP_CONFIG, G


@pytest.mark.parametrize("polarity", [1.0, -1.0])
@pytest.mark.parametrize("a1,b1", [(0.3, 0.0), (0.1, -0.25), (-0.2, 0.05)])
def test_the_plate_phase_is_that_of_the_plate_position(polarity, a1, b1):
    """z = A cos(theta) (the simulator's convention) and dz/dt = -A omega sin(theta)."""
    t = np.linspace(0.0, 0.05, 301)
    theta = plate_phase(t, NU, a1, b1, polarity)
    amp = 1e-4
    np.testing.assert_allclose(plate_position(t, NU, amp, a1, b1, polarity),
                               amp * np.cos(theta), atol=1e-15)
    dz = np.gradient(plate_position(t, NU, amp, a1, b1, polarity), t)
    w = 2 * math.pi * NU
    np.testing.assert_allclose(dz[1:-1], -amp * w * np.sin(theta)[1:-1], atol=2e-3 * amp * w)
    assert ((theta >= 0) & (theta < 2 * math.pi)).all()


def test_the_statistics_of_a_periodic_orbit_and_of_a_known_correlation():
    period = 1 / NU
    times = np.arange(40) * period
    s = ex.statistics(times, np.full(40, 5.0), np.full(39, 0.3))
    assert s["resultant"] == pytest.approx(1.0) and np.isnan(s["dtau_corr1"])
    assert s["mean_velocity"] == pytest.approx(-math.sin(5.0))
    # flight durations alternating long and short: lag-1 correlation -1, lag 2 +1
    dtau = np.tile([0.02, 0.05], 30)
    s = ex.statistics(np.concatenate([[0.0], np.cumsum(dtau)]), np.zeros(61), np.zeros(60))
    assert s["dtau_corr1"] == pytest.approx(-1.0) and s["dtau_corr2"] == pytest.approx(1.0)


def test_the_quality_names_its_causes():
    assert ex.quality({"quality": "ok", "locked_fraction": 0.0}, 100) == "ok"
    q = ex.quality({"quality": "warn: lost fraction 3.02 % > 1 %", "locked_fraction": 0.95,
                    "locked_k": 1}, 10)
    for cause in ("10 flights", "lost fraction 3.02 %", "period-1"):
        assert cause in q


def test_the_estimates_of_a_tiny_ramp_against_its_truth(tmp_path):
    settings = gen.gamma_ramp(2.5, 0.5, 1.0, 0.05)
    recs = [tmp_path / f"{gen.recording_name(*r)}.parquet"
            for r in settings[["step", "direction", "gamma"]].itertuples(index=False)]
    p = {k: tmp_path / f"{k}.parquet" for k in ("coll", "truth", "ev", "set")}
    run_ramp(config=RAMP_CONFIG, recordings=recs, manifest=tmp_path / "manifest.csv",
             truth_collisions=p["coll"], truth_settings=p["truth"])
    run_analysis(manifest=tmp_path / "manifest.csv", params=DETECT, eps=EPS, g=G,
                 events=p["ev"], settings=p["set"])
    table = ex.write_estimates(p["ev"], p["set"], p["coll"], p["truth"], G, EPS,
                               tmp_path / "impacts.csv")
    assert pd.read_csv(tmp_path / "impacts.csv").shape == table.shape
    full = (table["n_detected"] == table["n_true"]) & (table["n_true"] > 5)
    assert full.any()
    # every collision found: the phase statistics are the truth's to the timing jitter
    for f in ("resultant", "mean_velocity", "dtau_corr1"):
        np.testing.assert_allclose(table.loc[full, f], table.loc[full, f"true_{f}"], atol=1e-3)
    assert (table.loc[full, "phase_hist_tv"] < 0.1).all()
    # v = g dtau / 2 assumes a flat plate: off the true take-off speed by up to the plate's
    # share A omega / v of it, not more
    assert (table.loc[full, "bias_mean_speed"].abs() < 0.2).all()
    assert table["quality"].str.startswith("warn").any()  # the short recordings say so
