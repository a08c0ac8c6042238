"""Detection and energies on signals and flight sequences whose answers are known
independently: synthetic pulse trains with known onsets, the period-k orbit (Eq. 6), bad files."""

import math

import numpy as np
import pandas as pd
import pytest

import bouncing_bead as bb
from bouncing_bead import detect as dt
from bouncing_bead.experiment import write_table

FS, NU = 60000.0, 60.0
PARAMS = dict(n_harmonics=3, threshold_sigma=6.0, dead_time=1e-3, template_frequency=6000.0,
              template_decay=1.5e-4, template_decays=6.0, min_samples_per_period=100,
              pickup_polarity=1.0, lock_tolerance=0.02, lock_fraction=0.9)
NOISE = 2e-3


def pulse_train(times, amps, duration=1.0, seed=1, pickup=0.5):
    """Pickup + damped-sine pulses (frequency/decay of PARAMS) + white noise, no quantisation."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS)) / FS
    x = pickup * np.cos(2 * math.pi * NU * t + 0.4) + 0.01 * np.cos(4 * math.pi * NU * t)
    for t0, a in zip(times, amps, strict=True):
        x += a * dt.ring_template(t - t0, 6000.0, 1.5e-4)
    return t, x + rng.normal(0, NOISE, len(t))


def test_detection_recovers_known_onsets_to_a_fraction_of_a_sample():
    rng = np.random.default_rng(0)
    times = np.sort(0.01 + np.cumsum(rng.uniform(0.004, 0.03, 40)))
    times = times[times < 0.98]
    amps = rng.uniform(0.05, 3.0, len(times))  # SNR 25 to 1500
    t, x = pulse_train(times, amps)
    ev, info = dt.detect_collisions(t, x, NU, FS, PARAMS)
    assert len(ev) == len(times)  # none missed, none false (side lobes of big pulses vetoed)
    err = ev["time_s"].to_numpy() - times
    assert np.abs(err).max() < 0.1 / FS  # better than 0.1 sample = 1.7 us
    assert info["sigma"] == pytest.approx(NOISE, rel=0.1)
    np.testing.assert_allclose(ev["amplitude"], amps, rtol=0.05, atol=3 * NOISE)


def test_detection_fails_where_it_should_weak_and_too_close_pulses():
    # a pulse at 3 sigma is below the 6 sigma threshold; two pulses 0.3 ms apart (inside the
    # ringing and the dead time) give one detection, at the first
    times = [0.1, 0.3, 0.5, 0.5003, 0.7]
    amps = [0.5, 3 * NOISE, 0.5, 0.3, 0.5]
    t, x = pulse_train(times, amps)
    ev = dt.detect_collisions(t, x, NU, FS, PARAMS)[0]["time_s"].to_numpy()
    np.testing.assert_allclose(ev, [0.1, 0.5, 0.7], atol=2e-6)


def test_eq5_on_the_period_k_orbit_misses_the_plate_term_of_eq6():
    eps, gamma, mass, g = 0.88, 0.7, 4e-3, 9.81
    omega = 2 * math.pi * NU
    unit = mass * g**2 / omega**2
    amp = gamma * g / omega**2
    for k in (1, 2):
        theta, c, _ = bb.orbit_state(k, eps, gamma)
        times = np.arange(50) * k / NU
        dtau = np.diff(times)
        # Eq. (5) on Delta_tau = k / nu gives the first term of Eq. (6) only
        assert dt.mean_energy(dtau, mass, g) / unit == pytest.approx(math.pi**2 * k**2 / 2)
        # with the plate position z = A cos(theta*) at every bounce, the full E_k of Eq. (6)
        z = np.full(len(times), amp * c)
        _, e = dt.plate_corrected_energies(times, z, mass, g)
        assert dt.time_average(e, dtau) / unit == pytest.approx(bb.energy_k(k, eps, gamma))
        assert dt.locked_mode(dtau, NU)[:2] == (k, 1.0)
    assert dt.mean_energy([], mass, g) == 0.0
    assert dt.locked_mode(np.array([0.0123, 0.0311]), NU)[0] == 0


def test_plate_phase_from_the_pickup():
    t, x = pulse_train([], [], pickup=0.0)
    x += -0.3 * np.cos(2 * math.pi * NU * t + 1.1)  # pickup of acceleration -A w^2 cos(theta)
    r, coef = dt.remove_pickup(x, dt.pickup_design(t, NU, 3))
    z = dt.plate_position(t[:100], NU, 1.0, coef[1], coef[2], polarity=1.0)
    np.testing.assert_allclose(z, np.cos(2 * math.pi * NU * t[:100] + 1.1), atol=1e-3)
    assert r.std() == pytest.approx(NOISE, rel=0.05)


def good_recording():
    t = np.arange(6000) / FS
    return pd.DataFrame({"time_s": t, "signal": np.sin(t)})


@pytest.mark.parametrize("case, message", [
    ("missing_column", "missing column"),
    ("nonuniform", "not uniformly sampled"),
    ("decreasing", "not increasing"),
    ("nan", "NaN"),
    ("low_rate", "too low to resolve the flights"),
    ("empty", "empty"),
    ("absent", "no such file"),
])
@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_bad_recordings_raise_naming_the_file_and_the_problem(tmp_path, case, message, suffix):
    df = good_recording()
    if case == "missing_column":
        df = df.rename(columns={"signal": "volts"})
    elif case == "nonuniform":
        df.loc[3000:, "time_s"] += 0.5 / FS
    elif case == "decreasing":
        df.loc[10, "time_s"] = df.loc[8, "time_s"]
    elif case == "nan":
        df.loc[5, "signal"] = np.nan
    elif case == "low_rate":
        df["time_s"] *= 20.0  # 3 kHz: 50 samples per 60 Hz period
    elif case == "empty":
        df = df.iloc[0:0]
    path = tmp_path / f"rec_{case}{suffix}"
    if case == "empty" and suffix == ".csv":
        path.write_text("")
    elif case != "absent":
        write_table(df, path)
    with pytest.raises(ValueError, match=message) as err:
        dt.read_recording(path, NU)
    assert str(path) in str(err.value)


def test_good_recording_reads_back_in_both_formats(tmp_path):
    for suffix in (".csv", ".parquet"):
        write_table(good_recording(), tmp_path / f"r{suffix}")
        t, x, fs = dt.read_recording(tmp_path / f"r{suffix}", NU)
        assert fs == pytest.approx(FS) and len(t) == len(x) == 6000
