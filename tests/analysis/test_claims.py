"""The tests of the paper's nu_c > 0 statements (analysis.claims), on runs made from Eq. (3)
with known constants and independent noise, so that the answer is known."""

import numpy as np
import pandas as pd
import pytest

from bouncing_bead.analysis import claims, fit

EPS = [0.70, 0.80, 0.88, 0.95]
GAMMA = np.round(np.arange(1.0, 2.51, 0.25), 2)


def _runs(b_of_nu, rel_noise=0.01, n_seeds=6, seed=0, a=3.0, gamma_s=0.5):
    rng = np.random.default_rng(seed)
    rows = []
    for nu_c, b in b_of_nu.items():
        for e in EPS:
            for g in GAMMA:
                h = fit.eq3_height(g, e, a, b, gamma_s)
                for r in range(n_seeds):
                    rows.append(dict(sweep="collisions", eps=e, nu_c=nu_c, gamma=g,
                                     replicate=r, attractor="chaotic",
                                     mean_H=h * (1 + rel_noise * rng.standard_normal()),
                                     n_collisions=1000, periods_averaged=2000))
    return pd.DataFrame(rows)


CHOICES = fit.FitChoices(gamma_range=(1.0, 2.5))


@pytest.mark.slow
def test_b_is_recovered_within_its_interval():
    t = claims.b_nu_c_table(_runs({0.0: 4.0, 1.0: 2.0}), CHOICES, 200, 1)
    assert abs(t["b"].iloc[0] - 4.0) < 3 * t["b_se"].iloc[0]
    assert abs(t["b"].iloc[1] - 2.0) < 3 * t["b_se"].iloc[1]
    assert (t["b_ci_low"] < t["b"]).all() and (t["b"] < t["b_ci_high"]).all()
    # the bootstrap error is the spread of b over independent noise (10 realisations)
    bs = [claims.b_nu_c_table(_runs({0.0: 4.0}, seed=s), CHOICES, 2, 1)["b"].iloc[0]
          for s in range(10, 20)]
    assert 0.5 < np.std(bs, ddof=1) / t["b_se"].iloc[0] < 2.0


@pytest.mark.slow
def test_a_constant_b_is_called_unchanged_and_a_moving_one_changes():
    same = claims.b_nu_c_table(_runs({0.0: 4.0, 0.1: 4.0, 1.0: 4.0, 10.0: 4.0}), CHOICES,
                               200, 2)
    moved = claims.b_nu_c_table(_runs({0.0: 4.0, 0.1: 3.0, 1.0: 2.0, 10.0: 1.0}), CHOICES,
                                200, 2)
    assert claims.b_verdict(same)["verdict"] == "unchanged"
    assert claims.b_verdict(moved)["verdict"] == "changes"
    assert abs(moved["z_b_vs_nu_c0"].iloc[-1]) > 3


def test_a_with_b_held_fixed_absorbs_the_change_of_b():
    # with b held at 4 on data made with b = 1, a(b = 4) must carry D(eps, 4) / D(eps, 1)
    t = claims.b_nu_c_table(_runs({0.0: 4.0, 10.0: 1.0}, rel_noise=1e-4), CHOICES, 20, 3,
                            b0=4.0)
    assert t["a_b0"].iloc[0] == pytest.approx(3.0, rel=1e-3)
    assert t["a_b0"].iloc[1] > 3.0 * 1.2


def test_comparison_and_plateau_find_where_the_limit_is_reached():
    # <H_b> converges to the limit as 1 + 2 / nu_c^2, with 0.5 % noise per run: at nu_c = 10
    # the shift is 2 % (11 sigma per point), from 300 on it is invisible (2e-5); a level of
    # 1e-3 keeps the chance of a false alarm among the 8 tests below 1 %
    rng = np.random.default_rng(5)
    rows, lim = [], []
    for e in EPS:
        for g in GAMMA:
            h_inf = fit.eq3_height(g, e, 1.5, 0.8, 0.0)
            lim.append(dict(eps=e, gamma=g, mean_H=h_inf, se_H=1e-6,
                            collisions_per_period=0.5))
            for nu_c in (10.0, 300.0, 1000.0):
                for r in range(8):
                    h = h_inf * (1 + 2 / nu_c**2) * (1 + 0.005 * rng.standard_normal())
                    rows.append(dict(sweep="limit", eps=e, nu_c=nu_c, gamma=g, replicate=r,
                                     attractor="chaotic", mean_H=h, n_collisions=1000,
                                     periods_averaged=2000))
    comp = claims.limit_comparison(pd.DataFrame(rows), pd.DataFrame(lim), CHOICES)
    assert len(comp) == len(EPS) * len(GAMMA) * 3
    plateau = claims.plateau_table(comp, alpha=1e-3)
    assert (plateau["plateau_nu_c"] == 300.0).all()


def test_what_the_sweeps_cannot_determine_is_undetermined_not_an_error():
    one_eps = _runs({0.0: 4.0, 1.0: 2.0})
    one_eps = one_eps[one_eps["eps"] == 0.8]
    t = claims.b_nu_c_table(one_eps, CHOICES, 5, 1)  # Eq. (3) needs >= 2 eps
    assert t["b"].isna().all()
    assert claims.b_verdict(t)["verdict"].startswith("undetermined")
    no_zero = _runs({0.1: 3.0, 1.0: 2.0})  # no nu_c = 0 runs: no z against it
    t = claims.b_nu_c_table(no_zero, CHOICES, 20, 1, b0=4.0)
    assert t["b"].notna().all() and t["z_b_vs_nu_c0"].isna().all()
