"""The attractor atlas's shares and bound curves, and the closed-form orbits the atlas and the
bifurcation diagram overlay, against independent computations (the closed forms written out
here, the Jacobian's eigenvalues, runs of the simulator started on an orbit)."""

import math

import numpy as np
import pandas as pd
import pytest

import bouncing_bead as bb
from bouncing_bead.analysis.attractors import (
    CATEGORIES,
    attractor_shares,
    category,
    orbit_bounds,
    orbit_phases,
    share_grid,
)


def own_gamma_k(k, eps):
    # Eq. (2) at the orbit's impact: -sin(theta*) = k pi (1 - eps) / ((1 + eps) Gamma)
    return k * math.pi * (1 - eps) / (1 + eps)


def own_bound(k, eps):
    return math.sqrt(own_gamma_k(k, eps) ** 2 + (2 * (1 + eps**2) / (1 + eps) ** 2) ** 2)


def spectral_radius(k, eps, gamma):
    """Largest |eigenvalue| of the linearised map about the stable-branch orbit: determinant
    eps^2, trace 1 + eps^2 - (1 + eps)^2 Gamma cos(theta*) (the doc of sim/orbits.py)."""
    c = math.sqrt(1 - (own_gamma_k(k, eps) / gamma) ** 2)
    jac = np.array([[1.0, gamma * (1 + eps)],
                    [-(1 + eps) * c, eps**2 - gamma * c * (1 + eps) ** 2]])
    return max(abs(np.linalg.eigvals(jac)))


@pytest.mark.parametrize("k, eps", [(1, 0.7), (1, 0.88), (2, 0.88), (3, 0.95), (2, 0.5)])
def test_bound_curves_equal_the_closed_forms_written_out(k, eps):
    b = orbit_bounds([eps], k_max=3)
    row = b[b["k"] == k].iloc[0]
    assert row["gamma_k"] == pytest.approx(own_gamma_k(k, eps), rel=1e-14)
    assert row["stability_bound"] == pytest.approx(own_bound(k, eps), rel=1e-14)
    # the stability bound is where the linearised map's spectral radius crosses 1
    hi = own_bound(k, eps)
    assert spectral_radius(k, eps, 0.999 * hi) < 1 < spectral_radius(k, eps, 1.001 * hi)
    assert spectral_radius(k, eps, 0.5 * (own_gamma_k(k, eps) + hi)) < 1


def test_orbit_phases_have_the_plate_velocity_of_eq_2():
    eps, gamma = 0.88, np.array([0.1, 0.5, 1.0, 2.0, 3.0])
    for k in (1, 2):
        stable, other, mask = orbit_phases(k, eps, gamma)
        gk = own_gamma_k(k, eps)
        exists = gamma >= gk
        # -sin(theta*) = Gamma_k / Gamma on both branches, cos > 0 on the stable one
        np.testing.assert_allclose(-np.sin(stable[exists]), gk / gamma[exists], rtol=1e-12)
        np.testing.assert_allclose(-np.sin(other[exists]), gk / gamma[exists], rtol=1e-12)
        assert np.all(np.cos(stable[exists]) > 0) and np.all(np.cos(other[exists]) < 0)
        assert np.all(np.isnan(stable[~exists]))
        np.testing.assert_array_equal(mask, exists & (gamma < own_bound(k, eps)))
        # the orbit_state of the simulator's API gives the same phase
        for g in gamma[exists]:
            th = bb.orbit_state(k, eps, float(g))[0]
            assert stable[gamma == g][0] == pytest.approx(th, abs=1e-12)


@pytest.mark.parametrize("k, eps, gamma", [(1, 0.7, 1.1), (1, 0.95, 0.9), (1, 0.5, 1.4),
                                           (2, 0.88, 0.9)])
def test_a_run_started_on_a_stable_orbit_keeps_the_closed_form_phase(k, eps, gamma):
    assert own_gamma_k(k, eps) < gamma < own_bound(k, eps)
    theta = 2 * math.pi - math.asin(own_gamma_k(k, eps) / gamma)
    # the take-off velocity perturbed by 1e-7: a stable orbit pulls the run back
    phase0, h0, v0 = bb.orbit_state(k, eps, gamma)
    ev = bb.trajectory(gamma, eps, h0=h0, v0=v0 * (1 + 1e-7), phase0=phase0, n_collisions=1500)
    tail = ev["phase"].to_numpy()[-200:]
    assert np.all(ev["event"] == "collision")
    assert np.max(np.abs(tail - theta)) < 1e-9
    flights = np.diff(ev["time"].to_numpy()[-200:])
    np.testing.assert_allclose(flights, 2 * math.pi * k, rtol=1e-9)


def test_a_run_started_on_an_orbit_above_its_stability_bound_leaves_it():
    k, eps, gamma = 1, 0.7, 1.5
    assert gamma > own_bound(k, eps)
    phase0, h0, v0 = bb.orbit_state(k, eps, gamma)
    ev = bb.trajectory(gamma, eps, h0=h0, v0=v0 * (1 + 1e-7), phase0=phase0, n_collisions=1500)
    theta = 2 * math.pi - math.asin(own_gamma_k(k, eps) / gamma)
    assert np.max(np.abs(ev["phase"].to_numpy()[-200:] - theta)) > 1e-3


def test_categories_split_the_periodic_orbits_by_period():
    assert category("periodic", 1) == "periodic k=1"
    assert category("periodic", 2) == "periodic k=2"
    assert category("periodic", 5) == "periodic k>=3"
    for name in ("stuck", "sticking_cycle", "chaotic", "no_collision"):
        assert category(name, 0) == name
    with pytest.raises(ValueError, match="unknown attractor label 'weird'"):
        category("weird", 0)


def test_shares_count_the_runs_of_the_free_sweep_only():
    runs = pd.DataFrame({
        "sweep": ["free"] * 6 + ["deterministic"] * 2,
        "eps": [0.8] * 4 + [0.9] * 2 + [0.8] * 2,
        "gamma": [1.0] * 4 + [2.0] * 2 + [1.0] * 2,
        "attractor": ["periodic", "periodic", "stuck", "chaotic", "periodic", "chaotic",
                      "stuck", "stuck"],
        "period": [1, 2, 0, 0, 7, 0, 0, 0],
    })
    s = attractor_shares(runs)
    assert set(s["category"]) == set(CATEGORIES)
    at = s[(s["eps"] == 0.8) & (s["gamma"] == 1.0)].set_index("category")["share"]
    assert at["periodic k=1"] == 0.25 and at["periodic k=2"] == 0.25
    assert at["stuck"] == 0.25 and at["chaotic"] == 0.25 and at["sticking_cycle"] == 0
    at = s[(s["eps"] == 0.9) & (s["gamma"] == 2.0)].set_index("category")["share"]
    assert at["periodic k>=3"] == 0.5 and at["chaotic"] == 0.5
    np.testing.assert_allclose(s.groupby(["eps", "gamma"])["share"].sum(), 1.0)
    eps, gamma, m = share_grid(s, "chaotic")
    np.testing.assert_array_equal(eps, [0.8, 0.9])
    np.testing.assert_array_equal(gamma, [1.0, 2.0])
    assert m[0, 0] == 0.25 and m[1, 1] == 0.5 and np.isnan(m[0, 1]) and np.isnan(m[1, 0])
    with pytest.raises(ValueError, match="no runs of sweep 'nope'"):
        attractor_shares(runs, sweep="nope")
