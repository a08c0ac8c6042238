"""A sensor unlike ours (issue 13): ringing at 9 kHz with a second mode, a 10 mV drift, more
pickup harmonics, 4 mV noise, weaker pulses from slow impacts; the synthetic ramp generated,
analysed (calibrating the template from the recordings) and scored against the generator's
truth."""

import numpy as np
import pandas as pd
import pytest

from bouncing_bead.cli import DETECT_DEFAULTS
from bouncing_bead.experiment import generate as gen
from bouncing_bead.experiment import run_analysis, run_ramp, run_scoring

from .common import EPS, RAMP_CONFIG, G

REAL_SENSOR = dict(sampling_rate=60000.0, ring_frequency=9000.0, ring_decay=2e-4, gain=500.0,
                   pickup_per_gamma=0.3, pickup_harmonic2=0.015, noise_rms=0.004, adc_bits=16,
                   adc_range=10.0, drift_amplitude=0.01, drift_frequency=0.3,
                   pickup_harmonics=[0.005, 0.002], ring2_amplitude=0.3,
                   ring2_frequency=15000.0, ring2_decay=1e-4, contact_time=3.5e-5)


def ramp(tmp_path, gain):
    cfg = dict(RAMP_CONFIG, sensor=dict(REAL_SENSOR, gain=gain),
               ramp=dict(RAMP_CONFIG["ramp"], gamma_max=3.0, gamma_min=1.0, step=1.0,
                         duration=3.0))
    settings = gen.gamma_ramp(3.0, 1.0, 1.0, 0.05)
    recs = [tmp_path / f"{gen.recording_name(*r)}.parquet"
            for r in settings[["step", "direction", "gamma"]].itertuples(index=False)]
    p = {k: tmp_path / f"{k}.parquet" for k in ("coll", "truth", "ev", "set", "e2", "en", "inj")}
    run_ramp(config=cfg, recordings=recs, manifest=tmp_path / "manifest.csv",
             truth_collisions=p["coll"], truth_settings=p["truth"])
    params = dict(DETECT_DEFAULTS)
    run_analysis(manifest=tmp_path / "manifest.csv", params=params, eps=EPS, g=G,
                 events=p["ev"], settings=p["set"], seed=3, injections=p["inj"])
    run_scoring(events=p["ev"], settings=p["set"], truth_collisions=p["coll"],
                truth_settings=p["truth"], params=params, gain=gain, g=G,
                events_out=p["e2"], energy_out=p["en"], thresholds_out=tmp_path / "thr.csv")
    en = pd.read_parquet(p["en"])
    # the error of <E> that the detection makes: Eq. (5) against Eq. (5) on the true times
    en["err"] = en["mean_E_eq5_u"] / en["mean_E_eq5_true_times_u"] - 1.0
    en["err_corrected"] = en["mean_E_eq5_corrected_u"] / en["mean_E_eq5_true_times_u"] - 1.0
    en["detected"] = en["n_matched"] / (en["n_true"] - en["missed_close"])
    return en, pd.read_parquet(p["inj"])


@pytest.fixture(scope="module")
def strong(tmp_path_factory):
    return ramp(tmp_path_factory.mktemp("strong"), gain=500.0)


@pytest.fixture(scope="module")
def weak(tmp_path_factory):
    return ramp(tmp_path_factory.mktemp("weak"), gain=40.0)


@pytest.mark.slow
def test_where_the_snr_allows_everything_is_detected_and_said_to_be(strong):
    en, inj = strong
    # in chaos nearly every collision is a resolvable bounce of a good SNR (at Gamma = 1 the
    # bead chatters to a stop, bounces inside the dead time merge: not a case the SNR allows)
    chaotic = en["true_attractor"] == "chaotic"
    assert chaotic.sum() >= 4
    c = en[chaotic]
    assert (c["detected"] >= 0.98).all() and (c["n_false"] <= 0.01 * c["n_detected"]).all()
    # 'ok' where the truth lost none to a close pair or a weak impact; where it lost some, the
    # flights that hide them are found, counted as lost, and put back
    resolvable = c["missed_close"] + c["missed_weak"] == 0
    assert resolvable.sum() >= 3
    assert (c.loc[resolvable, "quality"] == "ok").all()
    hidden = c.loc[~resolvable]
    assert (hidden["n_flights_hiding"] >= hidden["n_missed"] - hidden["missed_close"]).all()
    assert (hidden["err_corrected"].abs() <= hidden["err"].abs()).all()
    assert (c["detection_efficiency"] >= 0.98).all() and (c["false_rate"] <= 0.01).all()
    assert (c["err"].abs() < 0.01).all()
    # an 'ok' anywhere is right: all found, <E> within 1 %
    ok = en["quality"] == "ok"
    assert (en.loc[ok, "detected"] >= 0.98).all() and (en.loc[ok, "err"].abs() < 0.01).all()
    # the template calibrated from the data: the 9 kHz mode, pulled a little by the second
    assert en["calibration"].eq("recording").all()
    np.testing.assert_allclose(en["ring_frequency"], 9000.0, rtol=0.03)
    np.testing.assert_allclose(en["ring_decay"], 2e-4, rtol=0.15)
    assert set(inj["group"]) == {"median", "observed", "scan"}


@pytest.mark.slow
def test_weak_pulses_are_flagged_where_the_energy_is_off(weak):
    en, _ = weak
    assert en["quality"].str.startswith("warn").any()
    # wherever <E> is off by more than 1 %, or fewer than 90 % of the collisions are found,
    # the verdict says so
    bad = (en["err"].abs() > 0.01) | (en["detected"] < 0.90)
    assert bad.any()
    assert en.loc[bad, "quality"].str.startswith("warn").all()
    # and the lost collisions put back bring <E> within 1 % of the true times' in chaos
    chaotic = en["true_attractor"] == "chaotic"
    assert (en.loc[chaotic, "err_corrected"].abs() < 0.01).all()
    assert (en["lost_fraction"] > 0).any()
