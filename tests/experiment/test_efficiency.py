"""Inject and recover: the injections are placed and seeded as documented, and the measured
efficiency follows the analytic detection probability of a pulse in white noise."""

import math

import numpy as np
import pytest
from scipy.stats import norm

from bouncing_bead.experiment import detect as dt
from bouncing_bead.experiment import efficiency as ef

from .common import DETECT, FS, NOISE, NU, pulse_train

PARAMS = dict(DETECT, match_tolerance=2e-4)


def detector(times, amps, duration, seed=1):
    t, x = pulse_train(times, amps, duration=duration, seed=seed)
    ev, info = dt.detect_collisions(t, x, NU, FS, PARAMS)
    return ev, info


def test_efficiency_follows_the_detection_probability_in_white_noise():
    # a pulse of amplitude A gives a filter maximum of about A g (g the filter's gain for the
    # ringing) plus Gaussian noise of rms sigma: detected with probability
    # Phi((A g - threshold) / sigma); A_thr = threshold / g is 50 %
    ev, info = detector([], [], duration=3.0)
    det = info["detector"]
    res = ef.inject_and_recover(det, info, [], dict(PARAMS, inject_pulses=800),
                                ef.injection_seed(1, "noise.parquet", det.n))
    a_thr = ef.threshold_amplitude(det, info["threshold"])
    x = res["amplitude"] / a_thr
    assert len(x) > 500
    for lo, hi in ((0.8, 0.95), (0.95, 1.05), (1.05, 1.25), (1.5, 16.0)):
        sel = (x >= lo) & (x < hi)
        if sel.sum() < 20:
            continue
        p = norm.cdf((x[sel] - 1.0) * info["threshold"] / info["sigma"]).mean()
        k, n = res["recovered"][sel].sum(), sel.sum()
        assert abs(k - n * p) < 4 * math.sqrt(n * p * (1 - p)) + 2, (lo, hi, k, n, p)
    assert not res["recovered"][x < 0.5].any()
    assert res["recovered"][x > 1.5].all()
    # the sub-sample timing of the detector: unbiased, its jitter falls as 1 / SNR
    for lo, hi in ((3.0, 6.0), (6.0, 16.0)):
        err = res["timing_error_s"][res["recovered"] & (x >= lo) & (x < hi)] * FS
        assert len(err) > 20
        assert abs(err.mean()) < 4 * err.std() / math.sqrt(len(err)) + 0.01
        assert err.std() < 0.6 / lo  # samples: 0.2 at 3 x the threshold (SNR 18)


def test_injections_avoid_the_pulses_and_are_seeded_by_the_file_not_the_run():
    rng = np.random.default_rng(4)
    times = np.sort(0.01 + np.cumsum(rng.uniform(0.004, 0.03, 40)))
    times = times[times < 0.98]
    amps = rng.uniform(0.05, 1.0, len(times))
    ev, info = detector(times, amps, 1.0)
    det = info["detector"]
    p = dict(PARAMS, inject_pulses=120)
    a, b, c = (ef.inject_and_recover(det, info, ev["amplitude"], p,
                                     ef.injection_seed(7, name, 60000))
               for name in ("/x/r.csv", "/y/r.csv", "/x/s.csv"))
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])  # same file name, same seed: same numbers
    assert not np.array_equal(a["onset_s"], c["onset_s"])
    gap = np.min(np.abs(a["onset_s"][:, None] - times[None, :]), axis=1)
    assert gap.min() >= (det.dead + 2 * det.length) / FS
    groups = {g: (a["group"] == g).sum() for g in ("median", "observed", "scan")}
    assert groups["median"] == groups["observed"] == len(a["group"]) // 4
    np.testing.assert_allclose(a["amplitude"][a["group"] == "median"],
                               np.median(ev["amplitude"]))
    assert set(np.round(a["amplitude"][a["group"] == "observed"], 12)) <= \
        set(np.round(ev["amplitude"], 12))
    assert a["recovered"][a["group"] == "median"].all()  # 0.5 V: 250 sigma


def test_no_injections_when_switched_off():
    ev, info = detector([0.2, 0.5], [0.5, 0.5], 1.0)
    res = ef.inject_and_recover(info["detector"], info, ev["amplitude"],
                                dict(PARAMS, inject_pulses=0), ef.injection_seed(0, "a", 1))
    assert all(len(v) == 0 for v in res.values())
    with pytest.raises(ValueError, match="inject_pulses must be a whole number >= 0"):
        ef.inject_and_recover(info["detector"], info, ev["amplitude"],
                              dict(PARAMS, inject_pulses=-5), ef.injection_seed(0, "a", 1))
    assert NOISE > 0
