"""The orbit's repeats: what a run ended on, and the cycles found as it goes.

At the end of a run, from its last events: a periodic orbit, a sticking cycle, stuck for good
or chaotic (``classify``), with the two tests a sticking cycle is found by under a
deterministic and a noisy release (``seen_release``, ``release_pattern``). During the run,
each event in the window is counted, remembered, and looked at for a repeat (``in_window``);
an exact cycle found there may stand for the whole cycles that follow (``measure_cycle``).
"""

import math

import numpy as np

from .._jit import jit, jit_step
from . import tally
from .records import (
    ATTRACTOR_CHAOTIC,
    ATTRACTOR_PERIODIC,
    ATTRACTOR_STICKING_CYCLE,
    ATTRACTOR_STUCK,
    CYCLE_DONE,
    CYCLE_IDLE,
    CYCLE_MEASURING,
    CYCLE_ROW,
    EXACT_TOL,
    HIST_LEN,
    KIND_RELEASE,
    KIND_STICK,
    N_PATTERN,
    N_RELEASES,
    NOISE_TOL_FACTOR,
    PERIOD_TOL,
    TALLY_COLLISIONS,
    TALLY_H,
    TWO_PI,
    WINDOW_ROW,
)


@jit
def detect_period(hist_theta, hist_t, hist_kind, count, tol=PERIOD_TOL):
    """Smallest lag p (in events) over which the recorded events repeat: same plate phase, same
    kind, and a whole number q of plate periods apart, for every pair in the record.

    ``tol`` bounds the phase difference (radians); the times need only be within
    max(tol, PERIOD_TOL) of a whole number of periods (their absolute rounding grows with the
    elapsed time).
    Returns (p, q, bounces) with bounces the collisions among p events, or (0, 0, 0)."""
    n_hist = hist_theta.shape[0]
    n = min(count, n_hist)
    first = count - n  # index (in event order) of the oldest recorded event
    dt_tol = max(tol, PERIOD_TOL)
    for p in range(1, n // 2 + 1):
        q = -1
        ok = True
        for j in range(p, n):
            a = (first + j) % n_hist
            b = (first + j - p) % n_hist
            if hist_kind[a] != hist_kind[b]:
                ok = False
                break
            d = hist_theta[a] - hist_theta[b]
            d -= TWO_PI * round(d / TWO_PI)
            if abs(d) > tol:
                ok = False
                break
            dt = hist_t[a] - hist_t[b]
            qq = int(round(dt / TWO_PI))
            if qq < 1 or abs(dt - TWO_PI * qq) > dt_tol * max(1.0, qq) or (q >= 0 and qq != q):
                ok = False
                break
            q = qq
        if ok:
            bounces = 0
            for j in range(n - p, n):
                if hist_kind[(first + j) % n_hist] != KIND_RELEASE:
                    bounces += 1
            return p, q, bounces
    return 0, 0, 0


@jit
def classify(stuck_for_good, hist_theta, hist_t, hist_kind, n_hist, release_noise, eps_noise,
             tol=PERIOD_TOL):
    """(attractor, period, bounces, events) of the end of a run from its recorded events: stuck
    for good (``stuck_for_good``: stuck where the plate never lets go, Gamma <= 1 on the
    sinusoid), a sticking cycle or a periodic orbit (the events repeat to ``tol``, see
    ``detect_period``; a cycle that holds a stick is a sticking cycle), or chaotic.

    A regularisation that acts on the recorded events (``eps_noise`` always, ``release_noise``
    where they hold a release) widens the tolerance of a repeat to NOISE_TOL_FACTOR times its
    size: a stable orbit perturbed by the noise repeats to within it."""
    if stuck_for_good:
        return ATTRACTOR_STUCK, 0, 0, 0
    noisy = eps_noise > 0.0  # impact noise acts at every event, release noise at releases
    if release_noise > 0.0:
        for j in range(min(n_hist, hist_theta.shape[0])):
            if hist_kind[j] == KIND_RELEASE:
                noisy = True
                break
    if noisy:
        tol = max(tol, NOISE_TOL_FACTOR * (release_noise + eps_noise))
    p, q, bounces = detect_period(hist_theta, hist_t, hist_kind, n_hist, tol)
    if p == 0:
        return ATTRACTOR_CHAOTIC, 0, 0, 0
    n = min(n_hist, hist_theta.shape[0])
    for j in range(n - p, n):
        if hist_kind[(n_hist - n + j) % hist_theta.shape[0]] == KIND_STICK:
            return ATTRACTOR_STICKING_CYCLE, q, bounces, p
    return ATTRACTOR_PERIODIC, q, bounces, p


@jit
def release_pattern(ring_ev, ring_per, n_rel):
    """A sticking cycle that survives a noisy release: over the last N_PATTERN intervals
    between releases, the whole plate periods of each interval repeat with a period of at most
    N_PATTERN // 2 intervals (a noisy release moves the phases, not these integers; the
    chattering before a stick may gain or lose a bounce, so the events are not compared; the
    excursions of a chaotic run differ in length). Returns (events, periods) of the last
    cycle, or (0, 0)."""
    n_ring = ring_ev.shape[0]
    if n_rel < N_PATTERN + 1:
        return 0, 0
    d_ev = np.empty(N_PATTERN, dtype=np.int64)
    d_per = np.empty(N_PATTERN, dtype=np.int64)
    for i in range(N_PATTERN):
        a = (n_rel - N_PATTERN + i) % n_ring
        b = (n_rel - N_PATTERN + i - 1) % n_ring
        d_ev[i] = ring_ev[a] - ring_ev[b]
        d_per[i] = ring_per[a] - ring_per[b]
    for p in range(1, N_PATTERN // 2 + 1):
        ok = True
        for i in range(p, N_PATTERN):
            if d_per[i] != d_per[i - p]:
                ok = False
                break
        if ok:
            events = 0
            periods = 0
            for i in range(N_PATTERN - p, N_PATTERN):
                events += d_ev[i]
                periods += d_per[i]
            return events, periods
    return 0, 0


@jit
def seen_release(rel_theta, n_rel, theta):
    """Index of a recorded release at exactly the phase theta (the state of a released bead is
    a function of its phase: h = cos, v = -sin), or -1."""
    for j in range(min(n_rel, rel_theta.shape[0])):
        if rel_theta[j] == theta:
            return j
    return -1


# --------------------------------------------------------------------------------------------
# Repeats found as the run goes (each event in the window)
# --------------------------------------------------------------------------------------------
# With a deterministic release every stick leads to the same release state, so a run that
# sticks repeats itself: a release at a phase seen before, bit for bit, is a sticking cycle of
# any length (``release_repeat``). A run whose last events repeat to EXACT_TOL is on an exact
# cycle (``exact_repeat``). With ``extrapolate_cycles``, either starts the measurement of one
# more cycle (its tally); the whole cycles that fit before the end of the window (or the next
# bead-bead event) are then added from it, and the last ones are simulated
# (``measure_cycle``). mean_H agrees with running to the end to ~1e-13 relative.


@jit_step
def start_cycle(cyc, tal, n_events, n_periods, theta):
    """Start measuring one cycle of n_events events over n_periods plate periods."""
    cyc.mode = CYCLE_MEASURING
    cyc.p = n_events
    cyc.q = n_periods
    cyc.left = n_events
    tally.start_cycle(tal)
    cyc.theta = theta


@jit_step
def remember(bead, hist, rel, kind, t):
    """Write the event into the history, and a release's events and periods into the ring."""
    i = hist.n % HIST_LEN
    hist.theta[i] = bead.theta
    hist.t[i] = t
    hist.kind[i] = kind
    hist.n += 1
    if kind == KIND_RELEASE:
        j = rel.n_ring % (N_PATTERN + 1)
        rel.ring_ev[j] = hist.n_kind
        rel.ring_per[j] = bead.n_per if bead.frac < math.pi else bead.n_per + 1
        rel.n_ring += 1


@jit_step
def release_repeat(bead, tal, hist, cyc, rel, t, can_jump):
    """A release under a deterministic release: a sticking cycle if its phase was seen before
    (then noted in ``rel``), else remembered. Returns whether a cycle measurement started."""
    n_coll = tally.count(tal, WINDOW_ROW, TALLY_COLLISIONS)
    j = seen_release(rel.theta, rel.n, bead.theta)
    if j < 0:
        j = rel.n % N_RELEASES
        rel.theta[j] = bead.theta
        rel.t[j] = t
        rel.ev[j] = hist.n_kind
        rel.coll[j] = n_coll
        rel.n += 1
        return False
    rel.cycle_events = hist.n_kind - rel.ev[j]
    rel.cycle_periods = int(round((t - rel.t[j]) / TWO_PI))
    rel.cycle_bounces = n_coll - rel.coll[j]
    rel.t[j] = t  # the next repeat then measures one cycle, not several
    rel.ev[j] = hist.n_kind
    rel.coll[j] = n_coll
    if cyc.mode == CYCLE_IDLE and can_jump and rel.cycle_periods > 0:
        start_cycle(cyc, tal, rel.cycle_events, rel.cycle_periods, bead.theta)
        return True
    return False


@jit_step
def exact_repeat(bead, hist, cyc, tal):
    """Every HIST_LEN events, look for an exact cycle among them. Returns whether a cycle
    measurement started."""
    if hist.n % HIST_LEN != 0:
        return False
    pp, qq, _ = detect_period(hist.theta, hist.t, hist.kind, hist.n, EXACT_TOL)
    if pp > 0:
        start_cycle(cyc, tal, pp, qq, bead.theta)
        return True
    return False


@jit_step
def measure_cycle(p, plate, bead, win, tal, hist, cyc, rel, batch, t, t_next):
    """One more event of the cycle being measured; at its last, add the whole cycles that fit
    before ``t_next`` (the window's end or the next bead-bead event) from its measurement, if
    the cycle closed to EXACT_TOL: its H_b into the batches, its whole tally into the window's.
    Returns the plate periods that those cycles cover (0 for none), by which the bead's clock
    moves on."""
    cyc.left -= 1
    if cyc.left != 0:
        return 0
    cyc.mode = CYCLE_DONE
    d = bead.theta - cyc.theta
    d -= TWO_PI * round(d / TWO_PI)
    cyc_len = TWO_PI * cyc.q
    n_jump = int(math.floor((t_next - t) / cyc_len)) - 1
    if abs(d) > EXACT_TOL or n_jump < 1:
        return 0
    span = n_jump * cyc_len
    tally.accumulate(batch, t, span, tal[CYCLE_ROW, TALLY_H] / cyc_len, False, bead.theta, p,
                     plate)
    tally.add_cycles(tal, n_jump)
    win.extrapolated += n_jump * cyc.q
    coll = tally.count(tal, CYCLE_ROW, TALLY_COLLISIONS)
    for k in range(HIST_LEN):
        hist.t[k] += span
    for k in range(N_RELEASES):
        rel.t[k] += span
        rel.coll[k] += n_jump * coll
    return n_jump * cyc.q


@jit_step
def in_window(p, plate, bead, win, tal, hist, cyc, rel, batch, kind, t, t_next, repeats):
    """An event in the averaging window: counted, remembered, looked at for a repeat.
    ``repeats``: (deterministic, can_jump) of the run (``loop.events``). Returns (started,
    periods): whether a cycle measurement started with it (the event is then the measurement's
    origin, and is not recorded), and the plate periods by which a measured cycle's
    extrapolation moved the clock on (0 for none)."""
    deterministic, can_jump = repeats
    if kind != KIND_RELEASE:
        tally.collision(tal, kind == KIND_STICK)
    remember(bead, hist, rel, kind, t)
    if kind == KIND_RELEASE and deterministic and release_repeat(bead, tal, hist, cyc, rel, t,
                                                                 can_jump):
        return True, 0
    if cyc.mode == CYCLE_IDLE and can_jump and exact_repeat(bead, hist, cyc, tal):
        return True, 0
    if cyc.mode == CYCLE_MEASURING:
        return False, measure_cycle(p, plate, bead, win, tal, hist, cyc, rel, batch, t,
                                    t_next)
    return False, 0


@jit_step
def forget(hist, cyc, rel):
    """The orbit so far says nothing about the one after a bead-bead renewal."""
    hist.n = 0
    rel.n = 0
    rel.n_ring = 0
    rel.cycle_events = 0
    if cyc.mode == CYCLE_MEASURING:
        cyc.mode = CYCLE_IDLE
