"""The model-variant study (analysis.model_variants): its rows against the closed forms where
they exist, the structural result that constant eps keeps lock_k1 / stick = 2 for any plate,
the count of thresholds reproduced, and its outputs."""

import math

import numpy as np
import pandas as pd
import pytest

from bouncing_bead.analysis import model_variants as mv
from bouncing_bead.analysis import thresholds as th
from bouncing_bead.paper import Threshold

CFG = {"eps": [0.8, 0.88], "harmonics": {"orders": [2, 3], "amplitudes": [0.04],
                                         "n_phases": 3},
       "anchors": [0.88], "combined": True}


@pytest.fixture(scope="module")
def table():
    return mv.variant_table(CFG, tolerance=0.05, nu=60.0, g=9.81)


def test_candidates_cover_the_grid(table):
    counts = table["family"].value_counts().to_dict()
    # 2 eps; 2 orders x 1 amplitude x 3 phases per eps; 1 anchor; 6 harmonics x 1 anchor
    assert counts == {"sinusoid": 2, "harmonic": 12, "viscoelastic": 1, "both": 6}
    assert set(table["phase"].round(6)) == {0.0, round(2 * math.pi / 3, 6),
                                            round(4 * math.pi / 3, 6)}


def test_sinusoid_rows_are_the_closed_forms(table):
    for _, row in table[table["family"] == "sinusoid"].iterrows():
        for name in th.BOUNDS:
            assert row[name] == pytest.approx(th.bound(name, row["eps"]), abs=1e-8)
        # the closed-form table of analysis.thresholds gives the same count at that eps
        t = th.threshold_table(row["eps"], tolerance=0.05)
        assert row["n_reproduced"] == int(t["reproduced_at_eps_config"].sum())


def test_constant_eps_keeps_the_existence_ratio_at_two(table):
    # Gamma_k(eps) / max z': the ratio of the k = 2 and k = 1 existence bounds is 2 for any
    # plate; a harmonic moves both by the same factor 1 / max z'
    const = table[table["law"] == "constant"]
    np.testing.assert_allclose(const["lock_k1"] / const["stick"], 2.0, rtol=1e-8)
    # the viscoelastic law (eps falls with the speed, k = 2 hits faster) raises it above 2
    visco = table[table["law"] == "viscoelastic"]
    assert (visco["lock_k1"] / visco["stick"] > 2.1).all()


def test_shares_and_counts(table):
    harm = table[table["harmonic"] > 0]
    np.testing.assert_allclose(harm["acceleration_share"], harm["harmonic"] ** 2 * 0.04)
    assert (harm["peak_acceleration_ratio"] <= 1 + harm["acceleration_share"] + 1e-12).all()
    names = list(th.BOUNDS)
    paper = {"lock_k2": 1.5, "lock_k1": 0.7, "stick": 0.2, "leave_k1": 1.07}
    hits = sum((table[n] - paper[n]).abs() <= 0.05 for n in names)
    assert (hits == table["n_reproduced"]).all()
    visco = table[table["family"] == "viscoelastic"].iloc[0]
    assert visco["gamma1_si"] > 0 and visco["eps_at_k2_speed"] < 0.88


def test_made_up_thresholds_at_a_candidate_are_all_reproduced():
    made = {"lock_k2": Threshold(th.bound("lock_k2", 0.8), "down", "made up"),
            "lock_k1": Threshold(th.bound("lock_k1", 0.8), "down", "made up"),
            "stick": Threshold(th.bound("stick", 0.8), "down", "made up"),
            "leave_k1": Threshold(th.bound("leave_k1", 0.8), "up", "made up")}
    t = mv.variant_table({"eps": [0.8], "harmonics": {"orders": [], "amplitudes": []},
                          "anchors": [], "combined": False}, 1e-6, 60.0, 9.81, made)
    assert list(t["n_reproduced"]) == [4]


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="n_phases"):
        mv.candidates({"harmonics": {"n_phases": 0}})
    with pytest.raises(ValueError, match="sum k\\^2 a_k"):
        mv.candidate_row({"family": "harmonic", "law": {"law": "constant", "eps": 0.8},
                          "harmonics": ((3, 0.2, 0.0),)}, 4.0, 60.0, 9.81, 0.05)


@pytest.mark.slow
def test_write_tables_then_the_figure(tmp_path):
    """The rule's two steps: the analysis writes the table and returns it, the plot draws it."""
    from bouncing_bead.plots.model_variants import save_figure

    cfg = {"eps": [0.88], "harmonics": {"orders": [3], "amplitudes": [0.03], "n_phases": 2},
           "anchors": [0.9], "combined": False}
    out = tmp_path / "model_variants.csv"
    figs = [tmp_path / "mv.png", tmp_path / "mv.pdf"]
    table = mv.write_tables(cfg, 0.05, 60.0, 9.81, out)
    t = pd.read_csv(out)
    assert len(t) == 4 and set(th.BOUNDS) <= set(t.columns)
    assert list(table.columns) == list(t.columns) and len(table) == len(t)
    save_figure(table, 0.05, figs)
    assert all(f.stat().st_size > 1000 for f in figs)


def _events(times, kinds=None):
    kinds = kinds or ["collision"] * len(times)
    return pd.DataFrame({"time": np.asarray(times, dtype=float), "event": kinds})


def test_locked_mode_reads_k_from_the_flight_times():
    two_pi = 2 * math.pi
    assert mv.locked_mode(_events(two_pi * 2 * np.arange(40)), 1e-3) == 2
    assert mv.locked_mode(_events(two_pi * np.arange(40)), 1e-3) == 1
    jitter = two_pi * (np.arange(40) + 0.01 * (np.arange(40) % 2))  # alternating flights
    assert mv.locked_mode(_events(jitter), 1e-3) == 0
    assert mv.locked_mode(_events(two_pi * np.arange(40), ["collision"] * 39 + ["stick"]),
                          1e-3) == 0
    assert mv.locked_mode(_events(two_pi * np.arange(10)), 1e-3) == 0  # too few flights


def test_the_ramp_of_a_candidate_holds_the_k1_orbit_inside_its_stability_range():
    """The sinusoid at eps = 0.88: a bead that the ramp brings onto the k = 1 orbit stays
    locked on it at every setting inside (Gamma_1, stability bound) = (0.2, 1.02) it reaches
    on the way down, and a setting above the bound is not locked on k = 1."""
    row = pd.Series({"family": "sinusoid", "law": "constant", "eps": 0.88,
                     "eps_ref": math.nan, "harmonic": 0, "amplitude": 0.0, "phase": 0.0})
    ramp = {"gamma_max": 1.2, "gamma_min": 0.6, "step": 0.2, "gamma_floor": 0.05,
            "duration": 4.0, "wait": 0.5, "settle": 4.0, "h0": 0.002, "kick_velocity": 0.1,
            "orbit_tolerance": 1e-3}
    settings = mv.model_ramp(row, ramp, 60.0, 9.81, release_noise=1e-3, seed=3)
    down = settings[settings["direction"] == "down"].set_index("gamma")["locked_k"]
    assert down[1.2] != 1
    locked = [g for g in (1.0, 0.8, 0.6) if down[g] == 1]
    assert locked and locked == [g for g in (1.0, 0.8, 0.6) if g <= locked[0]]
    assert np.allclose(settings["gamma_peak"], settings["gamma"])
