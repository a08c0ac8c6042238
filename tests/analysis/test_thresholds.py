"""The Fig. 3 thresholds against the orbit bounds (analysis.thresholds): the inversion of each
bound, and the choice of the eps that reproduces the most thresholds."""

import math

import pytest

from bouncing_bead.analysis import thresholds as th
from bouncing_bead.paper import Threshold


@pytest.mark.parametrize("name", list(th.BOUNDS))
def test_implied_eps_inverts_the_bound(name):
    for gamma in (0.3, 1.05, 1.4):
        eps = th.implied_eps(name, gamma)
        if math.isfinite(eps):
            assert th.bound(name, eps) == pytest.approx(gamma, abs=1e-9)


def test_existence_bounds_invert_in_closed_form():
    # Gamma_k = k pi (1 - eps) / (1 + eps)  <=>  eps = (k pi - Gamma) / (k pi + Gamma)
    assert th.implied_eps("stick", 0.2) == pytest.approx((math.pi - 0.2) / (math.pi + 0.2))
    assert th.implied_eps("lock_k1", 0.7) == pytest.approx((2 * math.pi - 0.7)
                                                           / (2 * math.pi + 0.7))


def test_a_stability_bound_below_one_implies_no_eps():
    # sqrt(Gamma_k^2 + [2 (1 + eps^2) / (1 + eps)^2]^2) > 1 for every eps < 1
    assert math.isnan(th.implied_eps("leave_k1", 0.95))


def test_best_eps_recovers_the_eps_of_consistent_thresholds():
    eps0 = 0.853
    made = {n: Threshold(th.bound(n, eps0), "down", "made up") for n in th.BOUNDS}
    eps, n = th.best_eps(made, tolerance=0.01)
    assert n == 4 and eps == pytest.approx(eps0, abs=1e-3)


def test_table_says_which_threshold_each_eps_reproduces():
    t = th.threshold_table(0.88, tolerance=0.05).set_index("threshold")
    # at eps = 0.88, Gamma_1 = pi 0.12 / 1.88 = 0.2005: the paper's 0.2 is reproduced
    assert t.loc["stick", "reproduced_at_eps_config"]
    assert t.loc["stick", "bound_at_eps_config"] == pytest.approx(math.pi * 0.12 / 1.88)
    assert (t["n_reproduced_at_eps_best"] >= t["reproduced_at_eps_config"].sum()).all()
