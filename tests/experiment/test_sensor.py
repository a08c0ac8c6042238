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
