"""Calibration of the ringing from the recording: pulse trains of a known damped sine, strong
and weak, and a recording without pulses."""

import numpy as np
import pytest

from bouncing_bead.experiment import calibrate as cb
from bouncing_bead.experiment import detect as dt
from bouncing_bead.experiment.signal import ArraySource, ring_template

from .common import DETECT, FS, NU


def train(f, tau, amp_lo, amp_hi, noise, seed, duration=1.0):
    rng = np.random.default_rng(seed)
    times = np.sort(0.01 + np.cumsum(rng.uniform(0.006, 0.03, int(40 * duration))))
    times = times[times < duration - 0.02]
    t = np.arange(int(duration * FS)) / FS
    x = 0.3 * np.cos(2 * np.pi * NU * t + 0.4) + rng.normal(0, noise, len(t))
    for t0, a in zip(times, rng.uniform(amp_lo, amp_hi, len(times)), strict=True):
        x += a * ring_template(t - t0, f, tau)
    return t, x


@pytest.mark.parametrize("f, tau", [(9000.0, 2.0e-4), (4000.0, 1.0e-4)])
def test_calibration_recovers_the_ringing_of_strong_pulses(f, tau):
    t, x = train(f, tau, 0.2, 2.0, 2e-3, seed=1)
    cal = cb.calibrate_in_chunks(ArraySource(t, x, FS), NU, DETECT)
    assert cal["ring_frequency"] == pytest.approx(f, rel=2e-3)
    assert cal["ring_decay"] == pytest.approx(tau, rel=0.02)
    assert cal["n_pulses"] >= cb.MIN_PULSES and cal["polarity"] == 1
    # the errors it reports are of the size of its misses
    assert abs(cal["ring_frequency"] - f) < 5 * cal["ring_frequency_se"] + 1.0


def test_calibration_of_weak_pulses_averages_their_noise():
    # pulses at 5 to 8 x the noise rms (a fifth of the strong ones' SNR), of the inverted sign
    t, x = train(9000.0, 2.0e-4, 0.02, 0.032, 4e-3, seed=2, duration=2.0)
    cal = cb.calibrate_in_chunks(ArraySource(t, -x, FS), NU, DETECT)
    assert cal["ring_frequency"] == pytest.approx(9000.0, rel=0.01)
    assert cal["ring_decay"] == pytest.approx(2.0e-4, rel=0.1)
    assert cal["polarity"] == -1


def test_no_pulses_no_calibration_and_the_detector_says_what_to_set():
    t, x = train(9000.0, 2.0e-4, 0.0, 0.0, 2e-3, seed=3, duration=0.5)
    assert cb.calibrate_in_chunks(ArraySource(t, x, FS), NU, DETECT) is None
    params = dict(DETECT, template_frequency=None, template_decay=None)
    with pytest.raises(ValueError, match="template_frequency and template_decay"):
        dt.detect_collisions(t, x, NU, FS, params)
