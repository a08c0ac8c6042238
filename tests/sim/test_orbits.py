"""Periodic orbits: existence (Gamma_k), energy (Eq. 6) and the stability bound, checked on the
simulator, which knows nothing of them."""

import math

import numpy as np
import pytest

import bouncing_bead as bb


def test_gamma_k_and_energy_k_closed_forms():
    # Gamma_1 at eps = 0.88 is the paper's "Gamma_1 ~ 0.2"
    assert bb.gamma_k(1, 0.88) == pytest.approx(0.2005, abs=1e-4)
    assert bb.gamma_k(2, 0.88) == pytest.approx(2 * bb.gamma_k(1, 0.88))
    # at Gamma = Gamma_k the square root of Eq. (6) vanishes
    assert bb.energy_k(2, 0.5, bb.gamma_k(2, 0.5)) == pytest.approx(2 * math.pi**2)
    assert math.isnan(bb.energy_k(1, 0.5, 0.9 * bb.gamma_k(1, 0.5)))
    with pytest.raises(ValueError, match="no period-1 orbit"):
        bb.orbit_state(1, 0.5, 0.5 * bb.gamma_k(1, 0.5))


def on_orbit(k, eps, gamma, n_collisions, perturbation=0.0):
    theta, h, v = bb.orbit_state(k, eps, gamma)
    return bb.trajectory(gamma, eps, h0=h, v0=v + perturbation, phase0=theta,
                         n_collisions=n_collisions), theta


@pytest.mark.parametrize("k", [1, 2])
@pytest.mark.parametrize("eps", [0.5, 0.88])
def test_orbit_exists_just_above_gamma_k_and_bounces_every_k_periods(k, eps):
    gamma = bb.gamma_k(k, eps) * 1.05
    if gamma >= bb.stability_bound(k, eps):
        pytest.skip("unstable there")
    df, theta = on_orbit(k, eps, gamma, 200)
    flights = np.diff(df["time"].to_numpy())
    np.testing.assert_allclose(flights, 2 * math.pi * k, rtol=1e-9)
    d = (df["phase"].to_numpy() - theta + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(d).max() < 1e-8


@pytest.mark.parametrize("k,eps", [(1, 0.88), (2, 0.88), (1, 0.7), (1, 0.95)])
def test_orbit_mean_height_is_eq6_over_gamma(k, eps):
    gamma = 0.5 * (bb.gamma_k(k, eps) + bb.stability_bound(k, eps))
    theta, h, v = bb.orbit_state(k, eps, gamma)
    r = bb.simulate(gamma, eps, n_periods=2000, n_transient=10, h0=h, v0=v, phase0=theta)
    assert r.mean_H == pytest.approx(bb.mean_height_k(k, eps, gamma), rel=1e-9)
    assert r.attractor == "periodic" and r.period == k and r.n_bounces == 1
    assert r.stuck_fraction == 0.0


@pytest.mark.parametrize("k,eps", [(1, 0.88), (2, 0.88), (1, 0.7), (2, 0.6)])
def test_stability_bound_separates_kept_from_lost_orbits(k, eps):
    bound = bb.stability_bound(k, eps)
    # below the bound a perturbed bead falls back onto the orbit ...
    df, theta = on_orbit(k, eps, bound - 0.01, 3000, perturbation=1e-4)
    d = (df["phase"].to_numpy() - theta + math.pi) % (2 * math.pi) - math.pi
    assert abs(d[5]) > 1e-7 and np.abs(d[-100:]).max() < 1e-9
    # ... above it, rounding-level deviations grow until the bead has left it
    df, theta = on_orbit(k, eps, bound + 0.01, 3000, perturbation=1e-12)
    d = (df["phase"].to_numpy() - theta + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(d[-100:]).max() > 1e-2


def test_linearised_map_agrees_with_the_simulator():
    """Second method for the stability claim: the Jacobian's trace from orbits.py against the
    growth of a small perturbation measured on the simulator, just above the bound where one
    real eigenvalue is below -1."""
    k, eps = 1, 0.88
    gamma = bb.stability_bound(k, eps) + 0.05
    gk = bb.gamma_k(k, eps)
    tr = 1 + eps**2 - (1 + eps) ** 2 * math.sqrt(gamma**2 - gk**2)
    lam = (tr - math.sqrt(tr * tr - 4 * eps**2)) / 2  # the eigenvalue below -1
    df, theta = on_orbit(k, eps, gamma, 80, perturbation=1e-13)
    d = np.abs((df["phase"].to_numpy() - theta + math.pi) % (2 * math.pi) - math.pi)
    i0, i1 = 20, 50  # inside the linear regime: well above rounding, well below 1
    assert 1e-11 < d[i0] and d[i1] < 1e-2
    rate = (d[i1] / d[i0]) ** (1 / (i1 - i0))
    assert rate == pytest.approx(abs(lam), rel=0.02)
