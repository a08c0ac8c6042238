"""The experiment's files: bad recordings raise naming the file and the problem, good ones read
back in both formats, manifests are checked, tables carry their metadata."""

import math

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from bouncing_bead.experiment import recordings as rc

from .common import FS, NU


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
