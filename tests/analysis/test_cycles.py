"""The convergence study and the deterministic-release table (analysis.cycles) on synthetic
runs whose plateau, shifts and cycle lengths are known by construction."""

import numpy as np
import pandas as pd
import pytest

from bouncing_bead.analysis import cycles

POINTS = [(0.7, 2.4, 8.0), (0.88, 1.6, 16.0), (0.95, 2.0, 75.0)]


def synthetic_runs(shift_small_release=0.05, n=40, sd=0.01, seed=0):
    """Replicates with relative scatter ``sd`` around each point's plateau, except the
    deterministic release (0.9 x plateau, on one cycle) and a release delay of 1e-9 (too small
    to decorrelate: shifted by ``shift_small_release``)."""
    rng = np.random.default_rng(seed)
    rows = []
    levels = [("deterministic", 0.0)] + [("release_noise", x) for x in (1e-9, 1e-5, 1e-3)] + [
        ("eps_noise", x) for x in (1e-9, 1e-5, 1e-3)]
    for form, level in levels:
        for eps, gamma, h in POINTS:
            for r in range(n):
                if form == "deterministic":
                    value, label, sticks = 0.9 * h, "sticking_cycle", 30
                else:
                    off = shift_small_release if (form, level) == ("release_noise", 1e-9) else 0
                    value, label, sticks = h * (1 + off + sd * rng.standard_normal()), "chaotic", 40
                rows.append(dict(form=form, level=level, eps=eps, gamma=gamma, replicate=r,
                                 mean_H=value, attractor=label, n_sticks=sticks))
    return pd.DataFrame(rows)


def test_plateau_is_found_and_an_unconverged_level_is_not_on_it():
    t = cycles.convergence_table(synthetic_runs())
    ref = t.groupby(["eps", "gamma"])["reference"].first()
    for eps, gamma, h in POINTS:
        assert ref[(eps, gamma)] == pytest.approx(h, rel=0.01)
    level = t.groupby(["form", "level"])["on_plateau"].first()
    assert not level[("release_noise", 1e-9)] and not level[("deterministic", 0.0)]
    assert level[("release_noise", 1e-3)] and level[("eps_noise", 1e-9)]
    det = t[t["form"] == "deterministic"]
    assert det["rel_shift"].to_numpy() == pytest.approx(-0.1, abs=0.01)
    assert det["share_sticking_cycle"].eq(1.0).all()
    # the two forms agree where neither is shifted, not where the release is
    same = t[(t["form"] == "eps_noise")].set_index(["level", "eps", "gamma"])["forms_z"]
    assert same.loc[1e-3].abs().max() < 4
    assert same.loc[1e-9].abs().min() > 5


def test_a_level_shifted_by_less_than_its_error_stays_on_the_plateau():
    t = cycles.convergence_table(synthetic_runs(shift_small_release=0.0005))
    assert t.groupby(["form", "level"])["on_plateau"].first()[("release_noise", 1e-9)]


def test_deterministic_table_puts_the_cycles_beside_the_regularised_runs():
    rows = []
    for sweep, h, label in (("free", 10.0, "chaotic"), ("deterministic", 11.0, "sticking_cycle")):
        for r in range(4):
            rows.append(dict(sweep=sweep, eps=0.8, gamma=2.0, nu_c=0.0, replicate=r,
                             mean_H=h + 0.1 * (r - 1.5), attractor=label, n_sticks=5,
                             cycle_events=120.0 if label == "sticking_cycle" else np.nan,
                             cycle_periods=300.0 if label == "sticking_cycle" else np.nan))
    t = cycles.deterministic_table(pd.DataFrame(rows))
    row = t.iloc[0]
    assert row["H_det"] == pytest.approx(11.0) and row["H"] == pytest.approx(10.0)
    assert row["rel_shift"] == pytest.approx(0.1)
    sem = np.std([0.1 * (r - 1.5) for r in range(4)], ddof=1) / 2
    assert row["shift_sigmas"] == pytest.approx(1.0 / sem)
    assert (row["median_cycle_events"], row["median_cycle_periods"]) == (120.0, 300.0)
