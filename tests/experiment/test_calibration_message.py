"""When a recording cannot calibrate the sensor's ringing, the message says which test failed,
with its counts, and what to try; the option it names then works. Recordings made here with a
known ringing and known pulse count (the ground truth the message is checked against)."""

import contextlib
import io
import json
import math
import re

import numpy as np
import pandas as pd
import pytest

from bouncing_bead import cli
from bouncing_bead.experiment.signal import ring_template

NU = 60.0


def recording(path, n_pulses, fs, ring_frequency, ring_decay, amplitude=(0.3, 1.0), seed=4):
    """A clean recording: the plate's pickup, white noise (2 mV) and ``n_pulses`` damped-sine
    pulses 20-45 ms apart (farther than they ring), written as a user's CSV."""
    rng = np.random.default_rng(seed)
    times = 0.012 + np.cumsum(rng.uniform(0.020, 0.045, n_pulses))
    t = np.arange(int((times[-1] + 0.03) * fs)) / fs
    x = 0.3 * np.cos(2 * np.pi * NU * t + 0.4) + rng.normal(0, 2e-3, len(t))
    for t0, a in zip(times, rng.uniform(*amplitude, n_pulses), strict=True):
        x += a * ring_template(t - t0, ring_frequency, ring_decay)
    pd.DataFrame({"time_s": t, "signal": x}).to_csv(path, index=False, float_format="%.9g")
    return path


def analyse(*args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = cli.main(["analyse", *map(str, args), "--nu", str(NU), "--gamma", "2",
                           "--json", "--detect", "inject_pulses=0"])
    return status, out.getvalue(), err.getvalue()


def test_pulses_that_ring_longer_than_the_dead_time_are_named_and_the_fix_works(tmp_path):
    # 29 strong pulses at 50 kHz, ringing at 8 kHz with a 0.8 ms decay: each rings beyond the
    # default dead time (1 ms), so none counts as isolated
    path = recording(tmp_path / "ringing.csv", 29, 50_000.0, 8000.0, 8e-4)
    status, _, err = analyse(path)
    assert status == 2
    assert "ringing.csv" in err
    assert "29 strong pulses" in err
    assert "none is isolated at dead_time = 0.001 s" in err
    decay = float(re.search(r"decay time of ([0-9.]+) ms", err).group(1))
    assert decay == pytest.approx(0.8, rel=0.1)  # the ringing it measured is the true one
    fix = re.search(r"--detect (dead_time=([0-9.e-]+))", err)
    assert fix, err
    suggested = float(fix.group(2))
    assert suggested > 8e-4 * math.log(5.0)  # longer than the ringing takes to fall to a fifth
    assert suggested < 0.020  # shorter than the shortest flight of this recording
    # the option it names calibrates the same file to the true ringing
    status, out, err = analyse(path, "--detect", fix.group(1))
    assert status == 0, err
    res = json.loads(out)
    assert res["calibration"] == "recording"
    assert res["ring_frequency"] == pytest.approx(8000.0, rel=1e-3)
    assert res["ring_decay"] == pytest.approx(8e-4, rel=0.02)
    assert res["n_detected"] == 29


def test_a_recording_without_pulses_says_so_and_names_the_template(tmp_path):
    path = recording(tmp_path / "quiet.csv", 29, 50_000.0, 8000.0, 8e-4, amplitude=(0.0, 0.0))
    status, _, err = analyse(path)
    assert status == 2
    assert "fewer than the 3 needed" in err and "dead_time" not in err
    assert "template_frequency" in err and "template_decay" in err
