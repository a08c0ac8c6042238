"""The sample recording of examples/data/ (made by make_sample_recording.py from the synthetic
generator): the command docs/experiment.md shows for it is run, and what it prints is checked
against the generator's ground truth shipped beside it (the true impact times and the true
<E>), within the estimators' tolerances, never against a copy of its output."""

import contextlib
import io
import json
import re
import shlex

import numpy as np
import pandas as pd
import pytest

from bouncing_bead import cli
from tests.support import ROOT

DATA = ROOT / "examples/data"
TRUTH = json.loads((DATA / "sample_truth.json").read_text())
DETECT = cli.DETECT_DEFAULTS


def documented_command():
    """The ``bouncing-bead analyse`` command of docs/experiment.md for the sample recording."""
    page = (ROOT / "docs/experiment.md").read_text()
    found = re.findall(r"^uv run (bouncing-bead analyse examples/data/sample_recording\.\S+.*)$",
                       page, flags=re.M)
    assert found, "docs/experiment.md shows no analyse command for the sample recording"
    return shlex.split(found[0].split("#")[0])[1:]


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    events = tmp_path_factory.mktemp("sample") / "events.csv"
    args = documented_command()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = cli.main([*args, "--json", "--events", str(events)])
    assert status in (0, None)
    return json.loads(out.getvalue()), pd.read_csv(events)


def test_the_sample_is_small_and_in_the_documented_format():
    rec = pd.read_parquet(DATA / "sample_recording.parquet")
    assert list(rec.columns) == ["time_s", "signal"]
    assert (DATA / "sample_recording.parquet").stat().st_size <= 1_100_000
    fs = 1.0 / np.median(np.diff(rec["time_s"]))
    assert fs == pytest.approx(TRUTH["sensor"]["sampling_rate"], rel=1e-9)
    assert len(rec) / fs == pytest.approx(TRUTH["duration_s"], rel=1e-3)


def test_the_documented_command_names_the_sample_setting():
    args = documented_command()
    given = dict(zip(args[2::2], args[3::2], strict=True))
    assert float(given["--nu"]) == TRUTH["nu"] and float(given["--gamma"]) == TRUTH["gamma"]


def test_every_true_impact_is_found_and_nothing_else(analysed):
    setting, events = analysed
    true_t = pd.read_csv(DATA / "sample_impacts.csv")["time_s"].to_numpy()
    found = events.loc[events["accepted"].astype(bool), "time_s"].to_numpy()
    assert setting["n_detected"] == len(true_t) == TRUTH["n_impacts"]
    # each detection within the scoring tolerance of its own true impact
    nearest = np.abs(found[:, None] - true_t[None, :]).min(axis=1)
    assert nearest.max() < DETECT["match_tolerance"]
    assert len(np.unique(np.abs(found[:, None] - true_t[None, :]).argmin(axis=1))) == len(true_t)
    assert setting["quality"] == "ok"


def test_the_energies_match_the_ground_truth(analysed):
    setting, _ = analysed
    true_t = np.sort(pd.read_csv(DATA / "sample_impacts.csv")["time_s"].to_numpy())
    omega = 2 * np.pi * TRUTH["nu"]
    dtau = np.diff(true_t)
    # Eq. (5) on the true impact times, in units of m g^2 / omega^2: omega^2 sum dtau^3 / 8 sum dtau
    eq5_true = omega**2 * np.sum(dtau**3) / (8 * np.sum(dtau))
    assert setting["mean_E_eq5_u"] == pytest.approx(eq5_true, rel=1e-4)
    # the estimator with the plate position against the true time average: within 1 %
    assert setting["mean_E_plate_u"] == pytest.approx(TRUTH["true_mean_E_u"], rel=0.01)
    # and in joules, from the bead's diameter and density
    assert setting["mean_E_plate"] == pytest.approx(TRUTH["true_mean_E"], rel=0.01)
    # the ringing calibrated from the recording is the generator's sensor
    assert setting["ring_frequency"] == pytest.approx(TRUTH["sensor"]["ring_frequency"], rel=0.01)
    assert setting["ring_decay"] == pytest.approx(TRUTH["sensor"]["ring_decay"], rel=0.05)
