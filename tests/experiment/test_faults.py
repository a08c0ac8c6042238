"""Issue 17: the faults a lab meets (glitches and bursts, clipping, mains hum, a random-walk
baseline, other drives and sampling rates), checked against the generator's truth; the shape
test against the chi^2 law of its degrees of freedom; the impact law against exact orbits."""

import math

import numpy as np
import pandas as pd
import pytest
from scipy.stats import chi2 as chi2_law

from bouncing_bead.cli import DETECT_DEFAULTS
from bouncing_bead.experiment import consistency, screen
from bouncing_bead.experiment import generate as gen
from bouncing_bead.experiment.analyse import analyse_recording
from bouncing_bead.experiment.energy import mean_energy
from bouncing_bead.experiment.recordings import write_recording
from bouncing_bead.experiment.score import match_times
from bouncing_bead.experiment.sensor import sensor_signal
from bouncing_bead.experiment.signal import ArraySource, ring_template
from bouncing_bead.sim import State
from bouncing_bead.units import amplitude, bead_mass

EPS, G = 0.88, 9.81
MASS = bead_mass(0.01, 7800.0)
BASE = dict(ring_frequency=9000.0, ring_decay=2e-4, pickup_per_gamma=0.3,
            pickup_harmonic2=0.015, noise_rms=0.004, adc_bits=16, adc_range=10.0)


def setting(nu, gamma, duration, seed):
    """True collisions of one setting (the generator's truth) and the plate phase."""
    state = State(phase=0.0, h=0.005 / amplitude(gamma, nu, G), v=0.0)
    state = gen.run_unrecorded(gamma, EPS, int(2 * nu), state, 0.0, seed)
    coll, _, _ = gen.simulate_setting(gamma, EPS, nu, duration, state, MASS, G, seed=seed + 1)
    return coll, state.phase


def analysed(tmp_path, name, *, nu=60.0, fs=60000.0, gamma=2.0, gain=40.0, duration=3.0,
             seed=1, **faults):
    coll, phase = setting(nu, gamma, duration, seed)
    sensor = {**BASE, "sampling_rate": fs, "gain": gain, **faults}
    t, x = sensor_signal(coll["time_s"], coll["impulse_Ns"], gamma, nu, phase, sensor,
                         duration, np.random.default_rng(100 + seed))
    path = tmp_path / f"{name}.parquet"
    write_recording(t, x, path)
    ev, s = analyse_recording({"file": str(path), "nu": nu, "gamma": gamma, "mass": MASS}, 0,
                              dict(DETECT_DEFAULTS), EPS, G)
    tt = coll["time_s"].to_numpy()
    acc = ev[ev["accepted"]]
    i_d, _ = match_times(acc["time_s"].to_numpy(), tt, 2e-4)
    rej, _ = match_times(ev.loc[~ev["accepted"], "time_s"].to_numpy(), tt, 2e-4)
    e_true = mean_energy(np.diff(tt), MASS, G)  # a perfect detector's <E>
    return {"s": s, "ev": ev, "n_true": len(tt), "matched": len(i_d),
            "false": len(acc) - len(i_d), "rejected_true": len(rej),
            "err": s["mean_E_eq5"] / e_true - 1.0,
            "err_corrected": s["mean_E_eq5_corrected"] / e_true - 1.0, "x": x, "coll": coll}


# ------------------------------------------------------------------------------------------
# The shape test against the chi^2 law, and what no impact can produce
# ------------------------------------------------------------------------------------------
FS, F, TAU = 60000.0, 9000.0, 2e-4
LENGTH = int(math.ceil(6 * TAU * FS))


def test_shape_chi2_of_noise_follows_its_degrees_of_freedom():
    rng = np.random.default_rng(0)
    rows = rng.normal(0.0, 1.0, (4000, LENGTH + 8))
    fit = screen.shape_fit(rows, np.full(4000, 2.3), FS, F, TAU, LENGTH, 1.0)
    dof = LENGTH + 1 - 3  # 3 linear columns fitted (the onset is not, here)
    assert fit["dof"][0] == LENGTH + 1 - screen.N_FITTED
    assert np.mean(fit["chi2"]) == pytest.approx(dof, rel=0.02)
    frac = np.mean(fit["chi2"] > chi2_law.isf(0.01, dof))
    assert 0.006 < frac < 0.014


def test_a_pulse_passes_and_a_glitch_fails_whatever_its_height():
    rng = np.random.default_rng(1)
    i = np.arange(LENGTH + 8)
    # (a glitch of 12 sigma, about the detection threshold's matched-filter output, sits at the
    # limit: the impact law is the test left for it)
    for height in (0.1, 0.3, 3.0):
        pulse = height * ring_template((i - 2.4) / FS, F, TAU) + rng.normal(0, 0.004, len(i))
        glitch = rng.normal(0, 0.004, len(i))
        glitch[3] += height
        fit = screen.shape_fit(np.stack([pulse, glitch]), np.array([2.4, 2.0]), FS, F, TAU,
                              LENGTH, 0.004)
        assert screen.shape_passes(fit, 1e-6, 0.5).tolist() == [True, False]
        # a second ringing mode of 30 % (issue 13's sensor) still passes
        two = pulse + 0.3 * height * np.where(i >= 2.4, np.exp(-(i - 2.4) / FS / 1e-4)
                                              * np.sin(2 * np.pi * 15000 * (i - 2.4) / FS), 0)
        fit = screen.shape_fit(two[None], np.array([2.4]), FS, F, TAU, LENGTH, 0.004)
        assert screen.shape_passes(fit, 1e-6, 0.5)[0]


def test_rails_are_found_from_the_data():
    rng = np.random.default_rng(2)
    x = rng.normal(0, 0.1, 100000)
    src = ArraySource(np.arange(len(x)) / FS, x, FS, chunk_rows=30000)
    assert screen.find_rails(src, 4)[:2] == (None, None)
    xc = np.clip(x, -0.25, 0.3)
    low, high, idx = screen.find_rails(ArraySource(src.t, xc, FS, 30000), 4)
    assert low == -0.25 and high == 0.3
    assert len(idx) == np.sum((x <= -0.25) | (x >= 0.3))


@pytest.mark.parametrize("key, value", [("shape_pvalue", 0.0), ("shape_mismatch", -1.0),
                                        ("law_z", 0.0), ("rail_min_samples", 1),
                                        ("law_min_impacts", 2.5)])
def test_bad_screening_keys_raise_naming_the_key(tmp_path, key, value):
    t, x = np.arange(60000) / FS, np.zeros(60000)
    write_recording(t, x, tmp_path / "r.parquet")
    with pytest.raises(ValueError, match=key):
        analyse_recording({"file": str(tmp_path / "r.parquet"), "nu": 60.0, "gamma": 1.0,
                           "mass": MASS}, 0, {**DETECT_DEFAULTS, key: value}, EPS, G)


# ------------------------------------------------------------------------------------------
# The impact law on exact orbits
# ------------------------------------------------------------------------------------------
def law_of(times, nu, gamma, phase0):
    # the generator's plate: A cos(omega t + phase0) = A (cos phase0 cos - sin phase0 sin)
    return consistency.fit_law(times, nu, amplitude(gamma, nu, G), math.cos(phase0),
                               -math.sin(phase0), EPS, DETECT_DEFAULTS, G)


def test_the_law_fits_the_beads_restitution_and_tells_spurious_from_missed():
    coll, phase = setting(60.0, 2.0, 3.0, 4)
    tt = coll["time_s"].to_numpy()
    law = law_of(tt, 60.0, 2.0, phase)
    assert law.eps == pytest.approx(EPS, abs=1e-3)
    spurious, outliers, _ = consistency.repair(tt, law, DETECT_DEFAULTS)
    assert not spurious.any() and not outliers.any()
    # a detection in mid-flight is spurious; a deleted one is missed, nothing removed
    mid = 0.5 * (tt[40] + tt[41])
    with_glitch = np.sort(np.append(tt, mid))
    spurious, _, _ = consistency.repair(with_glitch, law, DETECT_DEFAULTS)
    assert with_glitch[spurious].tolist() == [mid]
    spurious, _, missed = consistency.repair(np.delete(tt, 60), law, DETECT_DEFAULTS)
    assert not spurious.any() and missed.any()


# ------------------------------------------------------------------------------------------
# Recordings with faults, against the generator's truth
# ------------------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("case, faults", [
    ("glitches", dict(gain=400.0, glitch_count=6, glitch_amplitude=0.3)),
    ("bursts", dict(gain=400.0, burst_count=4, burst_samples=3, glitch_amplitude=0.2)),
    ("missed_weak", dict(gain=30.0)),
    ("both", dict(gain=40.0, glitch_count=5, burst_count=3, glitch_amplitude=0.3,
                  random_walk=0.02)),
])
def test_the_correction_never_moves_the_energy_away_from_the_truth(tmp_path, case, faults):
    r = analysed(tmp_path, case, **faults)
    s = r["s"]
    assert abs(r["err_corrected"]) <= abs(r["err"]) + 1e-9
    assert r["rejected_true"] == 0  # no true collision rejected
    # glitches and bursts stronger than the pulses do not calibrate the ringing
    assert s["ring_frequency"] == pytest.approx(9000.0, rel=0.03)
    assert s["ring_decay"] == pytest.approx(2e-4, rel=0.15)
    assert r["false"] == 0  # every glitch and burst left out of the flights
    if faults.get("glitch_count") or faults.get("burst_count"):
        assert s["n_spurious"] >= 1 and "spurious" in s["quality"]
    if case in ("glitches", "bursts"):  # strong pulses: all found, <E> right
        assert r["matched"] >= 0.99 * r["n_true"] and abs(r["err"]) < 0.005
    else:  # weak pulses: where some are missed, the verdict says so
        if case == "missed_weak":
            assert r["matched"] < r["n_true"]
        if r["matched"] < r["n_true"]:
            assert "lost fraction" in s["quality"]


@pytest.mark.parametrize("level", [0.5, 0.9])
def test_clipped_pulses_are_counted_and_keep_their_timing(tmp_path, level):
    coll, _ = setting(80.0, 3.0, 3.0, 7)
    gain = 350.0
    peak = gain * np.median(coll["impulse_Ns"]) * 0.9  # the first lobe's height
    r = analysed(tmp_path, f"clip{level}", nu=80.0, fs=100000.0, gamma=3.0, gain=gain,
                 seed=7, adc_range=level * peak, pickup_per_gamma=0.02)
    s = r["s"]
    lsb = 2.0 * level * peak / 2**16  # the generator's converter: codes -2^15 .. 2^15 - 1
    code = np.round(r["x"] / lsb)
    on_rail = np.sum((code == -(2**15)) | (code == 2**15 - 1))
    assert s["n_rail_samples"] == on_rail > 0
    assert s["n_clipped_pulses"] >= 0.3 * r["n_true"] and "clipped" in s["quality"]
    assert r["matched"] == r["n_true"] and r["false"] == 0
    assert abs(r["err"]) < 1e-3
    assert s["clip_timing_shift_max_s"] < 0.5 / 100000.0


@pytest.mark.slow
@pytest.mark.parametrize("case, kw", [
    ("hum_40Hz", dict(nu=40.0, fs=40000.0, gain=-400.0, hum_amplitude=0.02,
                      hum_harmonic3=0.3)),
    ("walk", dict(gain=400.0, random_walk=0.02)),
    ("drive_80Hz", dict(nu=80.0, fs=100000.0, gamma=3.0, gain=400.0)),
    ("fs_25kHz", dict(fs=25000.0, gain=400.0, ring_frequency=4000.0, ring_decay=4e-4)),
])
def test_drives_rates_hum_and_baselines(tmp_path, case, kw):
    r = analysed(tmp_path, case, **kw)
    s = r["s"]
    assert r["matched"] >= 0.98 * r["n_true"] and r["false"] == 0
    assert abs(r["err"]) < 0.01 and s["n_spurious"] == 0 and s["n_clipped_pulses"] == 0
    assert s["eps_fit"] == pytest.approx(EPS, abs=0.01)
    if s["quality"] == "ok":
        assert r["matched"] >= 0.99 * r["n_true"]
    assert (s["pulse_polarity"] == -1) == (kw["gain"] < 0)


def test_events_keep_the_rejected_with_their_flag(tmp_path):
    r = analysed(tmp_path, "flags", gain=400.0, glitch_count=4, glitch_amplitude=0.3)
    ev = r["ev"]
    rej = ev[~ev["accepted"]]
    assert len(rej) == r["s"]["n_spurious"] and set(rej["spurious"]) <= {"shape", "impact_law"}
    assert rej["delta_tau_s"].isna().all()
    assert pd.Series(ev.loc[ev["accepted"], "delta_tau_s"]).notna().sum() == \
        r["s"]["n_flights"]
