"""The synthetic impact sensor: what the PCB-200B under the plate, digitised at 60 kHz by a
16-bit converter, records during one setting (``sensor_signal``).

The signal is the sum of
* the pickup of the plate's own vibration, proportional to the plate acceleration
  z'' = -A omega^2 cos(omega t + phi) (i.e. to Gamma), with a small second harmonic;
* one ringing pulse per collision, a damped sine a_n exp(-u / tau_r) sin(2 pi f_r u) for
  u = t - tau_n >= 0, with a_n = gain x impulse; the collision times tau_n are those whose
  differences give the flight times of Eqs. (4) and (5);
* white noise;
quantised by the converter and clipped at its range.
"""

from __future__ import annotations

import math

import numpy as np


def sensor_signal(collision_times, impulses, gamma, nu, phase0, sensor, duration, rng):
    """The digitised sensor signal (V) of one setting, sampled at sensor['sampling_rate'].

    Parameters
    ----------
    collision_times, impulses : array_like
        True collision times (s, from the start) and impulses (N s, > 0).
    gamma, nu : float
        Setting; the plate is at A cos(2 pi nu t + phase0).
    sensor : mapping
        sampling_rate (Hz), ring_frequency (Hz), ring_decay (s), gain (V per N s),
        pickup_per_gamma (V: amplitude of the vibration pickup per unit Gamma),
        pickup_harmonic2 (relative amplitude of its second harmonic), noise_rms (V),
        adc_bits, adc_range (V: the converter spans [-range, +range)).
    rng : numpy.random.Generator
        Source of the noise (seeded from the setting by the caller).

    Returns
    -------
    (time_s, signal) : numpy arrays.
    """
    fs = float(sensor["sampling_rate"])
    n = int(round(duration * fs))
    t = np.arange(n) / fs
    theta = 2.0 * math.pi * nu * t + phase0
    # pickup proportional to the plate acceleration z'' = -A omega^2 cos(theta)
    x = sensor["pickup_per_gamma"] * gamma * (
        -np.cos(theta) + sensor["pickup_harmonic2"] * np.cos(2.0 * theta + 0.3))
    tau_r, f_r = float(sensor["ring_decay"]), float(sensor["ring_frequency"])
    length = int(math.ceil(12.0 * tau_r * fs))
    times = np.asarray(collision_times, dtype=float)
    amps = sensor["gain"] * np.asarray(impulses, dtype=float)
    first = np.ceil(times * fs).astype(np.int64)
    idx = first[:, None] + np.arange(length)[None, :]
    u = idx / fs - times[:, None]
    pulse = amps[:, None] * np.exp(-u / tau_r) * np.sin(2.0 * math.pi * f_r * u)
    keep = idx < n
    np.add.at(x, idx[keep], pulse[keep])
    x += rng.normal(0.0, sensor["noise_rms"], n)
    lsb = 2.0 * sensor["adc_range"] / 2 ** int(sensor["adc_bits"])
    half = 2 ** (int(sensor["adc_bits"]) - 1)
    code = np.clip(np.round(x / lsb), -half, half - 1)
    return t, code * lsb
