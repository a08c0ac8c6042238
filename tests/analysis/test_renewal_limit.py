"""The nu_c -> infinity limit of the renewal model (analysis.renewal_limit), against what is
known without it: the collision rate and the impact law by brute-force Monte Carlo of the
renewal density, the high-energy asymptotes, the convergence of the discretisation, and the
event-driven simulation at large nu_c."""

import math

import numpy as np
import pytest

import bouncing_bead as bb
from bouncing_bead.analysis import renewal_limit as rl


def _renewal_states(big_h, gamma, n, rng):
    """n states drawn as the kernel's renewal draws them (uniform on D(H), by rejection)."""
    e = big_h if big_h >= 0 else big_h + 1.0
    v_max = math.sqrt(2 * e / gamma)
    th = rng.uniform(0, 2 * math.pi, 3 * n)
    v = rng.uniform(-v_max, v_max, 3 * n)
    h = big_h - 0.5 * gamma * v**2
    keep = h > np.cos(th)
    return th[keep][:n], h[keep][:n], v[keep][:n]


def _brute_force(big_h, gamma, eps, n=4_000_000, dt=2e-3, seed=1):
    """Fraction of renewal states whose free flight meets the plate within dt (the rate), and
    the new energy of those impacts (crossing located by bisection)."""
    rng = np.random.default_rng(seed)
    th, h, v = _renewal_states(big_h, gamma, n, rng)
    n = len(th)

    def gap(t):
        return h + v * t - t * t / (2 * gamma) - np.cos(th + t)

    hit = gap(dt) < 0
    th, h, v = th[hit], h[hit], v[hit]
    lo, hi = np.zeros(hit.sum()), np.full(hit.sum(), dt)
    for _ in range(40):  # bisection of the crossing time (the gap is positive at 0)
        mid = 0.5 * (lo + hi)
        neg = (h + v * mid - mid * mid / (2 * gamma) - np.cos(th + mid)) < 0
        hi, lo = np.where(neg, mid, hi), np.where(neg, lo, mid)
    t = hi
    v_in = v - t / gamma
    phase = th + t
    v_out = (1 + eps) * (-np.sin(phase)) - eps * v_in
    h_new = 0.5 * gamma * v_out**2 + np.cos(phase)
    return hit.sum() / (n * dt), hit.sum(), h_new


@pytest.mark.parametrize("big_h, gamma", [(2.0, 1.5), (0.6, 2.0), (-0.3, 1.2)])
def test_rate_and_impact_law_match_brute_force(big_h, gamma):
    eps = 0.8
    rate_mc, n_hit, h_new = _brute_force(big_h, gamma, eps)
    rate = float(rl.collision_rate(np.array([big_h]), gamma)[0])
    assert abs(rate_mc - rate) < 4 * rate / math.sqrt(n_hit) + 0.01 * rate
    # the impact law: the mean energy after the impact, quadrature vs brute force
    z, theta, v_in, flux = rl.contact_flux(np.array([big_h]), gamma, nodes=4000)
    v_out = (1 + eps) * (-np.sin(theta)) - eps * v_in
    h_q = np.sum(flux * (0.5 * gamma * v_out**2 + np.cos(theta))) / flux.sum()
    assert abs(np.mean(h_new) - h_q) < 4 * np.std(h_new) / math.sqrt(n_hit) + 0.01 * abs(h_q)


def test_rate_at_high_energy_is_half_a_free_flight():
    # v_max >> 1: the bead meets the plate only on the half-period where the plate is above
    # h = 0 (elsewhere the renewal puts it back), so R = 1 / (4 Gamma v_max): half the
    # 1 / (2 Gamma v_max) of a free flight of the same energy
    gamma = 2.0
    big_h = np.array([1e3, 1e4])
    expected = 1.0 / (4 * gamma * np.sqrt(2 * big_h / gamma))
    np.testing.assert_allclose(rl.collision_rate(big_h, gamma), expected, rtol=2e-3)


@pytest.mark.parametrize("eps", [0.7, 0.9, 0.98])
def test_collision_averaged_energy_has_the_exact_high_bounce_value(eps):
    # Gamma -> oo, u the impact speed: u' = eps u + (1 + eps) V with E[V | u] = 1/(2u) and
    # E[V^2 | u] = 1/2 exactly for u > 1 (flux weight u + V, phase uniform on the upper half
    # cycle), so E[u^2] = (1 + 3 eps) / [2 (1 - eps)] over the collisions: H / Gamma =
    # (1 + 3 eps) / [4 (1 - eps)], up to the O(1) share of the rare impacts at u < 1. A flux
    # without its velocity weight gives (1 + eps) / [4 (1 - eps)], half or less.
    r = rl.mean_height(eps, 200.0)
    exact = (1 + 3 * eps) / (4 * (1 - eps))
    assert abs(r["collision_mean_H"] / 200.0 - exact) < 0.2


@pytest.mark.parametrize("eps, bound", [(0.9, 0.05), (0.98, 0.01)])
def test_time_average_tends_to_the_random_phase_estimate(eps, bound):
    # the diffusion estimate is leading order in 1 - eps: its relative error is O(1 - eps)
    r = rl.mean_height(eps, 200.0)
    assert abs(r["mean_H"] / float(rl.random_phase(eps, 200.0)) - 1) < bound * (1 - eps) / 0.1


def test_discretisation_is_second_order():
    # halving the grid step divides the change by ~4 (the basis of the Richardson error)
    m = [rl._solve(0.88, 2.0, n, 4 * n)[0] for n in (50, 100, 200)]
    ratio = (m[1] - m[0]) / (m[2] - m[1])
    assert 3.0 < ratio < 5.0
    r = rl.mean_height(0.88, 2.0)
    assert abs(r["mean_H"] - rl._solve(0.88, 2.0, 600, 1200)[0]) < 3 * r["se_H"] + 1e-12


def test_chain_is_the_whole_array_computation_to_the_last_bit():
    # _contact and _chain work block by block of energies (BLOCK_ROWS at a time): the same
    # numbers as the formulas on whole arrays, bit for bit (three blocks and a partial one)
    eps, gamma, n_grid, nodes = 0.8, 1.5, 3 * rl.BLOCK_ROWS + 3, 40
    c = rl._chain(eps, gamma, n_grid, nodes)
    x = np.linspace(0.0, math.sqrt(rl.H_CAP * (float(rl.random_phase(eps, gamma)) + 3.0) + 1.0),
                    n_grid + 1)[1:]
    big_h = x**2 - 1.0
    v_max, _, theta_a, theta_b = rl._extent(big_h, gamma)
    s = (np.arange(nodes) + 0.5) / nodes
    span = np.maximum(theta_b - theta_a, 0.0)[:, None]
    th = theta_a[:, None] + span * s**2
    dth = span * 2.0 * s / nodes
    w = np.sqrt(np.maximum(2.0 * (big_h[:, None] - np.cos(th)) / gamma, 0.0))
    z = 2.0 * v_max * (2.0 * math.pi - 2.0 * theta_b) + 4.0 * np.sum(w * dth, axis=1)
    theta = np.concatenate([th, th, -th, -th], 1)
    v_in = np.concatenate([w, -w, w, -w], 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        flux = np.where(np.tile(w, 4) > 0.0, np.maximum(-(v_in + np.sin(theta)), 0.0)
                        / (gamma * np.tile(w, 4)), 0.0) * np.tile(dth, 4)
    total = flux.sum(axis=1)
    h_new = 0.5 * gamma * ((1.0 + eps) * -np.sin(theta) - eps * v_in) ** 2 + np.cos(theta)
    pos = (np.sqrt(np.maximum(h_new + 1.0, 0.0)) - x[0]) / (x[1] - x[0])
    tail = np.where(pos > n_grid - 1, flux, 0.0).sum(axis=1) / total
    pos = np.clip(pos, 0.0, n_grid - 1.0)
    j = np.minimum(np.floor(pos).astype(np.int64), n_grid - 2)
    frac = pos - j
    prob = flux / total[:, None]
    expected = {"theta": theta, "v_in": v_in, "v_p": -np.sin(theta),
                "cos_theta": np.cos(theta), "prob": prob, "rate": total / z, "tail": tail,
                "j": j, "frac": frac}
    for key, value in expected.items():
        assert getattr(c, key).tobytes() == value.tobytes(), key
    p = np.zeros((n_grid, n_grid))  # the transition matrix, node by node
    for i in range(n_grid):
        for k in range(4 * nodes):
            p[i, j[i, k]] += prob[i, k] * (1.0 - frac[i, k])
    q = np.zeros((n_grid, n_grid))
    for i in range(n_grid):
        for k in range(4 * nodes):
            q[i, j[i, k] + 1] += prob[i, k] * frac[i, k]
    a = (p + q).T - np.eye(n_grid)
    a[-1, :] = 1.0
    pi = np.maximum(np.linalg.solve(a, np.eye(n_grid)[-1]), 0.0)
    assert c.pi.tobytes() == (pi / pi.sum()).tobytes()


@pytest.mark.slow
def test_limit_matches_the_event_driven_simulation_at_large_nu_c():
    # nu_c = 1000 bead-bead collisions per period: the chain's <H_b> and its plate collision
    # rate against the exact simulator (8 independent runs; the finite-nu_c shift of the
    # rate, which falls as 1 / nu_c, is +2 to +3 % at this nu_c: docs/results.md)
    eps, gamma, nu_c = 0.7, 1.0, 1000.0
    r = rl.mean_height(eps, gamma)
    runs = [bb.simulate(gamma, eps, nu_c=nu_c, n_periods=3000, n_transient=200, seed=s,
                        release_noise=1e-3) for s in range(8)]
    h = np.array([x.mean_H for x in runs])
    rate = np.array([x.n_collisions / x.periods_averaged for x in runs])
    assert abs(h.mean() - r["mean_H"]) < 4 * h.std(ddof=1) / math.sqrt(len(h))
    assert abs(rate.mean() / r["collisions_per_period"] - 1) < (
        4 * rate.std(ddof=1) / math.sqrt(len(h)) / rate.mean() + 0.05)


@pytest.mark.slow
def test_the_limits_impact_law_matches_the_simulation_at_large_nu_c():
    """The chain's law of the impacts (impact_law) against the kernel's impact statistics of
    runs at nu_c = 1000: the plate's velocity at impact, the mean resultant of the phase and
    the successive-impact correlation of U, within the runs' errors and the finite-nu_c shift
    (a few % at this nu_c, as for <H_b>)."""
    from bouncing_bead.sim.api import simulate_columns

    eps, gamma, n = 0.7, 1.5, 6
    law = rl.impact_law(eps, gamma)
    res = simulate_columns({"gamma": np.full(n, gamma), "eps": np.full(n, eps),
                            "nu_c": np.full(n, 1000.0), "n_periods": np.full(n, 1500),
                            "n_transient": np.full(n, 100), "seed": np.arange(n)})
    for key, shift in (("mean_velocity", 0.05), ("resultant", 0.05), ("sd_velocity", 0.05)):
        x = res[f"impact_{key}"]
        assert abs(x.mean() / law[key] - 1) < 4 * x.std(ddof=1) / math.sqrt(n) / abs(
            law[key]) + shift, key
    c1 = res["impact_velocity_corr1"]
    assert abs(c1.mean() - law["velocity_corr1"]) < 4 * c1.std(ddof=1) / math.sqrt(n) + 0.03
    assert law["velocity_corr1"] < -0.2  # the memory the energy keeps: not 0
    # almost no impact where the plate is below its mean (cos theta < 0): a renewal puts the
    # bead back above h = 0 there, unless its energy H is negative (step 1 of the derivation)
    hist = law["phase_hist"]
    centre = 0.5 * (np.linspace(0, 2 * np.pi, 65)[1:] + np.linspace(0, 2 * np.pi, 65)[:-1])
    assert hist[np.cos(centre) < 0].sum() < 0.01 and hist.sum() == pytest.approx(1.0)


def test_bad_parameters_name_what_is_allowed():
    with pytest.raises(ValueError, match="eps must be in"):
        rl.mean_height(1.0, 2.0)
    with pytest.raises(ValueError, match="gamma must be positive"):
        rl.mean_height(0.8, 0.0)
