"""The synthetic sensor: the converter's quantisation and range, pulses proportional to the
impulse, the pickup following the plate acceleration."""

import math

import numpy as np
import pytest

from bouncing_bead.experiment.sensor import sensor_signal

from .common import NU, SENSOR


def test_sensor_signal_is_quantised_and_pulses_scale_with_the_impulse():
    rng = np.random.default_rng(0)
    quiet = dict(SENSOR, noise_rms=0.0, pickup_per_gamma=0.0)
    t, x = sensor_signal([0.01, 0.03], [1e-3, 2e-3], 1.0, NU, 0.0, quiet, 0.05, rng)
    lsb = 20.0 / 2**16
    np.testing.assert_allclose(x / lsb, np.round(x / lsb), atol=1e-9)
    a1 = np.abs(x[(t > 0.01) & (t < 0.02)]).max()
    a2 = np.abs(x[(t > 0.03) & (t < 0.04)]).max()
    assert a2 / a1 == pytest.approx(2.0, rel=0.02)
    # each pulse is gain x impulse x exp(-u / tau_r) sin(2 pi f_r u), u = t - tau_n >= 0
    on = (t >= 0.01) & (t < 0.02)
    u = t[on] - 0.01
    pulse = SENSOR["gain"] * 1e-3 * np.exp(-u / 1.5e-4) * np.sin(2 * math.pi * 6000.0 * u)
    np.testing.assert_allclose(x[on], pulse, rtol=0, atol=0.5 * lsb + 1e-12)
    loud = dict(SENSOR, pickup_per_gamma=100.0)
    _, x = sensor_signal([], [], 1.0, NU, 0.0, loud, 0.05, rng)
    assert x.max() <= 10.0 and x.min() >= -10.0  # clipped at the converter's range


def test_pickup_is_minus_the_plate_position_times_gamma():
    pure = dict(SENSOR, noise_rms=0.0, pickup_harmonic2=0.0)
    t, x = sensor_signal([], [], 2.0, NU, 0.7, pure, 0.05, np.random.default_rng(0))
    expected = -0.3 * 2.0 * np.cos(2 * math.pi * NU * t + 0.7)
    np.testing.assert_allclose(x, expected, atol=20.0 / 2**16)


def test_realism_drift_harmonics_and_second_mode_are_the_documented_terms():
    lsb = 20.0 / 2**16
    pure = dict(SENSOR, noise_rms=0.0, pickup_harmonic2=0.0, drift_amplitude=0.01,
                drift_frequency=0.3, pickup_harmonics=[0.02, 0.01])
    t, x = sensor_signal([], [], 2.0, NU, 0.7, pure, 0.5, np.random.default_rng(0))
    th = 2 * math.pi * NU * t + 0.7
    expected = (0.6 * (-np.cos(th) + 0.02 * np.cos(3 * th + 0.9) + 0.01 * np.cos(4 * th + 1.2))
                + 0.01 * np.sin(2 * math.pi * 0.3 * t + 0.7))
    np.testing.assert_allclose(x, expected, atol=lsb)
    two = dict(SENSOR, noise_rms=0.0, pickup_per_gamma=0.0, ring2_amplitude=0.5,
               ring2_frequency=15000.0, ring2_decay=1e-4)
    t, x = sensor_signal([0.01], [1e-3], 1.0, NU, 0.0, two, 0.02, np.random.default_rng(0))
    u = np.clip(t - 0.01, 0, None)
    pulse = 0.5 * (np.exp(-u / 1.5e-4) * np.sin(2 * math.pi * 6000.0 * u)
                   + 0.5 * np.exp(-u / 1e-4) * np.sin(2 * math.pi * 15000.0 * u))
    np.testing.assert_allclose(x, np.where(t >= 0.01, pulse, 0.0), atol=lsb)


def test_hertz_contact_weakens_slow_impacts_as_the_force_spectrum_says():
    from bouncing_bead.experiment.sensor import contact_factor

    # a half-sine force of duration t_c: |F(f)| / |F(0)| = |cos(pi f t_c) / (1 - (2 f t_c)^2)|
    assert contact_factor(1.0, 9000.0, 0.0) == 1.0
    assert contact_factor(1.0, 9000.0, 1.0 / 18000.0) == pytest.approx(math.pi / 4)
    assert contact_factor(1.0, 1.0, 1e-6) == pytest.approx(1.0, abs=1e-9)
    f = contact_factor(np.array([1.0, 0.3, 0.1, 0.03]), 9000.0, 3.5e-5)
    assert np.all(np.diff(f) < 0) and f[0] < 1.0  # slower impacts, longer contacts, weaker
    tc = 3.5e-5 * 0.1**-0.2  # t_c ~ v^(-1/5)
    assert f[2] == pytest.approx(abs(math.cos(math.pi * 9000 * tc) / (1 - (2 * 9000 * tc) ** 2)))
    f = contact_factor(np.array([1.0, 0.1]), 6000.0, 3.5e-5)  # the SENSOR rings at 6 kHz
    quiet = dict(SENSOR, noise_rms=0.0, pickup_per_gamma=0.0, contact_time=3.5e-5)
    t, x = sensor_signal([0.01, 0.03], [1e-3, 1e-3], 1.0, NU, 0.0, quiet, 0.05,
                         np.random.default_rng(0), speeds=[1.0, 0.1])
    a1 = np.abs(x[(t > 0.01) & (t < 0.02)]).max()
    a2 = np.abs(x[(t > 0.03) & (t < 0.04)]).max()
    assert a2 / a1 == pytest.approx(f[1] / f[0], rel=0.01)
