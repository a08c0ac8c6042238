"""Detection on signals whose answers are known independently: synthetic pulse trains with
known onsets, weak and too-close pulses, and a pure pickup."""

import math

import numpy as np
import pytest

from bouncing_bead.experiment import detect as dt

from .common import DETECT, FS, NOISE, NU, pulse_train


def test_detection_recovers_known_onsets_to_a_fraction_of_a_sample():
    rng = np.random.default_rng(0)
    times = np.sort(0.01 + np.cumsum(rng.uniform(0.004, 0.03, 40)))
    times = times[times < 0.98]
    amps = rng.uniform(0.05, 3.0, len(times))  # SNR 25 to 1500
    t, x = pulse_train(times, amps)
    ev, info = dt.detect_collisions(t, x, NU, FS, DETECT)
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
    ev = dt.detect_collisions(t, x, NU, FS, DETECT)[0]["time_s"].to_numpy()
    np.testing.assert_allclose(ev, [0.1, 0.5, 0.7], atol=2e-6)


def test_pickup_removal_leaves_the_noise_and_gives_the_fundamental():
    t, x = pulse_train([], [], pickup=0.0)
    x += -0.3 * np.cos(2 * math.pi * NU * t + 1.1)
    r, coef = dt.remove_pickup(x, dt.pickup_design(t, NU, 3))
    # -0.3 cos(w t + 1.1) = a1 cos(w t) + b1 sin(w t)
    assert coef[1] == pytest.approx(-0.3 * math.cos(1.1), abs=1e-4)
    assert coef[2] == pytest.approx(0.3 * math.sin(1.1), abs=1e-4)
    assert r.std() == pytest.approx(NOISE, rel=0.05)


def test_nyquist_is_checked():
    t, x = pulse_train([], [])
    with pytest.raises(ValueError, match="Nyquist"):
        dt.detect_collisions(t, x, NU, FS, dict(DETECT, template_frequency=40000.0))
