"""The tally (``sim/tally.py``) against what holds independently of it: every instant of the
window is in flight or stuck, a period-k orbit flies all the time and bounces once every k
periods, and an extrapolated cycle's tally stands for the cycles it skips."""

import pytest

import bouncing_bead as bb
from bouncing_bead.sim.orbits import orbit_state


@pytest.mark.parametrize("kwargs", [
    dict(gamma=1.1, eps=0.9, seed=1),  # sticking cycles (chattering, noisy release)
    dict(gamma=1.15, eps=0.7, seed=2, release_noise=0.0),  # extrapolated sticking cycles
    dict(gamma=2.2, eps=0.85, seed=3, nu_c=100.0),  # chaotic, bead-bead renewals
    dict(gamma=1.6, eps=0.8, seed=4, nu_c=10.0, plate_harmonics=[(2, 0.05, 0.3)]),  # series
    dict(gamma=0.8, eps=0.8, seed=5),  # stuck for good
    dict(gamma=2.0, eps=0.9, seed=6, target_rel_se=0.02, max_periods=20_000),  # adaptive
])
def test_every_instant_of_the_window_is_in_flight_or_stuck(kwargs):
    r = bb.simulate(n_periods=4000, n_transient=200, **kwargs)
    assert r.flight_fraction + r.stuck_fraction == pytest.approx(1.0, abs=1e-9)
    assert 0.0 <= r.flight_fraction <= 1.0 + 1e-12  # sums of segments, to rounding


@pytest.mark.parametrize("k,eps,gamma", [(1, 0.8, 0.5), (1, 0.9, 0.3), (2, 0.9, 1.0)])
def test_a_period_k_orbit_flies_all_the_time_and_bounces_once_every_k_periods(k, eps, gamma):
    """Started on the exact stable period-k orbit (``orbits.orbit_state``), at a Gamma inside
    its stability range (given as a fraction of the way from Gamma_k to the bound)."""
    g_k, bound = bb.gamma_k(k, eps), bb.stability_bound(k, eps)
    g = g_k + gamma * (bound - g_k)
    theta, h, v = orbit_state(k, eps, g)
    n = 3000
    r = bb.simulate(g, eps, n_periods=n, n_transient=0, h0=h, v0=v, phase0=theta,
                    release_noise=0.0, extrapolate_cycles=False)
    assert r.attractor == "periodic" and r.period == k
    assert r.flight_fraction == pytest.approx(1.0, abs=1e-12)
    assert r.stuck_fraction == 0.0
    assert abs(r.n_collisions - n / k) <= 1


def test_an_extrapolated_cycle_adds_its_whole_tally():
    """The same deterministic sticking-cycle run with and without the extrapolation: the
    shares of the window in flight and stuck, and the counts, agree (the extrapolated one
    simulates a few cycles and adds the rest from one cycle's tally)."""
    args = dict(gamma=1.3, eps=0.8, n_periods=20_000, n_transient=500, seed=2,
                release_noise=0.0)
    fast = bb.simulate(**args, extrapolate_cycles=True)
    slow = bb.simulate(**args, extrapolate_cycles=False)
    assert fast.periods_extrapolated > 0.5 * fast.periods_averaged
    assert fast.flight_fraction == pytest.approx(slow.flight_fraction, abs=1e-9)
    assert fast.stuck_fraction == pytest.approx(slow.stuck_fraction, abs=1e-9)
    cycle = fast.cycle_events
    assert abs(fast.n_collisions - slow.n_collisions) <= cycle
    assert abs(fast.n_sticks - slow.n_sticks) <= cycle
