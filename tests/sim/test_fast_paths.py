"""The kernel's fast paths against the plain computations they stand for: each shortcut must
take the same decision and give the same number, bit for bit (the tables of the workflow are
compared bit for bit across versions, ``tools/compare_results.py``)."""

import math

import numpy as np
import pytest

from bouncing_bead._jit import jit
from bouncing_bead.sim import plate, records, renewal, sinusoid
from bouncing_bead.sim.rng import rng_init, rng_uniform


@jit
def _renew_reference(big_h, gamma, theta, h, v, rng):
    """The renewal as written before its fast path: the cosine of every draw computed."""
    e = big_h if big_h >= 0.0 else big_h + 1.0
    vmax = math.sqrt(2.0 * max(e, 0.0) / gamma)
    for _ in range(records.MAX_RENEWAL_TRIES):
        th = records.TWO_PI * rng_uniform(rng)
        vv = vmax * (2.0 * rng_uniform(rng) - 1.0)
        hh = big_h - 0.5 * gamma * vv * vv
        if hh - math.cos(th) > records.GAP_TOL:
            return th, hh, vv, True
    return theta, h, v, False


@jit
def _renewal_mismatches(n, seed, sinus):
    """n renewals at energies and Gammas drawn around the crest (h near 1, where the shortcut's
    test and the cosine's disagree most often if they can), and below the trough (H_b < 0):
    (renewals whose outcome differs, accepted renewals whose flight_start is not 0,
    renewals accepted without the cosine)."""
    draws = np.zeros(4, dtype=np.uint64)
    rng_init(seed, draws)
    a = np.zeros(4, dtype=np.uint64)
    b = np.zeros(4, dtype=np.uint64)
    differ = 0
    not_zero = 0
    above = 0
    for i in range(n):
        big_h = -0.9 + 3.9 * rng_uniform(draws)
        if i % 7 == 0:  # right at the crest: h = H_b - Gamma v^2 / 2 straddles 1 + GAP_TOL
            big_h = 1.0 + records.GAP_TOL * (4.0 * rng_uniform(draws) - 1.0)
        gamma = 0.5 + 3.0 * rng_uniform(draws)
        for k in range(4):
            a[k] = draws[k] + np.uint64(i)
            b[k] = a[k]
        t1, h1, v1, ok1 = renewal.renew(sinus, big_h, gamma, 0.5, 2.0, 0.1, a)
        t2, h2, v2, ok2 = _renew_reference(big_h, gamma, 0.5, 2.0, 0.1, b)
        if t1 != t2 or h1 != h2 or v1 != v2 or ok1 != ok2 or a[0] != b[0] or a[3] != b[3]:
            differ += 1
        if ok1 and sinusoid.flight_start(sinus, gamma, h1, v1, t1, math.cos(t1),
                                              -math.sin(t1)) != 0.0:
            not_zero += 1
        if ok1 and h1 - 1.0 > records.GAP_TOL:
            above += 1
    return differ, not_zero, above


def test_renewal_fast_path_takes_the_same_decisions_on_ten_million_renewals():
    """renew accepts a draw above the crest without its cosine, and the renewal step then
    starts the contact search at 0 without flight_start: over 10^7 renewals (energies around
    the crest and below the trough) every outcome, and the random stream after it, equals the
    plain computation's, and every accepted state is one whose flight_start is 0."""
    n = 10_000_000
    differ, not_zero, above = _renewal_mismatches(n, 12345, plate.SINUSOID)
    assert differ == 0
    assert not_zero == 0
    assert above > n // 10  # the shortcut was taken often, so the comparison means something


def test_above_plate_decides_as_the_cosine_does_at_the_crest():
    """The renewal's acceptance without the cosine, at the edge where it matters: heights a
    few ulp around 1 + GAP_TOL and 1, phases where cos is 1 or a few ulp below it."""
    heights = [1.0 + records.GAP_TOL]
    for _ in range(40):
        heights += [np.nextafter(heights[-1], 2.0)]
    h = [1.0 + records.GAP_TOL]
    for _ in range(40):
        h += [np.nextafter(h[-1], 0.0)]
    heights = np.array(heights + h + [1.0, np.nextafter(1.0, 2.0), np.nextafter(1.0, 0.0)])
    phases = np.concatenate([[0.0, 5e-324, 1e-9, 1e-8, 1.5e-6, 2e-6, 3e-6],
                             np.linspace(-4e-6, 4e-6, 81)])
    for hh in heights:
        for th in phases:
            want = hh - math.cos(th) > records.GAP_TOL
            assert sinusoid.above(plate.SINUSOID, hh, th) == want, (hh, th)


@jit
def _wrap_reference(theta):
    r = theta - records.TWO_PI * math.floor(theta / records.TWO_PI)
    if r >= records.TWO_PI:
        r -= records.TWO_PI
    return r


@jit
def _wrap_both(values):
    got = np.empty_like(values)
    ref = np.empty_like(values)
    for i in range(values.shape[0]):
        got[i] = plate.wrap_phase(values[i])
        ref[i] = _wrap_reference(values[i])
    return got, ref


def test_wrap_phase_fast_path_is_the_reduction_bit_for_bit():
    """The phase reduction skips its division inside (0, TWO_PI_INSIDE): the same numbers as
    the plain reduction on random phases, and at the edges (0, -0, the bound and its
    neighbours, just below 2 pi, multiples of 2 pi, negative and large phases)."""
    rng = np.random.default_rng(7)
    two_pi = records.TWO_PI
    edge = [0.0, -0.0, 5e-324, records.TWO_PI_INSIDE, np.nextafter(records.TWO_PI_INSIDE, 0.0),
            np.nextafter(records.TWO_PI_INSIDE, 10.0), np.nextafter(two_pi, 0.0), two_pi,
            np.nextafter(two_pi, 10.0), -1e-300, -two_pi, 3 * two_pi, 1e7 + 0.5, -7.25]
    values = np.concatenate([edge, rng.uniform(-20.0, 20.0, 200_000),
                             rng.uniform(0.0, two_pi, 200_000), rng.uniform(6.27, 6.29, 10_000)])
    got, ref = _wrap_both(values)
    assert np.array_equal(got, ref)
    assert np.array_equal(np.signbit(got), np.signbit(ref))
    assert ((got >= 0.0) & (got < two_pi)).all()
    # TWO_PI_INSIDE is below 2 pi by more than any rounding of x / 2 pi
    assert math.floor(np.nextafter(records.TWO_PI_INSIDE, 0.0) / two_pi) == 0.0


def _run_kernel(gamma, eps, nu_c, seed, event_by_event, n_periods=30, n_rec=100_000,
                no_turns=False, state=None):
    """One run through the kernel with the run of renewals at once (``loop.glide``) or with
    every event taken by the loop, and with the plate's state carried along short flights
    (``sinusoid.turn``) or computed at every phase (``no_turns``): (observables, recorded
    events)."""
    from bouncing_bead.sim import api, impact_stats, loop
    from bouncing_bead.sim.checks import SIM

    prep = api._prepare(gamma, eps, nu_c, SIM["cutoff"], n_periods, 0, seed, None, None, None,
                        state, 20, 5000, SIM["h0_range"], {"release_noise": SIM["release_noise"]})
    params = prep.params.copy()
    params[0]["event_by_event"] = event_by_event
    params[0]["no_turns"] = no_turns
    out = np.zeros(1, dtype=records.OBSERVABLES)
    rec = np.zeros(n_rec, dtype=records.EVENT)
    loop.run_rows(params, out, np.zeros((1, impact_stats.N_SLOTS)), np.zeros(1, np.int64),
                  np.zeros(1, np.uint8), api.plate_of(params), rec)
    assert out[0]["status"] == records.STATUS_OK and out[0]["n_recorded"] < n_rec
    return out[0], rec[: out[0]["n_recorded"]]


@pytest.mark.parametrize("gamma,eps,nu_c", [(2.0, 0.9, 1000.0), (1.0, 0.8, 1000.0),
                                            (1.5, 0.88, 300.0), (0.9, 0.9, 300.0),
                                            (1.1, 0.9, 100.0), (3.0, 0.7, 30.0)])
def test_renewals_taken_at_once_are_the_events_one_by_one(gamma, eps, nu_c):
    """The flights that cannot reach the plate before the next bead-bead event, skipped in a
    row (``loop.glide``), against the loop that takes each event with its contact search: the
    same draws give the same events (every collision and renewal, 10^3-3 10^4 of them in 30
    periods), to the rounding of the energy that glide keeps constant and of its clock."""
    fast, ev_fast = _run_kernel(gamma, eps, nu_c, 7, False)
    slow, ev_slow = _run_kernel(gamma, eps, nu_c, 7, True)
    assert len(ev_fast) == len(ev_slow) > 30 * nu_c / 2
    np.testing.assert_array_equal(ev_fast["kind"], ev_slow["kind"])
    for field in ("time", "phase", "v_before", "v_after"):
        np.testing.assert_allclose(ev_fast[field], ev_slow[field], rtol=0, atol=1e-9)
    for key in ("n_collisions", "n_bead_events", "n_rejected_renewals", "n_sticks"):
        assert fast[key] == slow[key], key
    assert fast["mean_H"] == pytest.approx(slow["mean_H"], rel=1e-9)
    assert fast["flight_fraction"] == pytest.approx(slow["flight_fraction"], rel=1e-9)


@pytest.mark.parametrize("gamma,eps,seed", [(1.1, 0.9, 1), (1.3, 0.8, 1), (1.25, 0.85, 1),
                                            (1.05, 0.95, 3)])
def test_a_collapse_with_its_plate_states_rotated_is_the_one_computed(gamma, eps, seed):
    """Sticking cycles of Gamma (1, 1.3], whose collapses make most of their collisions,
    with the plate's state carried along each short flight from the impact before it
    (``sinusoid.turn``, up to TURNS_MAX in a row) against the same run with every state
    computed at its own phase (``cos_sin``, ``no_turns``): the same draws (the release noise) give
    the same events, 10^3-10^4 in 100 periods, every collision and stick, to 1e-9 (a collapse
    contracts: the rounding does not grow), and the same counts. (A chaotic run parts after a
    few hundred collisions, as with any change of rounding: those are compared as samples.)"""
    from bouncing_bead import State

    # the bead starts at rest on the plate: it is released into its sticking cycle, without
    # the chaotic transient of a start from above it, which rounding would set apart
    on_plate = State(phase=0.5, h=math.cos(0.5), v=-math.sin(0.5), stuck=True)
    turned, ev_turned = _run_kernel(gamma, eps, 0.0, seed, False, n_periods=100,
                                    state=on_plate)
    plain, ev_plain = _run_kernel(gamma, eps, 0.0, seed, False, n_periods=100, no_turns=True,
                                  state=on_plate)
    assert len(ev_turned) == len(ev_plain) > 1000
    np.testing.assert_array_equal(ev_turned["kind"], ev_plain["kind"])
    for field in ("time", "phase", "v_before", "v_after"):
        np.testing.assert_allclose(ev_turned[field], ev_plain[field], rtol=0, atol=1e-9)
    for key in ("n_collisions", "n_sticks"):
        assert turned[key] == plain[key], key
    assert turned["mean_H"] == pytest.approx(plain["mean_H"], rel=1e-9)
