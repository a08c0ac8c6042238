"""The synthetic experiment's generator: the ramp, the state carried over between settings,
the ground truth of a setting against the period-k orbit (Eq. 6), and the files of a ramp."""

import math

import numpy as np
import pandas as pd
import pytest

import bouncing_bead as bb
from bouncing_bead.experiment import generate as gen
from bouncing_bead.experiment.energy import mean_energy
from bouncing_bead.experiment.recordings import read_recording
from bouncing_bead.units import amplitude, energy_unit

from .common import EPS, NU, RAMP_CONFIG, SENSOR, G


def test_ramp_goes_down_then_back_up_with_a_floor():
    r = gen.gamma_ramp(3.0, 0.0, 0.5, 0.05)
    assert list(r["gamma"]) == [3.0, 2.5, 2.0, 1.5, 1.0, 0.5, 0.05, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    assert list(r["direction"]) == ["down"] * 7 + ["up"] * 6
    assert list(r["step"]) == list(range(13))
    with pytest.raises(ValueError, match="gamma_floor"):
        gen.gamma_ramp(3.0, 0.0, 0.5, 0.0)


def test_carry_state_keeps_the_physical_state_or_bounces_off_the_plate():
    s = bb.State(phase=1.0, h=2.0, v=0.5)
    n = gen.carry_state(s, 2.0, 1.0, EPS)  # A halves: same metres, twice the units of A
    assert (n.h, n.v) == (4.0, 1.0)
    s = bb.State(phase=0.0, h=1.2, v=-1.0)  # the new plate (A x 2) overlaps the bead
    n = gen.carry_state(s, 1.0, 2.0, EPS)
    assert n.h == pytest.approx(1.0) and n.v == pytest.approx(EPS * 0.5)  # Eq. (2), plate at rest
    st = gen.carry_state(bb.State(phase=0.5, h=0.0, v=0.0, stuck=True), 1.0, 3.0, EPS)
    assert st.stuck and st.h == pytest.approx(math.cos(0.5))


def test_tap_lifts_a_stuck_bead_off_the_plate():
    s = gen.tap(bb.State(phase=0.5, h=0.0, v=0.0, stuck=True), 0.2)
    assert not s.stuck and s.h == math.cos(0.5) and s.v == pytest.approx(-math.sin(0.5) + 0.2)


def test_ground_truth_on_the_k1_orbit_is_eq6_and_eq5_misses_its_plate_term():
    gamma, mass = 0.6, 4e-3
    theta, h, v = bb.orbit_state(1, EPS, gamma)
    coll, truth, final = gen.simulate_setting(gamma, EPS, NU, 1.0, bb.State(theta, h, v), mass)
    unit = energy_unit(mass, NU)
    assert truth["true_mean_E"] / unit == pytest.approx(bb.energy_k(1, EPS, gamma), rel=1e-9)
    assert truth["attractor"] == "periodic" and truth["period"] == 1
    # one collision a period, at n / nu (the 60th, at the end of the run, is on its edge)
    assert truth["n_true_collisions"] == len(coll) in (59, 60)
    np.testing.assert_allclose(coll["time_s"], np.arange(1, len(coll) + 1) / NU, rtol=1e-9)
    # impulse m (v_after - v_before) = m (1 + eps)(v_p - v_in) A omega: all alike, positive
    assert coll["impulse_Ns"].min() > 0 and np.ptp(coll["impulse_Ns"]) < 1e-12
    a_omega = amplitude(gamma, NU) * 2 * math.pi * NU
    np.testing.assert_allclose(coll["v_before"] / a_omega, v - 2 * math.pi / gamma, rtol=1e-9)
    np.testing.assert_allclose(coll["v_after"] / a_omega, v, rtol=1e-9)
    bias = mean_energy(np.diff(coll["time_s"]), mass) / truth["true_mean_E"] - 1
    gk = bb.gamma_k(1, EPS)
    assert bias == pytest.approx(-math.sqrt(gamma**2 - gk**2) / bb.energy_k(1, EPS, gamma))
    assert not final.stuck


def test_setting_seed_depends_on_the_setting_only():
    assert gen.setting_seed(1, 3, 1.5) == gen.setting_seed(1, 3, 1.5 + 1e-12)
    assert gen.setting_seed(1, 3, 1.5) != gen.setting_seed(1, 4, 1.5)


def test_run_ramp_writes_a_recording_per_setting_and_the_truth(tmp_path):
    settings = gen.gamma_ramp(2.5, 0.5, 1.0, 0.05)
    recs = [tmp_path / f"{gen.recording_name(*r)}.parquet"
            for r in settings[["step", "direction", "gamma"]].itertuples(index=False)]
    assert recs[1].name == "001_down_G1.500.parquet"
    out = {k: tmp_path / f"{k}.parquet" for k in ("collisions", "settings")}
    gen.run_ramp(config=RAMP_CONFIG, recordings=recs, manifest=tmp_path / "manifest.csv",
                 truth_collisions=out["collisions"], truth_settings=out["settings"])
    manifest = pd.read_csv(tmp_path / "manifest.csv")
    assert list(manifest["file"]) == [str(p) for p in recs]
    assert list(manifest["gamma"]) == list(settings["gamma"])
    truth = pd.read_parquet(out["settings"])
    coll = pd.read_parquet(out["collisions"])
    assert list(truth["step"]) == list(settings["step"])
    assert (truth.groupby("step")["n_true_collisions"].first()
            == coll.groupby("step").size().reindex(truth["step"], fill_value=0).values).all()
    np.testing.assert_allclose(truth["amplitude_m"], truth["gamma"] * G / (2 * math.pi * NU) ** 2)
    for path in recs:
        t, x, fs = read_recording(path, NU)
        assert fs == pytest.approx(SENSOR["sampling_rate"]) and len(t) == 30000  # 0.5 s
    # the recorded collisions are within the recording, all with positive impulses
    assert coll["time_s"].between(0, 0.5).all() and (coll["impulse_Ns"] > 0).all()


@pytest.mark.parametrize("gamma", [0.15, 0.3, 0.6, 0.95, 1.01, 1.05, 1.5])
def test_truth_labels_k1_only_inside_its_existence_and_stability_bounds(gamma):
    """Issue 17: the truth is labelled from the orbit (convergence to the k = 1 fixed point
    of the exact map), started next to that orbit where it exists: periodic (orbit_k = 1)
    exactly where Gamma_1 < Gamma < the stability bound (0.2 and ~1.02 at eps = 0.88)."""
    from bouncing_bead.sim import State
    from bouncing_bead.sim.orbits import gamma_k, orbit_state, stability_bound

    eps, nu = 0.88, 60.0
    if gamma > gamma_k(1, eps):
        theta, h, v = orbit_state(1, eps, gamma)
        state = State(phase=theta, h=h, v=v * 1.01)  # just off the fixed point
    else:
        state = State(phase=0.0, h=2.0, v=0.0)
    _, truth, _ = gen.simulate_setting(gamma, eps, nu, 8.0, state, 0.004, seed=3)
    inside = gamma_k(1, eps) < gamma < stability_bound(1, eps)
    assert (truth["orbit_k"] == 1) == inside
    if inside:
        assert (truth["attractor"], truth["period"]) == ("periodic", 1)
    elif truth["attractor"] == "periodic" and truth["attractor_window"] != "periodic":
        # another orbit, found in the recording's second half: beyond the stability bound, the
        # period-doubled one (1.05: flights of 0.88 and 1.12 periods)
        assert truth["period"] > 1
    assert math.isfinite(truth["true_mean_E"])


def _late_repeat(coll, n_periods, lag, tol):
    """Whether every collision of the recording's second half repeats the one ``lag`` collisions
    before it: the same plate phase to ``tol`` (rad), the same whole number of periods later
    (a brute-force reading of the recorded collisions, apart from the simulator's classifier)."""
    t = coll["time_s"].to_numpy() * NU * 2.0 * math.pi
    late = t >= math.pi * n_periods
    phase, t = coll["plate_phase"].to_numpy()[late], t[late]
    if len(t) <= 2 * lag:
        return False
    d = phase[lag:] - phase[:-lag]
    d -= 2.0 * math.pi * np.round(d / (2.0 * math.pi))
    span = t[lag:] - t[:-lag]
    q = np.round(span / (2.0 * math.pi))
    return (bool(np.all(np.abs(d) < tol)) and bool(np.all(np.abs(span - 2.0 * math.pi * q) < tol))
            and len(set(q)) == 1)


def test_the_truth_is_the_orbit_of_the_second_half_when_a_transient_hides_it():
    """A bead dropped at Gamma = 1.1 settles on an orbit of two bounces in two periods (flights
    of about 0.8 and 1.2 periods) within the recording: its second half repeats with a lag of
    two collisions, not one, as the recorded collisions show by brute force. The simulator's
    label over the whole recording, whose transient does not repeat, is chaotic; the truth is
    that orbit, of 2 periods. At Gamma = 2 the bead is chaotic and stays labelled so."""
    from bouncing_bead.sim import State

    n_periods = 480
    coll, truth, _ = gen.simulate_setting(1.1, EPS, NU, n_periods / NU,
                                          State(phase=1.0, h=5.0, v=0.0), 0.004, seed=3,
                                          release_noise=1e-3)
    assert _late_repeat(coll, n_periods, 2, 1e-3) and not _late_repeat(coll, n_periods, 1, 1e-3)
    assert truth["attractor_window"] == "chaotic"  # the case: the transient hides the orbit
    assert (truth["attractor"], truth["period"], truth["orbit_k"]) == ("periodic", 2, 0)

    coll, truth, _ = gen.simulate_setting(2.0, EPS, NU, n_periods / NU,
                                          State(phase=0.0, h=2.0, v=0.0), 0.004, seed=3,
                                          release_noise=1e-3)
    assert not any(_late_repeat(coll, n_periods, lag, 1e-3) for lag in range(1, 60))
    assert (truth["attractor"], truth["period"]) == ("chaotic", 0)
