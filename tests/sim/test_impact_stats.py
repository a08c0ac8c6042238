"""The kernel's impact statistics (``sim.impact_stats``) against a second method and against
what is known without the code: every statistic recomputed by brute force from the rows of
``impacts`` of the same run; the period-k orbits' closed forms (Gamma_k); and the fast-bead,
random-phase limit, where the flux weighting of the impacts fixes the direction of the mean
resultant, and the map v' = eps v + (1 + eps) U' with a flux-weighted U' (numpy, and rho_1 in
closed form) gives the correlations of v^+."""

import math

import numpy as np
import pytest

import bouncing_bead as bb
from bouncing_bead.analysis.impacts import flux_map, flux_map_rho1
from bouncing_bead.sim import impact_stats as stats
from bouncing_bead.sim.api import simulate_columns
from bouncing_bead.sim.orbits import gamma_k, orbit_state


def run_stats(gamma, eps, nu_c=0.0, n_periods=2000, seed=3, cap=10**9, **kw):
    cols = {"gamma": np.array([gamma]), "eps": np.array([eps]), "nu_c": np.array([nu_c]),
            "n_periods": np.array([n_periods]), "seed": np.array([seed]),
            **{k: np.array([x]) for k, x in kw.items()}}
    res = simulate_columns(cols, extrapolate_cycles=False, impact_statistics=cap, threads=1)
    return {k: v[0] for k, v in res.items()}


def pearson(a, b):
    if len(a) < 2 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return math.nan
    return float(np.corrcoef(a, b)[0, 1])


POINTS = [(2.2, 0.85, 0.0), (1.2, 0.8, 0.1), (1.8, 0.7, 3.0), (2.5, 0.6, 1000.0)]
"""Chaotic at nu_c = 0; sticking and renewed; renewed often; a renewal between most impacts."""


@pytest.mark.parametrize("gamma,eps,nu_c", POINTS)
def test_the_kernels_statistics_are_those_of_the_runs_impacts(gamma, eps, nu_c):
    n_periods = 300 if nu_c > 100 else 2000
    got = run_stats(gamma, eps, nu_c, n_periods)
    imp = bb.impacts(gamma, eps, nu_c=nu_c, n_periods=n_periods, seed=3)
    assert got["impact_n"] == len(imp) == got["n_collisions"]
    th = imp["phase"].to_numpy()
    u_plate = imp["plate_velocity"].to_numpy()
    speed = u_plate - imp["v_before"].to_numpy()
    v = imp["v_after"].to_numpy()
    assert got["impact_mean_cos"] == pytest.approx(np.cos(th).mean(), rel=1e-10, abs=1e-12)
    assert got["impact_mean_sin"] == pytest.approx(np.sin(th).mean(), rel=1e-10, abs=1e-12)
    assert got["impact_resultant"] == pytest.approx(abs(np.exp(1j * th).mean()), rel=1e-10)
    assert got["impact_mean_velocity"] == pytest.approx(u_plate.mean(), rel=1e-10, abs=1e-12)
    assert got["impact_sd_velocity"] == pytest.approx(u_plate.std(ddof=1), rel=1e-9)
    assert got["impact_mean_speed"] == pytest.approx(speed.mean(), rel=1e-10)
    assert got["impact_rms_speed"] == pytest.approx(np.sqrt((speed**2).mean()), rel=1e-10)
    assert got["impact_velocity_corr1"] == pytest.approx(pearson(u_plate[:-1], u_plate[1:]),
                                                          rel=1e-8, abs=1e-10)
    # a pair (m - k, m) is clean when no impact in (m - k, m] was renewed and none in
    # [m - k, m) stuck: brute force over every pair
    renewed = imp["renewed"].to_numpy()
    stuck = imp["stuck"].to_numpy()
    broken = renewed.copy()
    broken[1:] |= stuck[:-1]
    for k in range(1, stats.N_LAGS + 1):
        m = np.arange(k, len(v))
        clean = np.array([not broken[j - k + 1:j + 1].any() for j in m], dtype=bool)
        assert got["impact_pairs_clean"][k - 1] == clean.sum()
        np.testing.assert_allclose(got["impact_rho_all"][k - 1], pearson(v[m - k], v[m]),
                                   rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(got["impact_rho_clean"][k - 1],
                                   pearson(v[m - k][clean], v[m][clean]), rtol=1e-8, atol=1e-10)
    hist = {"impact_phase_hist": np.histogram(th, stats.phase_edges())[0],
            "impact_velocity_hist": np.histogram(u_plate, stats.velocity_edges())[0],
            "impact_speed_hist": np.histogram(np.clip(speed, *stats.speed_edges()[[0, -1]]),
                                              stats.speed_edges())[0]}
    for key, want in hist.items():
        np.testing.assert_array_equal(got[key], want, err_msg=key)


def test_cases_the_points_cover():
    """The points above hold what the clean pairs are about: sticks, renewals, and runs where
    no pair is clean at lag 1 and where every pair is."""
    chaotic = run_stats(2.2, 0.85)
    assert chaotic["impact_pairs_clean"][0] == chaotic["impact_n"] - 1
    sticking = bb.impacts(1.2, 0.8, nu_c=0.1, n_periods=2000, seed=3)
    assert sticking["stuck"].sum() > 10 and sticking["renewed"].sum() > 10
    assert run_stats(2.5, 0.6, 1000.0, 300)["impact_pairs_clean"][0] == 0


@pytest.mark.parametrize("k,eps,gamma", [(1, 0.8, 0.5), (1, 0.9, 0.3), (2, 0.9, 0.45)])
def test_a_period_k_orbit_has_the_statistics_of_its_fixed_point(k, eps, gamma):
    """Started on the stable period-k orbit (orbits.orbit_state): every impact at the phase
    with -sin(theta*) = Gamma_k / Gamma, leaving at v* = pi k / Gamma and landing at -v*."""
    assert gamma_k(k, eps) < gamma
    theta, h, v = orbit_state(k, eps, gamma)
    got = run_stats(gamma, eps, n_periods=500, h0=h, v0=v, phase0=theta)
    u_star = gamma_k(k, eps) / gamma
    # an impact every k periods from the start: the last falls on the window's end in exact
    # arithmetic, inside or just outside it by the rounding of the summed flight times
    assert got["impact_n"] - 500 // k in (0, 1)
    assert got["impact_mean_velocity"] == pytest.approx(u_star, rel=1e-9)
    assert got["impact_resultant"] == pytest.approx(1.0, rel=1e-12)
    assert got["impact_mean_cos"] == pytest.approx(math.cos(theta), abs=1e-9)
    assert got["impact_mean_speed"] == pytest.approx(u_star + math.pi * k / gamma, rel=1e-9)
    assert np.isnan(got["impact_velocity_corr1"])  # no spread: no correlation to speak of
    assert np.isnan(got["impact_rho_all"]).all()
    for key, x, edges in (("impact_phase_hist", theta, stats.phase_edges()),
                          ("impact_velocity_hist", u_star, stats.velocity_edges())):
        want = np.histogram([x], edges)[0] * got["impact_n"]
        np.testing.assert_array_equal(got[key], want, err_msg=key)


def test_the_cap_takes_the_first_impacts_of_the_window():
    full = bb.impacts(2.2, 0.85, n_periods=2000, seed=3)
    got = run_stats(2.2, 0.85, cap=100)
    assert got["impact_n"] == 100
    first = full["plate_velocity"].to_numpy()[:100]
    assert got["impact_mean_velocity"] == pytest.approx(first.mean(), rel=1e-10)
    none = simulate_columns({"gamma": [2.2], "eps": [0.85], "n_periods": [100]},
                            impact_statistics=0)
    assert not any(key.startswith("impact_") for key in none)


@pytest.mark.slow
def test_the_fast_bead_limit():
    """Gamma = 20, eps = 0.95, nu_c = 0: the bead leaves at ~5 A omega, five times the plate's
    peak speed, and flies ~30 periods, so its next impact phase is as good as random. An impact
    of a bead arriving at speed w > 1 at a time independent of the plate phase comes at phase
    theta with a density proportional to the flux w + U(theta), U = -sin theta: so
    <cos theta> = 0 (the mean resultant points to theta = -pi/2, where the plate moves up
    fastest) and <U> = |<e^{i theta}>|, up to the parabola's curvature.

    The correlation of v^+ is then that of the map v' = eps v + (1 + eps) U' with the flux-
    weighted U' (``analysis.flux_map``), not eps^k: E[U' | v] = 1/(2 v), which
    gives rho_1 in closed form (``flux_map_rho1``: 0.884 at eps = 0.95, against eps^1)."""
    n = 6
    cols = {"gamma": np.full(n, 20.0), "eps": np.full(n, 0.95),
            "n_periods": np.full(n, 100_000), "seed": np.arange(n)}
    res = simulate_columns(cols, impact_statistics=10**9)
    assert (res["attractor"] == "chaotic").all()
    cos = res["impact_mean_cos"].mean()
    resultant = res["impact_resultant"].mean()
    assert abs(cos) < 0.15 * resultant
    assert res["impact_mean_velocity"].mean() == pytest.approx(resultant, rel=0.02)
    rho = res["impact_rho_clean"].mean(axis=0)
    np.testing.assert_allclose(rho[:4], flux_map(0.95)[:4], atol=0.04)
    assert rho[0] == pytest.approx(flux_map_rho1(0.95), abs=0.015)
    assert abs(rho[3] - 0.95**4) > 0.1  # far from the eps^k of a U independent of v
