"""Settings shared by the experiment's tests: the paper's drive (nu = 60 Hz), the CI sensor and
detection parameters, a tiny ramp, and a pulse train with known onsets."""

import math

import numpy as np

from bouncing_bead.experiment.signal import ring_template

NU, EPS, G = 60.0, 0.88, 9.81
FS = 60000.0
NOISE = 2e-3
SENSOR = dict(sampling_rate=FS, ring_frequency=6000.0, ring_decay=1.5e-4, gain=500.0,
              pickup_per_gamma=0.3, pickup_harmonic2=0.01, noise_rms=NOISE, adc_bits=16,
              adc_range=10.0)
DETECT = dict(n_harmonics=3, threshold_sigma=6.0, dead_time=1e-3, template_frequency=6000.0,
              template_decay=1.5e-4, template_decays=6.0, min_samples_per_period=100,
              time_tolerance=0.2,
              pickup_polarity=1.0, lock_tolerance=0.02, lock_fraction=0.9, match_tolerance=2e-4)
RAMP_CONFIG = dict(  # a tiny ramp: Gamma 2.5, 1.5, 0.5 and back up
    g=G, nu=NU, eps=EPS, seed=5, bead=dict(diameter=0.01, density=7800.0),
    ramp=dict(gamma_max=2.5, gamma_min=0.5, step=1.0, gamma_floor=0.05, duration=0.5, wait=0.1,
              settle=0.5, h0=0.005, kick_velocity=0.1),
    sensor=SENSOR)


def pulse_train(times, amps, duration=1.0, seed=1, pickup=0.5):
    """Pickup + damped-sine pulses (frequency/decay of DETECT) + white noise, no quantisation."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS)) / FS
    x = pickup * np.cos(2 * math.pi * NU * t + 0.4) + 0.01 * np.cos(4 * math.pi * NU * t)
    for t0, a in zip(times, amps, strict=True):
        x += a * ring_template(t - t0, 6000.0, 1.5e-4)
    return t, x + rng.normal(0, NOISE, len(t))


def straddling_onsets(chunk_rows, duration, offsets=(-40.3, -3.7, 0.0, 0.45, 2.2, 31.6)):
    """Pulse onsets (s) placed about every other chunk boundary k * chunk_rows (samples), at
    the ``offsets`` (samples) from it in turn: pulses whose ringing, filter output maximum or
    onset lie across a boundary. At least 2 chunks apart, so more than the dead time."""
    edges = np.arange(2, int(duration * FS) // chunk_rows - 1, 2) * chunk_rows
    return np.array([(e + offsets[i % len(offsets)]) / FS for i, e in enumerate(edges)])
