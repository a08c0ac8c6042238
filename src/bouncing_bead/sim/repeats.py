"""Each event in the window: counted, remembered, and looked at for a repeat.

With a deterministic release every stick leads to the same release state, so a run that
sticks repeats itself: a release at a phase seen before, bit for bit, is a sticking cycle of
any length (``release_repeat``). A run whose last events repeat to EXACT_TOL is on an exact
cycle (``exact_repeat``). With ``extrapolate_cycles``, either starts the measurement of one
more cycle (its integral of H_b, stuck time and collisions); the whole cycles that fit before
the end of the window (or the next bead-bead event) are then added from it, and the last
ones are simulated (``measure_cycle``). mean_H agrees with running to the end to ~1e-13
relative.
"""

import math

from .._jit import jit_step
from .attractors import detect_period, seen_release
from .averages import accumulate
from .records import (
    EXACT_TOL,
    HIST_LEN,
    KIND_RELEASE,
    KIND_STICK,
    N_PATTERN,
    N_RELEASES,
    TWO_PI,
    Bead,
)


@jit_step
def start_cycle(cyc, n_events, n_periods, theta):
    """Start measuring one cycle of n_events events over n_periods plate periods."""
    cyc.mode = 1
    cyc.p = n_events
    cyc.q = n_periods
    cyc.left = n_events
    cyc.integral = 0.0
    cyc.stuck = 0.0
    cyc.coll = 0
    cyc.sticks = 0
    cyc.theta = theta


@jit_step
def count(win, cyc, kind):
    """Count a collision or a stick of the window (in the cycle being measured too)."""
    if kind != KIND_RELEASE:
        win.n_coll += 1
        cyc.coll += 1
    if kind == KIND_STICK:
        win.n_sticks += 1
        cyc.sticks += 1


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
def release_repeat(bead, win, hist, cyc, rel, t, can_jump):
    """A release under a deterministic release: a sticking cycle if its phase was seen before
    (then noted in ``rel``), else remembered. Returns whether a cycle measurement started."""
    j = seen_release(rel.theta, rel.n, bead.theta)
    if j < 0:
        j = rel.n % N_RELEASES
        rel.theta[j] = bead.theta
        rel.t[j] = t
        rel.ev[j] = hist.n_kind
        rel.coll[j] = win.n_coll
        rel.n += 1
        return False
    rel.cycle_events = hist.n_kind - rel.ev[j]
    rel.cycle_periods = int(round((t - rel.t[j]) / TWO_PI))
    rel.cycle_bounces = win.n_coll - rel.coll[j]
    rel.t[j] = t  # the next repeat then measures one cycle, not several
    rel.ev[j] = hist.n_kind
    rel.coll[j] = win.n_coll
    if cyc.mode == 0 and can_jump and rel.cycle_periods > 0:
        start_cycle(cyc, rel.cycle_events, rel.cycle_periods, bead.theta)
        return True
    return False


@jit_step
def exact_repeat(bead, hist, cyc):
    """Every HIST_LEN events, look for an exact cycle among them. Returns whether a cycle
    measurement started."""
    if hist.n % HIST_LEN != 0:
        return False
    pp, qq, _ = detect_period(hist.theta, hist.t, hist.kind, hist.n, EXACT_TOL)
    if pp > 0:
        start_cycle(cyc, pp, qq, bead.theta)
        return True
    return False


@jit_step
def measure_cycle(p, plate, bead, win, hist, cyc, rel, batch, t, t_next):
    """One more event of the cycle being measured; at its last, add the whole cycles that fit
    before ``t_next`` (the window's end or the next bead-bead event) from its measurement, if
    the cycle closed to EXACT_TOL. Returns the bead, its clock moved on by those cycles."""
    cyc.left -= 1
    if cyc.left != 0:
        return bead
    cyc.mode = 2
    d = bead.theta - cyc.theta
    d -= TWO_PI * round(d / TWO_PI)
    cyc_len = TWO_PI * cyc.q
    n_jump = int(math.floor((t_next - t) / cyc_len)) - 1
    if abs(d) > EXACT_TOL or n_jump < 1:
        return bead
    span = n_jump * cyc_len
    accumulate(batch, t, span, cyc.integral / cyc_len, False, bead.theta, p, plate)
    win.stuck_time += n_jump * cyc.stuck
    win.n_coll += n_jump * cyc.coll
    win.n_sticks += n_jump * cyc.sticks
    win.extrapolated += n_jump * cyc.q
    for k in range(HIST_LEN):
        hist.t[k] += span
    for k in range(N_RELEASES):
        rel.t[k] += span
        rel.coll[k] += n_jump * cyc.coll
    return Bead(bead.theta, bead.h, bead.v, bead.stuck, bead.n_per + n_jump * cyc.q, bead.frac,
                bead.start, bead.cut, bead.stuck_left)


@jit_step
def in_window(p, plate, bead, win, hist, cyc, rel, batch, kind, t, t_next, deterministic, can_jump):
    """An event in the averaging window. Returns (started, bead): whether a cycle measurement
    started with it (the event is then the measurement's origin, and is not recorded), and the
    bead (its clock moved on if a measured cycle was extrapolated)."""
    count(win, cyc, kind)
    remember(bead, hist, rel, kind, t)
    if kind == KIND_RELEASE and deterministic and release_repeat(bead, win, hist, cyc, rel, t,
                                                                 can_jump):
        return True, bead
    if cyc.mode == 0 and can_jump and exact_repeat(bead, hist, cyc):
        return True, bead
    if cyc.mode == 1:
        bead = measure_cycle(p, plate, bead, win, hist, cyc, rel, batch, t, t_next)
    return False, bead


@jit_step
def forget(hist, cyc, rel):
    """The orbit so far says nothing about the one after a bead-bead renewal."""
    hist.n = 0
    rel.n = 0
    rel.n_ring = 0
    rel.cycle_events = 0
    if cyc.mode == 1:
        cyc.mode = 0
