"""Scoring against the generator's ground truth: matching, and a tiny ramp generated, analysed
(never reading the truth) and scored end to end; the tables are written once, with their
metadata."""

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from bouncing_bead.experiment import generate as gen
from bouncing_bead.experiment import run_analysis, run_ramp, run_scoring
from bouncing_bead.experiment import score as sc

from .common import DETECT, EPS, RAMP_CONFIG, SENSOR, G


def test_match_times_is_one_to_one_within_tolerance():
    i_d, i_t = sc.match_times([0.1, 0.10001, 0.5, 0.9], [0.1, 0.5001, 0.7], 2e-4)
    assert list(i_d) == [0, 2] and list(i_t) == [0, 1]
    assert len(sc.match_times([], [0.1], 1.0)[0]) == 0


def test_ramp_thresholds_find_the_first_setting_of_each_transition():
    s = pd.DataFrame({"step": range(6), "direction": ["down"] * 4 + ["up"] * 2,
                      "gamma": [2.0, 1.5, 0.7, 0.2, 0.7, 1.5],
                      "locked_k": [0, 2, 1, 0, 1, 0], "n_flights": [90, 60, 120, 0, 120, 90],
                      "nu": 60.0, "duration_s": 2.0})
    thr = sc.ramp_thresholds(s).set_index("transition")
    assert thr.loc["lock_k2", "observed_gamma"] == 1.5
    assert thr.loc["lock_k2", "previous_gamma"] == 2.0
    assert thr.loc["lock_k1", "observed_gamma"] == 0.7
    assert thr.loc["stick", "observed_gamma"] == 0.2
    assert thr.loc["leave_k1", "observed_gamma"] == 1.5


def test_tiny_ramp_end_to_end(tmp_path):
    settings = gen.gamma_ramp(2.5, 0.5, 1.0, 0.05)
    recs = [tmp_path / f"{gen.recording_name(*r)}.parquet"
            for r in settings[["step", "direction", "gamma"]].itertuples(index=False)]
    p = {k: tmp_path / f"{k}.parquet" for k in ("coll", "truth", "ev", "set", "e2", "en")}
    run_ramp(config=RAMP_CONFIG, recordings=recs, manifest=tmp_path / "manifest.csv",
             truth_collisions=p["coll"], truth_settings=p["truth"])
    run_analysis(manifest=tmp_path / "manifest.csv", params=DETECT, eps=EPS, g=G,
                 events=p["ev"], settings=p["set"])
    run_scoring(events=p["ev"], settings=p["set"], truth_collisions=p["coll"],
                truth_settings=p["truth"], params=DETECT, gain=SENSOR["gain"], g=G,
                events_out=p["e2"], energy_out=p["en"], thresholds_out=tmp_path / "thr.csv",
                provenance={"git_commit": "abc"})
    en = pd.read_parquet(p["en"])
    assert list(en["direction"]) == ["down", "down", "down", "up", "up"]
    assert (en["n_false"] == 0).all()
    assert (en["n_matched"] >= en["n_true"] - en["missed_close"] - en["missed_weak"]).all()
    assert en["timing_error_std_s"].max() < 2e-6
    # with every collision detected, Eq. (5) is that of the true times (to the timing jitter)
    full = en["n_missed"] == 0
    assert full.any()
    np.testing.assert_allclose(en.loc[full, "bias_eq5"], en.loc[full, "bias_eq5_true_times"],
                               rtol=0, atol=1e-4)  # timing jitter ~0.3 us
    thr = pd.read_csv(tmp_path / "thr.csv")
    assert list(thr["transition"]) == ["lock_k2", "lock_k1", "stick", "leave_k1"]
    for name in ("e2", "en"):
        assert pq.read_schema(p[name]).metadata[b"git_commit"] == b"abc"


def test_without_truth_the_scores_are_left_out(tmp_path):
    settings = gen.gamma_ramp(2.5, 1.5, 1.0, 0.05)
    recs = [tmp_path / f"{gen.recording_name(*r)}.csv"
            for r in settings[["step", "direction", "gamma"]].itertuples(index=False)]
    cfg = dict(RAMP_CONFIG, ramp=dict(RAMP_CONFIG["ramp"], gamma_min=1.5, duration=0.2))
    run_ramp(config=cfg, recordings=recs, manifest=tmp_path / "m.csv",
             truth_collisions=tmp_path / "c.parquet", truth_settings=tmp_path / "t.parquet")
    run_analysis(manifest=tmp_path / "m.csv", params=DETECT, eps=EPS, g=G,
                 events=tmp_path / "ev.parquet", settings=tmp_path / "set.parquet")
    run_scoring(events=tmp_path / "ev.parquet", settings=tmp_path / "set.parquet",
                truth_collisions=None, truth_settings=None, params=DETECT,
                gain=SENSOR["gain"], g=G, events_out=tmp_path / "e.parquet",
                energy_out=tmp_path / "en.parquet", thresholds_out=tmp_path / "thr.csv")
    en = pd.read_parquet(tmp_path / "en.parquet")
    assert len(en) == 3 and "true_mean_E" not in en and "n_missed" not in en
    np.testing.assert_array_equal(en["mean_E_eq5"],
                                  pd.read_parquet(tmp_path / "set.parquet")["mean_E_eq5"])
