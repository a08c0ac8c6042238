"""The synthetic experiment: units, ramp, state carry-over, ground truth against Eq. (6), the
sensor's converter, scoring, and a tiny ramp analysed end to end."""

import math

import numpy as np
import pandas as pd
import pytest

import bouncing_bead as bb
from bouncing_bead import detect as dt
from bouncing_bead import experiment as ex

NU, EPS, G = 60.0, 0.88, 9.81
SENSOR = dict(sampling_rate=60000.0, ring_frequency=6000.0, ring_decay=1.5e-4, gain=500.0,
              pickup_per_gamma=0.3, pickup_harmonic2=0.01, noise_rms=2e-3, adc_bits=16,
              adc_range=10.0)
DETECT = dict(n_harmonics=3, threshold_sigma=6.0, dead_time=1e-3, template_frequency=6000.0,
              template_decay=1.5e-4, template_decays=6.0, min_samples_per_period=100,
              pickup_polarity=1.0, lock_tolerance=0.02, lock_fraction=0.9, match_tolerance=2e-4)


def test_units():
    assert ex.bead_mass(0.01, 7800.0) == pytest.approx(4.084e-3, rel=1e-3)
    # Gamma = A omega^2 / g
    assert ex.amplitude(1.0, NU) * (2 * math.pi * NU) ** 2 / G == pytest.approx(1.0)


def test_ramp_goes_down_then_back_up_with_a_floor():
    r = ex.gamma_ramp(3.0, 0.0, 0.5, 0.05)
    assert list(r["gamma"]) == [3.0, 2.5, 2.0, 1.5, 1.0, 0.5, 0.05, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    assert list(r["direction"]) == ["down"] * 7 + ["up"] * 6
    assert list(r["step"]) == list(range(13))


def test_carry_state_keeps_the_physical_state_or_bounces_off_the_plate():
    s = bb.State(phase=1.0, h=2.0, v=0.5)
    n = ex.carry_state(s, 2.0, 1.0, EPS)  # A halves: same metres, twice the units of A
    assert (n.h, n.v) == (4.0, 1.0)
    s = bb.State(phase=0.0, h=1.2, v=-1.0)  # the new plate (A x 2) overlaps the bead
    n = ex.carry_state(s, 1.0, 2.0, EPS)
    assert n.h == pytest.approx(1.0) and n.v == pytest.approx(EPS * 0.5)  # Eq. (2), plate at rest
    st = ex.carry_state(bb.State(phase=0.5, h=0.0, v=0.0, stuck=True), 1.0, 3.0, EPS)
    assert st.stuck and st.h == pytest.approx(math.cos(0.5))


def test_ground_truth_on_the_k1_orbit_is_eq6_and_eq4_misses_the_plate_term():
    gamma, mass = 0.6, 4e-3
    theta, h, v = bb.orbit_state(1, EPS, gamma)
    coll, truth, final = ex.simulate_setting(gamma, EPS, NU, 1.0, bb.State(theta, h, v), mass)
    unit = ex.energy_unit(mass, NU)
    assert truth["true_mean_E"] / unit == pytest.approx(bb.energy_k(1, EPS, gamma), rel=1e-9)
    np.testing.assert_allclose(np.diff(coll["time_s"]), 1 / NU, rtol=1e-9)
    # impulse m (1 + eps)(v_p - v_in): all alike, positive
    assert coll["impulse_Ns"].min() > 0 and np.ptp(coll["impulse_Ns"]) < 1e-12
    bias = dt.mean_energy(np.diff(coll["time_s"]), mass) / truth["true_mean_E"] - 1
    gk = bb.gamma_k(1, EPS)
    assert bias == pytest.approx(-math.sqrt(gamma**2 - gk**2) / bb.energy_k(1, EPS, gamma))
    assert not final.stuck


def test_sensor_signal_is_quantised_and_pulses_scale_with_the_impulse():
    rng = np.random.default_rng(0)
    quiet = dict(SENSOR, noise_rms=0.0, pickup_per_gamma=0.0)
    t, x = ex.sensor_signal([0.01, 0.03], [1e-3, 2e-3], 1.0, NU, 0.0, quiet, 0.05, rng)
    lsb = 20.0 / 2**16
    np.testing.assert_allclose(x / lsb, np.round(x / lsb), atol=1e-9)
    a1 = np.abs(x[(t > 0.01) & (t < 0.02)]).max()
    a2 = np.abs(x[(t > 0.03) & (t < 0.04)]).max()
    assert a2 / a1 == pytest.approx(2.0, rel=0.02)
    loud = dict(SENSOR, pickup_per_gamma=100.0)
    _, x = ex.sensor_signal([], [], 1.0, NU, 0.0, loud, 0.05, rng)
    assert x.max() <= 10.0 and x.min() >= -10.0  # clipped at the converter's range


def test_match_times_is_one_to_one_within_tolerance():
    i_d, i_t = ex.match_times([0.1, 0.10001, 0.5, 0.9], [0.1, 0.5001, 0.7], 2e-4)
    assert list(i_d) == [0, 2] and list(i_t) == [0, 1]


def test_setting_seed_depends_on_the_setting_only():
    assert ex.setting_seed(1, 3, 1.5) == ex.setting_seed(1, 3, 1.5 + 1e-12)
    assert ex.setting_seed(1, 3, 1.5) != ex.setting_seed(1, 4, 1.5)


def test_tiny_ramp_end_to_end(tmp_path):
    cfg = dict(g=G, nu=NU, eps=EPS, seed=5, bead=dict(diameter=0.01, density=7800.0),
               ramp=dict(gamma_max=2.5, gamma_min=0.5, step=1.0, gamma_floor=0.05,
                         duration=0.5, wait=0.1, settle=0.5, h0=0.005, kick_velocity=0.1),
               sensor=SENSOR)
    settings = ex.gamma_ramp(2.5, 0.5, 1.0, 0.05)
    recs = [tmp_path / f"{ex.recording_name(*r)}.parquet"
            for r in settings[["step", "direction", "gamma"]].itertuples(index=False)]
    paths = {k: tmp_path / f"{k}.parquet" for k in ("coll", "truth", "ev", "set", "e2", "en")}
    ex.run_ramp(cfg, recs, tmp_path / "manifest.csv", paths["coll"], paths["truth"])
    dt.run_analysis(tmp_path / "manifest.csv", DETECT, EPS, G, paths["ev"], paths["set"])
    ex.run_scoring(paths["ev"], paths["set"], paths["coll"], paths["truth"], DETECT,
                   SENSOR["gain"], G, paths["e2"], paths["en"], tmp_path / "thr.csv")
    en = pd.read_parquet(paths["en"])
    assert list(en["direction"]) == ["down", "down", "down", "up", "up"]
    assert (en["n_false"] == 0).all()
    assert (en["n_matched"] >= en["n_true"] - en["missed_close"] - en["missed_weak"]).all()
    assert en["timing_error_std_s"].max() < 2e-6
    # with every collision detected, Eq. (5) is that of the true times (to the timing jitter)
    full = en["n_missed"] == 0
    np.testing.assert_allclose(en.loc[full, "bias_eq5"], en.loc[full, "bias_eq5_true_times"],
                               rtol=0, atol=1e-4)  # timing jitter ~0.3 us
    thr = pd.read_csv(tmp_path / "thr.csv")
    assert list(thr["transition"]) == ["lock_k2", "lock_k1", "stick", "leave_k1"]
