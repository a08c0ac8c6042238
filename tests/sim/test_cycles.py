"""Sticking cycles, the regularised release and the exact-cycle early stop, against oracles
independent of the kernel's bookkeeping: the event record of ``trajectory`` (a second count of
the cycle), the period-k orbits of the exact map (E_k / Gamma), the release condition
Gamma cos = 1, a uniformity test of the delays, and two independent seed families."""

import math

import numpy as np
import pytest
from scipy import stats

import bouncing_bead as bb

# A point where every run sticks at nu_c = 0 (the example): eps = 0.70, Gamma = 2.4.
STICKY = dict(gamma=2.4, eps=0.7)
# The paper's deterministic release: not the default (the regularised one is), named here.
DET = dict(release_noise=0.0)


def test_sticking_cycle_is_labelled_with_the_length_seen_in_the_event_record():
    """The event record gives the cycle a second way: the events and the time between two
    releases at the same phase, bit for bit."""
    traj = bb.trajectory(**STICKY, **DET, h0=5.0, v0=0.0, phase0=0.3, n_collisions=20000)
    release = np.flatnonzero(traj["event"].to_numpy() == "release")
    phases = traj["phase"].to_numpy()[release]
    last = {}
    lengths = set()
    entered = None  # the first release of the cycle: the first whose phase comes back
    for i, ph in zip(release, phases, strict=True):
        if ph in last:
            j = last[ph]
            entered = j if entered is None else entered
            lengths.add((i - j, round((traj["time"].iat[i] - traj["time"].iat[j]) / (2 * math.pi))))
        last[ph] = i
    assert len(lengths) == 1, lengths
    (events, periods), = lengths
    r = bb.simulate(**STICKY, **DET, h0=5.0, v0=0.0, phase0=0.3, n_transient=0,
                    n_periods=50_000)
    assert r.attractor == "sticking_cycle"
    assert (r.cycle_events, r.cycle_periods) == (events, periods)
    # one stick per cycle: the sticks in the window are those of the record before the cycle
    # was entered and one per cycle after, within one
    t_in = traj["time"].iat[entered] / (2 * math.pi)
    before = int((traj["event"].to_numpy()[:entered] == "stick").sum())
    assert abs(r.n_sticks - (before + (50_000 - t_in) / periods)) <= 1.0


def test_chaotic_and_periodic_runs_have_no_cycle_columns():
    r = bb.simulate(2.0, 0.95, n_periods=5000, seed=2)
    assert r.attractor == "chaotic" and math.isnan(r.cycle_events) and math.isnan(r.cycle_periods)
    k, eps = 1, 0.88
    gamma = 0.5 * (bb.gamma_k(k, eps) + bb.stability_bound(k, eps))
    theta, h, v = bb.orbit_state(k, eps, gamma)
    p = bb.simulate(gamma, eps, n_periods=2000, h0=h, v0=v, phase0=theta)
    assert p.attractor == "periodic" and p.n_sticks == 0 and math.isnan(p.cycle_events)


@pytest.mark.parametrize("k, eps", [(1, 0.5), (1, 0.88), (2, 0.8)])
def test_early_stop_on_a_periodic_orbit_gives_the_exact_average(k, eps):
    """The stable period-k orbit has <H> = E_k / Gamma exactly. The extrapolated run agrees
    with it to 1e-12 and with the run simulated to the end to the latter's own rounding
    (the 10^5-period sums of the full run carry ~1e-12 relative)."""
    gamma = 0.5 * (bb.gamma_k(k, eps) + bb.stability_bound(k, eps))
    theta, h, v = bb.orbit_state(k, eps, gamma)
    kw = dict(n_periods=100_000, seed=3, h0=h * 1.001, v0=v, phase0=theta, **DET)
    full = bb.simulate(gamma, eps, **kw, extrapolate_cycles=False)
    fast = bb.simulate(gamma, eps, **kw, extrapolate_cycles=True)
    assert full.attractor == fast.attractor == "periodic"
    assert full.periods_extrapolated == 0 and fast.periods_extrapolated > 90_000
    exact = bb.mean_height_k(k, eps, gamma)
    assert fast.mean_H == pytest.approx(exact, rel=1e-12)
    assert fast.mean_H == pytest.approx(full.mean_H, rel=3e-12)
    assert fast.n_collisions == full.n_collisions


def test_early_stop_on_a_sticking_cycle_keeps_the_average_and_the_counts():
    kw = dict(STICKY, n_periods=100_000, seed=1, **DET)
    full = bb.simulate(**kw, extrapolate_cycles=False)
    fast = bb.simulate(**kw, extrapolate_cycles=True)
    assert fast.periods_extrapolated > 50_000
    assert fast.mean_H == pytest.approx(full.mean_H, rel=1e-12)
    assert fast.stuck_fraction == pytest.approx(full.stuck_fraction, rel=1e-9)
    assert (fast.n_collisions, fast.n_sticks) == (full.n_collisions, full.n_sticks)
    assert (fast.cycle_events, fast.cycle_periods) == (full.cycle_events, full.cycle_periods)


def test_release_is_delayed_uniformly_and_never_early():
    """Each release happens where Gamma cos >= 1 with cos increasing (never before the
    deterministic release), delayed by a phase uniform in [0, release_noise]."""
    noise = 0.05
    traj = bb.trajectory(**STICKY, h0=5.0, v0=0.0, phase0=0.3, n_collisions=60_000,
                         release_noise=noise, seed=11)
    phases = traj.loc[traj["event"] == "release", "phase"].to_numpy()
    assert len(phases) > 30
    release = 2 * math.pi - math.acos(1 / STICKY["gamma"])
    delay = (phases - release) % (2 * math.pi)
    assert np.all(delay <= noise * (1 + 1e-9))
    assert stats.kstest(delay / noise, "uniform").pvalue > 1e-3


def test_zero_noise_draws_nothing_from_the_stream():
    """With bead-bead events the stream also draws their times: a zero release_noise (or
    eps_noise) must leave those, and so every number, unchanged."""
    kw = dict(**STICKY, nu_c=0.3, n_periods=3000, seed=5)
    a = bb.simulate(**kw, release_noise=0.0)
    b = bb.simulate(**kw, release_noise=0.0, eps_noise=0.0)
    np.testing.assert_equal(a.observables, b.observables)  # NaN == NaN here
    # a run that sticks, so that a release noise has releases to delay
    assert a.n_sticks > 0
    c = bb.simulate(**kw, release_noise=1e-3)
    assert c.mean_H != a.mean_H


def replicate_means(seeds, **kw):
    return np.array([bb.simulate(**STICKY, n_periods=20_000, seed=s, **kw).mean_H for s in seeds])


def test_regularised_replicates_are_independent_and_deterministic_ones_collapse():
    """At nu_c = 0 a deterministic release puts every seed on the same cycle; a regularised one
    gives replicates whose scatter matches that of a second, independent family of seeds."""
    det = [bb.simulate(**STICKY, **DET, n_periods=20_000, seed=s) for s in range(6)]
    assert {r.attractor for r in det} == {"sticking_cycle"}
    cycles = {(r.cycle_events, r.cycle_periods) for r in det}
    assert len(cycles) == 1
    # once on the cycle, a window of whole cycles gives every seed the same average; each run
    # above found the cycle repeating within its 20 000 periods, so after as many every seed
    # is on it (how long the way there takes depends on the seed: some take over 10 000)
    (_, periods), = cycles
    whole = [bb.simulate(**STICKY, **DET, n_transient=20_000, n_periods=6 * int(periods),
                         seed=s) for s in range(6)]
    m = np.array([r.mean_H for r in whole])
    assert m.std() / m.mean() < 1e-9
    a = replicate_means(range(100, 112), release_noise=1e-5)
    b = replicate_means(range(200, 212), release_noise=1e-5)
    # not collapsed: the scatter is that of independent excursions ...
    assert a.std() / a.mean() > 1e-3
    # ... and is that of independent samples: same variance (F test), same mean (Welch)
    f = a.var(ddof=1) / b.var(ddof=1)
    p_f = 2 * min(stats.f.cdf(f, 11, 11), stats.f.sf(f, 11, 11))
    assert p_f > 1e-3
    assert stats.ttest_ind(a, b, equal_var=False).pvalue > 1e-3


def test_eps_noise_is_clipped_and_changes_the_run():
    kw = dict(gamma=2.0, eps=0.95, n_periods=2000, seed=4)
    assert bb.simulate(**kw, eps_noise=0.1).mean_H != bb.simulate(**kw).mean_H
    with pytest.raises(ValueError, match="eps_noise"):
        bb.simulate(**kw, eps_noise=0.5)
    with pytest.raises(ValueError, match="release_noise"):
        bb.simulate(**kw, release_noise=-1e-3)


def test_adaptive_length_stops_at_its_target_or_its_cap():
    kw = dict(gamma=2.0, eps=0.9, n_periods=2000, n_batches=10, max_periods=40_000)
    loose = bb.simulate(**kw, seed=1, target_rel_se=0.1)
    assert loose.periods_averaged == pytest.approx(2000)
    tight = bb.simulate(**kw, seed=1, target_rel_se=1e-3)
    assert tight.periods_averaged > 2000
    assert (tight.sem_H <= 1e-3 * tight.mean_H
            or tight.periods_averaged == pytest.approx(40_000))
    # batches are whole: the window is a multiple of n_periods / n_batches
    assert tight.periods_averaged / 200 == pytest.approx(round(tight.periods_averaged / 200))
    with pytest.raises(ValueError, match="max_periods"):
        bb.simulate(**kw | dict(max_periods=None), target_rel_se=1e-3)


def test_adaptive_runs_are_the_same_in_parallel_and_serially():
    import pandas as pd

    table = pd.DataFrame({"gamma": [1.5, 2.0, 2.5, 2.2], "eps": [0.8, 0.9, 0.7, 0.95],
                          "n_periods": 1000, "seed": [1, 2, 3, 4]})
    kw = dict(n_batches=10, target_rel_se=2e-3, max_periods=20_000, release_noise=1e-5,
              extrapolate_cycles=True)
    one = bb.simulate_many(table, threads=1, **kw)
    two = bb.simulate_many(table, threads=2, **kw)
    pd.testing.assert_frame_equal(one, two)
    row = bb.simulate(2.5, 0.7, n_periods=1000, seed=3, **kw)
    assert one["mean_H"].iat[2] == row.mean_H


def test_an_adaptive_run_is_the_fixed_run_of_the_same_length():
    """Extending a run batch by batch cuts a flight at each boundary; the flight must go on
    from there, no collision skipped. On the stable period-1 orbit (every batch boundary falls
    inside a flight) the adaptive run and a fixed run of
    the length it reached have the same collisions and, the orbit being stable, the same
    average to the rounding."""
    k, eps = 1, 0.5
    gamma = 0.5 * (bb.gamma_k(k, eps) + bb.stability_bound(k, eps))
    theta, h, v = bb.orbit_state(k, eps, gamma)
    kw = dict(n_batches=10, h0=h * 1.001, v0=v, phase0=theta, seed=3)
    a = bb.simulate(gamma, eps, n_periods=501, **kw, target_rel_se=1e-300, max_periods=5010)
    b = bb.simulate(gamma, eps, n_periods=5010, **kw)
    assert a.periods_averaged == pytest.approx(5010)
    assert a.attractor == b.attractor == "periodic" and a.period == 1
    assert a.n_collisions == b.n_collisions and abs(a.n_collisions - 5010) <= 1
    assert a.mean_H == pytest.approx(b.mean_H, rel=1e-9)
