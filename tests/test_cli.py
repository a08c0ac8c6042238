"""The command line (``python -m bouncing_bead``, installed as ``bouncing-bead``), run as a user
runs it, in a subprocess, and checked against truths known without it: the analytic <H> of the
period-1 orbit, the Python API, a recording made from known collision times."""

import json
import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import yaml

import bouncing_bead as bb
from bouncing_bead import cli
from bouncing_bead.experiment.sensor import sensor_signal
from tests.experiment.common import NU, SENSOR
from tests.support import ROOT


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "bouncing_bead", *map(str, args)],
                          capture_output=True, text=True, timeout=300, cwd=cwd)


def parse_lines(stdout):
    """The aligned ``key value`` lines as a dict of strings (section titles ``# ...`` and the
    units in parentheses left out)."""
    return {k: v.split("  (")[0].strip() for k, v in
            (line.split(None, 1) for line in stdout.splitlines() if not line.startswith("#"))}


def orbit_args(k=1, eps=0.88):
    gamma = 0.5 * (bb.gamma_k(k, eps) + bb.stability_bound(k, eps))
    theta, h, v = bb.orbit_state(k, eps, gamma)
    return gamma, eps, dict(h0=h, v0=v, phase0=theta)


# ------------------------------------------------------------------------------------------
# simulate
# ------------------------------------------------------------------------------------------
def test_simulate_on_the_period_1_orbit_prints_its_exact_mean_height(tmp_path):
    """Started on the stable period-1 orbit, the bead stays on it: <H> = E_1 / Gamma."""
    gamma, eps, start = orbit_args()
    res = run_cli("simulate", "--gamma", repr(gamma), "--eps", eps, "--periods", 2000,
                  "--transient", 0, "--h0", repr(start["h0"]), "--v0", repr(start["v0"]),
                  "--phase0", repr(start["phase0"]), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    out = parse_lines(res.stdout)
    assert list(out) == list(cli.SIMULATE_INPUTS) + list(cli.SIMULATE_SHOWN)
    assert out["attractor"] == "periodic" and out["period"] == "1" and out["status"] == "ok"
    # printed to 6 significant digits
    assert float(out["mean_H"]) == pytest.approx(bb.mean_height_k(1, eps, gamma), rel=1e-5)
    assert out["periods_averaged"] == "2000" and "(plate periods)" in res.stdout
    # the inputs are echoed, the defaults of the workflow's schema among them
    assert float(out["gamma"]) == pytest.approx(gamma, rel=1e-5)
    assert out["release_noise"] == "0.001" and out["extrapolate_cycles"] == "True"
    assert abs(int(out["n_collisions"]) - 2000) <= 1 and out["n_sticks"] == "0"
    assert out["cycle_events"] == "nan"


def test_simulate_json_equals_the_python_api(tmp_path):
    kw = dict(n_periods=3000, n_transient=200, nu_c=0.5, seed=7, release_noise=1e-3)
    res = run_cli("simulate", "--gamma", 1.7, "--eps", 0.8, "--periods", 3000, "--transient",
                  200, "--nu-c", 0.5, "--seed", 7, "--release-noise", 1e-3, "--json",
                  cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)  # strict JSON: NaN is written as null
    want = bb.simulate(1.7, 0.8, **kw)
    assert set(want.observables) <= set(got)
    for key, value in want.observables.items():
        if isinstance(value, float) and math.isnan(value):
            assert got[key] is None, key
        else:
            assert got[key] == value, key  # same bits: the run is deterministic
    assert (got["gamma"], got["eps"], got["seed"], got["n_periods"]) == (1.7, 0.8, 7, 3000)
    assert got["initial_h"] == want.initial_state.h


@pytest.mark.parametrize("args, names", [
    (["--gamma", "-1", "--eps", "0.5"], "--gamma"),
    (["--gamma", "2", "--eps", "1.0"], "--eps"),
    (["--gamma", "2", "--eps", "0.5", "--periods", "0"], "--periods"),
    (["--gamma", "2", "--eps", "0.5", "--release-noise", "2"], "--release-noise"),
    (["--gamma", "2", "--eps", "0.5", "--target-rel-se", "0.01"], "--target-rel-se"),
    (["--gamma", "2", "--eps", "0.5", "--h0", "-5", "--phase0", "0"], "--h0"),
    (["--eps", "0.5"], "--gamma"),
    (["--gamma", "2", "--eps", "0.5", "--frobnicate", "1"], "--frobnicate"),
])
def test_simulate_bad_option_exits_2_naming_it(args, names, tmp_path):
    res = run_cli("simulate", *args, cwd=tmp_path)
    assert res.returncode == 2
    assert names in res.stderr and "error:" in res.stderr
    assert "Traceback" not in res.stderr and res.stdout == ""


# ------------------------------------------------------------------------------------------
# analyse
# ------------------------------------------------------------------------------------------
def write_period_1_recording(path, n=40, gamma=1.2):
    """A recording of the sensor at nu = 60 Hz with collisions exactly 1/nu apart."""
    times = 0.05 + np.arange(n) / NU
    impulses = np.full(n, 2e-3)  # N s: 1 V pulses, 500 x the noise rms
    duration = times[-1] + 0.05
    t, x = sensor_signal(times, impulses, gamma, NU, 0.3, SENSOR, duration,
                         np.random.default_rng(4))
    rec = pd.DataFrame({"time_s": t, "signal": x})
    if path.suffix == ".csv":
        rec.to_csv(path, index=False)
    else:
        rec.to_parquet(path, index=False)
    return times


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_analyse_detects_the_known_collisions(tmp_path, suffix):
    path = tmp_path / f"rec{suffix}"
    times = write_period_1_recording(path)
    events = tmp_path / "events.csv"
    res = run_cli("analyse", path, "--nu", NU, "--gamma", 1.2, "--diameter", 0.01,
                  "--density", 7800, "--events", events, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    out = parse_lines(res.stdout)
    assert list(out) == list(cli.ANALYSE_SHOWN)
    assert int(out["n_detected"]) == len(times)
    assert float(out["sampling_rate"]) == pytest.approx(SENSOR["sampling_rate"])
    assert out["locked_k"] == "1"
    # every flight lasts 1/nu: Eq. (4) gives E = m g^2 / (8 nu^2) = (pi^2 / 2) m g^2 / omega^2
    assert float(out["mean_E_eq5_u"]) == pytest.approx(math.pi**2 / 2, rel=1e-4)
    mass = 7800 * math.pi * 0.01**3 / 6
    assert float(out["mean_E_eq5"]) == pytest.approx(mass * 9.81**2 / (8 * NU**2), rel=1e-4)
    detected = pd.read_csv(events)["time_s"].to_numpy()
    assert len(detected) == len(times)


def test_analyse_json_without_a_mass_gives_the_reduced_energies(tmp_path):
    path = tmp_path / "rec.csv"
    times = write_period_1_recording(path, n=20)
    res = run_cli("analyse", path, "--nu", NU, "--gamma", 1.2, "--json", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    got = json.loads(res.stdout)
    assert got["n_detected"] == len(times) and got["locked_k"] == 1
    assert got["mean_E_eq5_u"] == pytest.approx(math.pi**2 / 2, rel=1e-4)
    assert got["mass"] is None and got["mean_E_eq5"] is None


def test_analyse_missing_file_exits_2_naming_it(tmp_path):
    missing = tmp_path / "no_such_recording.csv"
    res = run_cli("analyse", missing, "--nu", 60, "--gamma", 1.2, "--mass", 0.004,
                  cwd=tmp_path)
    assert res.returncode == 2
    assert res.stderr.startswith("bouncing-bead: error:") and str(missing) in res.stderr
    assert "Traceback" not in res.stderr


@pytest.mark.parametrize("args, names", [
    (["--nu", "0", "--gamma", "1"], "--nu"),
    (["--gamma", "1"], "--nu"),
    (["--nu", "60", "--gamma", "1", "--diameter", "0.01"], "--density"),
    (["--nu", "60", "--gamma", "1", "--mass", "0.01", "--density", "7800"], "--mass"),
    (["--nu", "60", "--gamma", "1", "--detect", "thresold_sigma=5"], "--detect"),
])
def test_analyse_bad_option_exits_2_naming_it(args, names, tmp_path):
    path = tmp_path / "rec.csv"
    write_period_1_recording(path, n=5)
    res = run_cli("analyse", path, *args, cwd=tmp_path)
    assert res.returncode == 2
    assert names in res.stderr and "Traceback" not in res.stderr


def test_analyse_detect_override_reaches_the_detection(tmp_path):
    """A sampling floor above the file's rate makes the reader reject it, naming the rate."""
    path = tmp_path / "rec.csv"
    write_period_1_recording(path, n=5)
    res = run_cli("analyse", path, "--nu", 60, "--gamma", 1.2,
                  "--detect", "min_samples_per_period=2000", cwd=tmp_path)
    assert res.returncode == 2 and "sampling rate" in res.stderr


# ------------------------------------------------------------------------------------------
# The detection defaults: the same as the config schema's
# ------------------------------------------------------------------------------------------
def test_detect_defaults_equal_the_schema_defaults():
    """The CLI cannot read the workflow's schema at run time (it is not installed), so it keeps
    a copy of its defaults; they must not drift apart. A key added to the schema's
    experiment.detect section must be added to cli.DETECT_DEFAULTS too."""
    schema = yaml.safe_load((ROOT / "workflow/schemas/experiment.schema.yaml").read_text())
    props = schema["properties"]["detect"]["properties"]
    defaults = {k: p["default"] for k, p in props.items()}
    assert set(cli.DETECT_DEFAULTS) == set(defaults), (
        f"keys only in the schema: {sorted(set(defaults) - set(cli.DETECT_DEFAULTS))}; "
        f"only in cli.DETECT_DEFAULTS: {sorted(set(cli.DETECT_DEFAULTS) - set(defaults))}")
    for key, value in defaults.items():
        assert cli.DETECT_DEFAULTS[key] == value, key
        assert type(cli.DETECT_DEFAULTS[key]) is type(value), key


def test_help_and_version(tmp_path):
    res = run_cli("--help", cwd=tmp_path)
    assert res.returncode == 0 and "simulate" in res.stdout and "analyse" in res.stdout
    res = run_cli("--version", cwd=tmp_path)
    assert res.returncode == 0 and res.stdout.strip() == f"bouncing-bead {bb.__version__}"


def test_check_config_names_the_line_of_a_yaml_syntax_error(tmp_path):
    from tests.support import ROOT

    bad = tmp_path / "bad.yaml"
    bad.write_text("seed: 7\nsimulation:\n  n_transient: [1, 2\n  cutoff: 1\n")
    res = run_cli("check-config", bad, "--schemas", ROOT / "workflow/schemas")
    assert res.returncode == 2
    assert f"config file {bad}, line 4, column 9: not valid YAML" in res.stderr
    ok = run_cli("check-config", ROOT / "config/ci.yaml", "--schemas", ROOT / "workflow/schemas")
    assert ok.returncode == 0 and ok.stdout.strip().endswith(": ok")
    cfg = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    del cfg["sweeps"]["free"]["n_periods"]  # required, no default
    missing = tmp_path / "missing.yaml"
    missing.write_text(yaml.safe_dump(cfg))
    res = run_cli("check-config", missing, "--schemas", ROOT / "workflow/schemas")
    assert res.returncode == 2 and "n_periods" in res.stderr


def test_impacts_writes_the_rows_of_the_api_with_the_runs_inputs(tmp_path, capsys):
    out = tmp_path / "impacts.parquet"
    args = ["impacts", "--gamma", "1.8", "--eps", "0.8", "--nu-c", "5", "--periods", "300",
            "--seed", "4", "--out", str(out)]
    assert cli.main(args) == 0
    got = pd.read_parquet(out)
    want = bb.impacts(1.8, 0.8, nu_c=5.0, n_periods=300, seed=4)
    pd.testing.assert_frame_equal(got, want)
    assert f"{len(want)} impacts" in capsys.readouterr().out
    made_from = json.loads(bb.io.read_metadata(out)["inputs"])
    assert made_from["gamma"] == 1.8 and made_from["nu_c"] == 5.0 and made_from["seed"] == 4


@pytest.mark.parametrize("extra,names", [
    (["--out", "{dir}/x.csv"], "--out"),
    (["--out", "{dir}/none/x.parquet"], "--out"),
    (["--out", "{dir}/x.parquet", "--periods", "100000", "--max-rows", "5"], "--max-rows"),
    (["--out", "{dir}/x.parquet", "--cutoff", "-1"], "--cutoff"),
])
def test_impacts_bad_input_exits_2_naming_it_and_writes_nothing(extra, names, tmp_path, capsys):
    args = ["impacts", "--gamma", "2.5", "--eps", "0.6"] + [a.format(dir=tmp_path) for a in extra]
    try:
        status = cli.main(args)
    except SystemExit as err:  # argparse's own check of an option
        status = err.code
    assert status == 2
    assert names in capsys.readouterr().err
    assert not list(tmp_path.rglob("*.parquet"))


def test_impacts_refuses_to_overwrite_without_force(tmp_path, capsys):
    out = tmp_path / "x.parquet"
    out.write_bytes(b"keep")
    args = ["impacts", "--gamma", "2.5", "--eps", "0.6", "--periods", "50", "--out", str(out)]
    assert cli.main(args) == 2
    assert "--force" in capsys.readouterr().err and out.read_bytes() == b"keep"
    assert cli.main(args + ["--force"]) == 0
    assert len(pd.read_parquet(out)) > 0

