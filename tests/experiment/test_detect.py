"""Detection on signals whose answers are known independently: synthetic pulse trains with
known onsets, weak and too-close pulses, a pure pickup, and pulses placed across the boundaries
of the chunks the detection reads."""

import math

import numpy as np
import pytest

from bouncing_bead.experiment import detect as dt
from bouncing_bead.experiment import signal

from .common import DETECT, FS, NOISE, NU, pulse_train, straddling_onsets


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
    r, coef = signal.remove_pickup(x, signal.pickup_design(t, NU, 3))
    # -0.3 cos(w t + 1.1) = a1 cos(w t) + b1 sin(w t)
    assert coef[1] == pytest.approx(-0.3 * math.cos(1.1), abs=1e-4)
    assert coef[2] == pytest.approx(0.3 * math.sin(1.1), abs=1e-4)
    assert r.std() == pytest.approx(NOISE, rel=0.05)


def test_design_columns_are_the_design_of_the_subset_bit_for_bit():
    # the detector's design after select_harmonics is taken from the one of pass 1
    t = np.arange(20001) / FS + 0.37
    full = signal.pickup_design(t, NU, harmonics=[1, 2, 3, 5, 17])
    for subset in ([1], [1, 2], [1, 3], [2, 17], [1, 2, 3, 5, 17]):
        d = signal.design_columns(full, [1, 2, 3, 5, 17], subset)
        ref = signal.pickup_design(t, NU, harmonics=subset)
        assert d.flags.f_contiguous and d.shape == ref.shape
        assert np.array_equal(d.view(np.uint64), ref.view(np.uint64)), subset


def test_nyquist_is_checked():
    t, x = pulse_train([], [])
    with pytest.raises(ValueError, match="Nyquist"):
        dt.detect_collisions(t, x, NU, FS, dict(DETECT, template_frequency=40000.0))


@pytest.mark.slow
@pytest.mark.parametrize("chunk_rows", [1000, 997, 40])
def test_chunked_detection_loses_and_doubles_no_pulse_at_the_chunk_boundaries(chunk_rows):
    times = straddling_onsets(1000, 0.6)  # onsets, ringing and filter maxima across boundaries
    amps = np.linspace(0.03, 2.0, len(times))
    t, x = pulse_train(times, amps, duration=0.6)
    one, info1 = dt.detect_collisions(t, x, NU, FS, DETECT)
    many, info = dt.detect_collisions(t, x, NU, FS, DETECT, chunk_rows=chunk_rows)
    assert len(many) == len(one) == len(times)
    np.testing.assert_allclose(many["time_s"], times, atol=0.1 / FS)
    np.testing.assert_allclose(many["time_s"], one["time_s"], atol=1e-9)
    np.testing.assert_allclose(many["amplitude"], amps, rtol=0.05, atol=3 * NOISE)
    assert info["sigma"] == pytest.approx(info1["sigma"], rel=1e-9)


def test_a_subsampled_noise_sigma_keeps_the_detections():
    rng = np.random.default_rng(3)
    times = np.sort(0.01 + np.cumsum(rng.uniform(0.004, 0.03, 40)))
    times = times[times < 0.98]
    t, x = pulse_train(times, rng.uniform(0.05, 3.0, len(times)))
    ev, info = dt.detect_collisions(t, x, NU, FS, DETECT, chunk_rows=7001, sigma_sample=3000)
    assert info["sigma"] == pytest.approx(NOISE, rel=0.1)  # from 1 output in 32
    assert len(ev) == len(times)
    np.testing.assert_allclose(ev["time_s"], times, atol=0.1 / FS)


def test_stride_sample_keeps_every_value_then_every_2k_th():
    s = signal.StrideSample(100)
    start = 0
    for m in (7, 30, 1, 64, 13, 400, 5):
        s.add(start, np.arange(start, start + m, dtype=float))
        start += m
        stride = s.stride
        # the multiples of the stride, all of them, at most capacity
        np.testing.assert_array_equal(s.values, np.arange(0, start, stride))
        assert len(s.values) <= 100
    assert s.stride == 8  # 520 values: 0, 8, ..., 512


def test_template_length_ignores_a_rate_a_rounding_error_off():
    # 6 decays of 0.15 ms at 60 kHz: 54 samples, also from the rate 1 / (median interval) of
    # the stamps i / 60000, 60000.0000000066 Hz; 54.9 samples at 61 kHz: 55
    assert signal.template_length(60000.0, 1.5e-4, 6.0) == 54
    rate = 1.0 / np.median(np.diff(np.arange(30000) / FS))
    assert signal.template_length(rate, 1.5e-4, 6.0) == 54
    assert signal.template_length(61000.0, 1.5e-4, 6.0) == 55
    assert signal.template_length(1000.0, 1.5e-4, 6.0) == 4


# ------------------------------------------------------------------------------------------
# Real baselines (issue 13): drift, harmonics found from the data, both polarities
# ------------------------------------------------------------------------------------------
def _random_train(seed, duration=1.0, lo=0.05, hi=3.0):
    rng = np.random.default_rng(seed)
    times = np.sort(0.01 + np.cumsum(rng.uniform(0.004, 0.03, int(40 * duration))))
    times = times[times < duration - 0.02]
    return times, rng.uniform(lo, hi, len(times))


def test_a_slow_drift_raises_neither_the_noise_nor_the_threshold():
    # 10 mV at 0.3 Hz (a charge amplifier's drift) on 2 mV noise: the matched filter's sigma
    # stays that of the white noise (its output for white noise of rms sigma has rms sigma)
    times, amps = _random_train(5, lo=0.02, hi=0.5)
    t, x = pulse_train(times, amps, seed=5)
    drift = 0.010 * np.sin(2 * math.pi * 0.3 * t + 0.7)
    ev0, info0 = dt.detect_collisions(t, x, NU, FS, DETECT)
    ev, info = dt.detect_collisions(t, x + drift, NU, FS, DETECT)
    assert info["sigma"] == pytest.approx(NOISE, rel=0.08)
    assert info["sigma"] == pytest.approx(info0["sigma"], rel=0.02)
    assert len(ev) == len(ev0) == len(times)
    np.testing.assert_allclose(ev["time_s"], times, atol=0.5 / FS)  # weak ones: noise jitter
    np.testing.assert_allclose(ev["time_s"], ev0["time_s"], atol=0.05 / FS)


def test_harmonics_are_found_from_the_data_and_periodic_pulses_are_not_one():
    # a pickup with a 5th harmonic of 2 % (and the 2nd of the helper), with strong pulses
    # exactly one period apart for most of the recording: the pulses are periodic like the
    # pickup, but the harmonics are chosen on the samples away from them
    times = 0.05 + np.arange(40) / NU
    t, x = pulse_train(times, np.full(len(times), 1.0), duration=0.8, seed=2)
    x += 0.01 * np.cos(10 * math.pi * NU * t + 0.2)
    ev, info = dt.detect_collisions(t, x, NU, FS, dict(DETECT, n_harmonics="auto"))
    assert {1, 2, 5} <= set(info["harmonics"]) and len(info["harmonics"]) <= 6
    np.testing.assert_allclose(ev["time_s"], times, atol=0.1 / FS)  # no ghost of the pulses
    with pytest.raises(ValueError, match="n_harmonics"):
        dt.detect_collisions(t, x, NU, FS, dict(DETECT, n_harmonics="many"))


@pytest.mark.parametrize("sign", [1, -1])
def test_both_pulse_polarities_give_the_same_onsets(sign):
    times, amps = _random_train(7)
    t, x = pulse_train(times, amps, seed=7)
    ev, info = dt.detect_collisions(t, sign * x, NU, FS, dict(DETECT, pulse_polarity="auto"))
    assert info["polarity"] == sign
    np.testing.assert_allclose(ev["time_s"], times, atol=0.1 / FS)
    np.testing.assert_allclose(ev["amplitude"], amps, rtol=0.05, atol=3 * NOISE)


def test_the_wrong_sign_count_estimates_the_false_detections():
    # at 3 sigma the noise crosses the threshold often: the detections that match no pulse
    # and the noise maxima of the other sign are two Poisson counts of the same mean
    times, amps = _random_train(11, duration=3.0, lo=0.1, hi=1.0)
    t, x = pulse_train(times, amps, duration=3.0, seed=11)
    ev, info = dt.detect_collisions(t, x, NU, FS, dict(DETECT, threshold_sigma=3.0))
    d = ev["time_s"].to_numpy()
    false = int(np.sum(np.min(np.abs(d[:, None] - times[None, :]), axis=1) > 2e-4))
    wrong = info["n_wrong_sign"]
    assert false > 20  # many, so that the comparison says something
    assert abs(false - wrong) < 4 * math.sqrt(false + wrong)
    assert info["false_rate"] == pytest.approx(wrong / len(ev))
    _, strict = dt.detect_collisions(t, x, NU, FS, DETECT)  # at 6 sigma: none
    assert strict["n_wrong_sign"] == 0
