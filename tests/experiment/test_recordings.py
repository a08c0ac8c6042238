"""The experiment's files: bad recordings raise naming the file and the problem (in plain
numbers), good ones read back in both formats, time stamps rounded off a uniform grid are
accepted with the grid's rate, chunked reading gives the detections of one piece, manifests are
checked, tables carry their metadata."""

import math

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from bouncing_bead.experiment import analyse as an
from bouncing_bead.experiment import detect as dt
from bouncing_bead.experiment import recordings as rc

from .common import DETECT, FS, NU, pulse_train, straddling_onsets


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
        rc.write_table(df, path)
    with pytest.raises(ValueError, match=message) as err:
        rc.read_recording(path, NU)
    assert str(path) in str(err.value)


def test_good_recording_reads_back_in_both_formats(tmp_path):
    for suffix in (".csv", ".parquet"):
        rc.write_table(good_recording(), tmp_path / f"r{suffix}")
        t, x, fs = rc.read_recording(tmp_path / f"r{suffix}", NU)
        assert fs == pytest.approx(FS) and len(t) == len(x) == 6000


def test_written_recording_keeps_the_signal_to_float32(tmp_path):
    t = np.arange(6000) / FS
    x = 0.25 * np.sin(2 * math.pi * NU * t) + 1e-9
    for suffix in (".csv", ".parquet"):
        rc.write_recording(t, x, tmp_path / f"r{suffix}")
        tt, xx, _ = rc.read_recording(tmp_path / f"r{suffix}", NU)
        np.testing.assert_allclose(xx, x.astype(np.float32), rtol=1e-7)
        np.testing.assert_allclose(tt, t, rtol=1e-9)


def test_parquet_tables_carry_their_metadata(tmp_path):
    rc.write_table(good_recording(), tmp_path / "t.parquet", metadata={"git_commit": "abc"})
    meta = pq.read_schema(tmp_path / "t.parquet").metadata
    assert meta[b"git_commit"] == b"abc" and b"pandas" in meta


def test_setting_mass_from_the_mass_or_the_bead():
    assert rc.setting_mass({"mass": 0.004}, "x") == 0.004
    m = rc.setting_mass({"mass": math.nan, "diameter": 0.01, "density": 7800.0}, "x")
    assert m == pytest.approx(7800.0 * math.pi * 0.01**3 / 6)
    with pytest.raises(ValueError, match="row 3: give the bead's mass"):
        rc.setting_mass({"diameter": 0.01}, "row 3")
    with pytest.raises(ValueError, match="row 4: diameter and density must be > 0"):
        rc.setting_mass({"diameter": 0.01, "density": -1.0}, "row 4")


def test_manifest_is_checked_and_numbered(tmp_path):
    entries = [{"file": "a.csv", "nu": 60.0, "gamma": 1.2, "mass": 0.004},
               {"file": "b.csv", "nu": 60.0, "gamma": 0.8, "direction": "up",
                "diameter": 0.01, "density": 7800.0}]
    rc.write_manifest(entries, tmp_path / "m.csv")
    m = pd.read_csv(tmp_path / "m.csv")
    assert list(m["step"]) == [0, 1] and list(m["direction"]) == ["none", "up"]
    with pytest.raises(ValueError, match=r"recordings\[0\] \('a.csv'\): missing key\(s\) \['nu'\]"):
        rc.write_manifest([{"file": "a.csv", "gamma": 1.0, "mass": 1.0}], tmp_path / "m.csv")
    with pytest.raises(ValueError, match="is empty"):
        rc.write_manifest([], tmp_path / "m.csv")


# ------------------------------------------------------------------------------------------
# Rounded time stamps, streaming, errors
# ------------------------------------------------------------------------------------------
def pulse_recording(path, times, round_to=None, duration=0.5, chunk=None):
    """A pulse train (``common.pulse_train``) written to ``path``, its time stamps rounded to
    ``round_to`` s if given; returns the true (unrounded) sample times."""
    t, x = pulse_train(times, np.linspace(0.05, 1.0, len(times)), duration=duration)
    stamps = t if round_to is None else np.round(t / round_to) * round_to
    rc.write_table(pd.DataFrame({"time_s": stamps, "signal": x}), path)
    return t


def detect_file(path, **kw):
    """Open a recording (``kw``: chunk_rows, time_tolerance) and detect its collisions."""
    rec = rc.open_recording(path, NU, **kw)
    return rec, dt.detect_in_chunks(rec, NU, DETECT)[0]["time_s"].to_numpy()


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_microsecond_rounded_time_stamps_give_the_rate_and_the_detections(tmp_path, suffix):
    times = straddling_onsets(1000, 0.5)
    t = pulse_recording(tmp_path / f"exact{suffix}", times)
    pulse_recording(tmp_path / f"rounded{suffix}", times, round_to=1e-6)
    stamps = pd.read_csv(tmp_path / f"rounded{suffix}") if suffix == ".csv" else \
        pd.read_parquet(tmp_path / f"rounded{suffix}")
    # by construction the intervals are 16 and 17 us, 4% off their mean
    assert set(np.round(np.diff(stamps["time_s"]) * 1e6)) == {16.0, 17.0}
    rec, got = detect_file(tmp_path / f"rounded{suffix}")
    assert rec.fs == pytest.approx(FS, rel=1e-9) and rec.n == len(t)
    assert rec.t0 == pytest.approx(0.0, abs=1e-9)
    _, exact = detect_file(tmp_path / f"exact{suffix}")
    assert len(got) == len(exact) == len(times)
    np.testing.assert_allclose(got, times, atol=0.1 / FS)  # the placed onsets
    np.testing.assert_allclose(got, exact, atol=1e-9)  # the rounding changes nothing
    # read whole: the file's stamps, the fitted rate
    tt, _, fs = rc.read_recording(tmp_path / f"rounded{suffix}", NU)
    assert fs == pytest.approx(FS, rel=1e-9)
    np.testing.assert_allclose(tt, np.round(t * 1e6) / 1e6, atol=1e-12)


def test_the_fitted_rate_is_the_analysis_sampling_rate(tmp_path):
    times = straddling_onsets(1000, 0.5)
    pulse_recording(tmp_path / "r.csv", times, round_to=1e-6)
    fs_true = FS
    ev, setting = an.analyse_recording({"file": str(tmp_path / "r.csv"), "nu": NU,
                                        "gamma": 1.0, "mass": 0.004}, 0, DETECT, 0.9)
    assert setting["sampling_rate"] == pytest.approx(fs_true, rel=1e-9)
    assert setting["duration_s"] == pytest.approx(0.5, rel=1e-9)
    np.testing.assert_allclose(ev["time_s"], times, atol=0.1 / FS)


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_time_stamps_off_the_grid_beyond_the_tolerance_are_rejected(tmp_path, suffix):
    df = good_recording()
    df.loc[3000, "time_s"] += 0.4 / FS  # one sample 0.4 interval late: 0.4 off the grid
    path = tmp_path / f"r{suffix}"
    rc.write_table(df, path)
    with pytest.raises(ValueError, match="not uniformly sampled") as err:
        rc.read_recording(path, NU)
    msg = str(err.value)
    assert str(path) in msg and "time_tolerance" in msg and "row 3000 " in msg
    assert "0.4 sampling intervals" in msg and "np.float64" not in msg
    # the key is honoured: 0.5 interval accepts it
    assert rc.read_recording(path, NU, time_tolerance=0.5)[2] == pytest.approx(FS, rel=1e-6)
    # stamps rounded to 10 us at 60 kHz: up to 5 us = 0.3 interval off, beyond 0.2
    rounded = good_recording().assign(time_s=lambda d: np.round(d["time_s"] * 1e5) / 1e5)
    rc.write_table(rounded, path)
    with pytest.raises(ValueError, match="time_tolerance"):
        rc.read_recording(path, NU)
    assert rc.read_recording(path, NU, time_tolerance=0.35)[2] == pytest.approx(FS, rel=1e-6)


def test_garbage_parquet_is_named_as_not_a_parquet_file(tmp_path):
    path = tmp_path / "garbage.parquet"
    path.write_bytes(np.random.default_rng(0).bytes(5000))
    with pytest.raises(ValueError, match="not a readable Parquet file") as err:
        rc.read_recording(path, NU)
    assert str(path) in str(err.value)
    with pytest.raises(ValueError, match="not a readable Parquet file"):
        an.analyse_recording({"file": str(path), "nu": NU, "gamma": 1.0, "mass": 0.004}, 0,
                             DETECT, 0.9)


@pytest.mark.slow
@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
@pytest.mark.parametrize("chunk_rows", [1000, 333, 50])
def test_chunked_reading_gives_the_detections_of_one_chunk(tmp_path, suffix, chunk_rows):
    # pulses about the boundaries of chunks of 1000 rows (and not those of 333 or 50)
    times = straddling_onsets(1000, 0.5)
    path = tmp_path / f"r{suffix}"
    pulse_recording(path, times)
    rec1, one = detect_file(path)  # 30000 rows: one chunk
    assert rec1.chunk_rows > rec1.n
    rec, many = detect_file(path, chunk_rows=chunk_rows)
    assert sum(1 for _ in rec.chunks()) == -(-rec.n // chunk_rows)
    assert len(many) == len(one) == len(times)  # none lost, none doubled
    np.testing.assert_allclose(many, times, atol=0.1 / FS)
    np.testing.assert_allclose(many, one, atol=1e-9)


def test_chunks_are_the_rows_in_order(tmp_path):
    df = good_recording()
    for suffix in (".csv", ".parquet"):
        rc.write_table(df, tmp_path / f"r{suffix}")
        rec = rc.open_recording(tmp_path / f"r{suffix}", NU, chunk_rows=700)
        parts = list(rec.chunks(grid=False))
        assert [s for s, _, _ in parts] == list(range(0, 6000, 700))
        np.testing.assert_allclose(np.concatenate([x for _, _, x in parts]), df["signal"],
                                   rtol=1e-9)  # the CSV keeps 10 digits
        np.testing.assert_allclose(np.concatenate([t for _, t, _ in parts]), df["time_s"],
                                   rtol=1e-9)


def test_a_non_numeric_csv_value_is_named_with_its_row(tmp_path):
    df = good_recording().astype(object)
    df.loc[[1234, 4000], "signal"] = "overflow"
    df.loc[5000, "signal"] = np.nan
    path = tmp_path / "r.csv"
    df.to_csv(path, index=False)
    with pytest.raises(ValueError) as err:
        rc.read_recording(path, NU, chunk_rows=500)
    assert (f"recording {str(path)!r}: column 'signal' has 3 NaN, infinite or non-numeric "
            "value(s), the first at row 1234") in str(err.value)


def test_a_decreasing_time_is_named_with_plain_numbers(tmp_path):
    df = good_recording()
    df.loc[10, "time_s"] = df.loc[8, "time_s"]
    rc.write_table(df, tmp_path / "r.parquet")
    with pytest.raises(ValueError) as err:
        rc.read_recording(tmp_path / "r.parquet", NU, chunk_rows=4)
    assert (f"time_s is not increasing: row 10 ({float(df.loc[8, 'time_s'])!r} s) follows "
            f"row 9 ({float(df.loc[9, 'time_s'])!r} s)") in str(err.value)


@pytest.mark.parametrize("case", ["nonuniform", "decreasing", "low_rate", "off_grid", "nan",
                                  "nyquist", "garbage"])
def test_error_messages_show_plain_numbers(tmp_path, case):
    df = good_recording()
    if case == "nonuniform":
        df.loc[3000:, "time_s"] += 0.5 / FS
    elif case == "decreasing":
        df.loc[10, "time_s"] = df.loc[8, "time_s"]
    elif case == "low_rate":
        df["time_s"] *= 20.0
    elif case == "off_grid":
        df.loc[17, "time_s"] += 0.3 / FS
    elif case == "nan":
        df.loc[5, "signal"] = np.nan
    path = tmp_path / "r.parquet"
    rc.write_table(df, path)
    if case == "garbage":
        path.write_bytes(b"PAR1" + bytes(100))
    params = dict(DETECT, template_frequency=40000.0) if case == "nyquist" else DETECT
    with pytest.raises(ValueError) as err:
        an.analyse_recording({"file": str(path), "nu": NU, "gamma": 1.0, "mass": 0.004}, 0,
                             params, 0.9)
    msg = str(err.value)
    assert str(path) in msg
    assert "np.float64" not in msg and "float64(" not in msg and "np.int64" not in msg


def test_nan_values_are_counted_over_the_whole_file(tmp_path):
    df = good_recording()
    df.loc[[2500, 5999], "signal"] = np.nan
    df.loc[4000, "time_s"] = np.inf
    for suffix in (".csv", ".parquet"):
        path = tmp_path / f"r{suffix}"
        rc.write_table(df, path)
        with pytest.raises(ValueError) as err:
            rc.read_recording(path, NU, chunk_rows=1000)
        # the first column with bad values, as read whole
        assert (f"recording {str(path)!r}: column 'time_s' has 1 NaN, infinite or "
                "non-numeric value(s), the first at row 4000") in str(err.value)
        rc.write_table(df.assign(time_s=good_recording()["time_s"]), path)
        with pytest.raises(ValueError, match=r"'signal' has 2 NaN, infinite or non-numeric "
                                             r"value\(s\), the first at row 2500"):
            rc.read_recording(path, NU, chunk_rows=1000)


@pytest.mark.slow
@pytest.mark.parametrize("n_harmonics", [3, "auto"])
@pytest.mark.parametrize("chunk_rows", [1000, 50])
def test_windows_kept_between_passes_give_the_numbers_of_a_reading_at_each_pass(
        tmp_path, monkeypatch, chunk_rows, n_harmonics):
    """A Detector keeps its windows after the first pass (signal.WINDOW_CACHE_BYTES): the
    whole analysis of a recording (calibration, detection with the harmonics chosen or given,
    screening, injections) gives the events and the setting's row of a detector that reads the
    recording at every pass (a budget of 0), bit for bit, with chunks of 50 rows too (windows
    that start at the same sample); what it keeps is read-only and within its budget, and a
    budget too small for a whole pass keeps nothing."""
    from bouncing_bead import defaults
    from bouncing_bead.experiment import signal

    path = tmp_path / "r.parquet"
    pulse_recording(path, straddling_onsets(1000, 0.5))
    row = {"file": str(path), "nu": NU, "gamma": 1.0, "mass": 0.004}
    params = {**defaults.detect(), "n_harmonics": n_harmonics, "inject_pulses": 40}
    kept = []
    real_init = signal.Detector.__init__

    def init(self, *args, **kwargs):
        real_init(self, *args, **kwargs)
        kept.append(self)

    monkeypatch.setattr(signal.Detector, "__init__", init)

    def analyse(budget):
        monkeypatch.setattr(signal, "WINDOW_CACHE_BYTES", budget)
        kept.clear()
        return an.analyse_recording(row, 0, params, 0.9, chunk_rows=chunk_rows, seed=3)

    ev_read, s_read = analyse(0)
    assert kept and all(d._kept is None and not d._designs for d in kept)
    ev_kept, s_kept = analyse(64 << 20)
    assert all(d._kept for d in kept)
    for d in kept:
        held = d._kept_bytes + sum(a.nbytes for a in d._designs.values())
        assert held <= 64 << 20
        assert d._kept_bytes == sum(t.nbytes + y.nbytes for _, t, y, _, _ in d._kept)
    pd.testing.assert_frame_equal(ev_kept, ev_read, check_exact=True)
    assert s_kept.keys() == s_read.keys()
    for key, value in s_read.items():
        assert value == s_kept[key] or (value != value and s_kept[key] != s_kept[key]), key
    last = kept[-1]
    w0, t, y, lo, hi = last._kept[0]
    with pytest.raises(ValueError, match="read-only"):
        y[lo] = 0.0
    # a budget with room for the windows and half their designs: the designs stop there
    budget = last._kept_bytes + sum(a.nbytes for a in last._designs.values()) // 2
    assert analyse(budget)[0].equals(ev_read)
    for d in kept:
        assert d._kept_bytes + sum(a.nbytes for a in d._designs.values()) <= budget
    analyse(2 * last._kept_bytes // 3)  # a budget below one pass: nothing kept
    assert all(d._kept is None and d._kept_too_big for d in kept)
