"""The event loop of one run (``run_point``) and the kernel's entry points.

A run moves the bead from event to event: a collision with the plate (Eq. 2), a stick (a
bounce after a flight shorter than the cutoff), a release, a bead-bead renewal, or the end of
the averaging window. Each step is a function of ``steps`` or ``repeats`` on the records of
``records``; the loop below only orders them. ``run_point``'s docstring states what a run
does; the public wrappers with input checks and docstrings for users are in ``simulate``.
"""

import math

import numpy as np
from numba import prange

from .._jit import jit, jit_parallel
from .attractors import classify, release_pattern
from .averages import batch_statistics
from .flight import wrap_phase
from .motion import never_released
from .records import (
    ATTRACTOR_CHAOTIC,
    ATTRACTOR_NO_COLLISION,
    ATTRACTOR_STICKING_CYCLE,
    ATTRACTOR_STUCK,
    CHECK_EVERY,
    CYCLE,
    EVENT,
    HISTORY,
    KIND_LAW_RANGE,
    KIND_RELEASE,
    RELEASES,
    RENEWALS,
    STATUS_EVENT_BUDGET,
    STATUS_INTERRUPTED,
    STATUS_LAW_RANGE,
    STATUS_OK,
    STATUS_ROOT_BUDGET,
    TWO_PI,
    WINDOW,
    Bead,
)
from .repeats import forget, in_window
from .rng import rng_init, rng_uniform
from .steps import advance, elapsed, extend_window, land, renewal, take_off, time_on_plate


@jit
def start(p, plate, win, ren):
    """The state at elapsed time 0: the window's end, the first bead-bead event, and the bead
    (a stuck bead's first noisy release drawn). Returns the bead."""
    rng_init(p.seed, ren.rng)
    adaptive = p.n_batches_max > p.n_batches
    win.t_stop = p.t_window + p.n_batches * p.batch_len if adaptive else p.t_end
    ren.rate = p.nu_c / TWO_PI
    theta = wrap_phase(p.phase0)
    ren.t_event = math.inf if ren.rate <= 0.0 else -math.log(1.0 - rng_uniform(ren.rng)) / ren.rate
    stuck_left = math.inf
    if p.stuck0:
        stuck_left = time_on_plate(p, plate, theta, ren)
    b = Bead(theta, p.h0, p.v0, p.stuck0, 0, 0.0, 0.0, 0.0, stuck_left)
    return b if p.stuck0 else take_off(p, plate, b)


@jit
def record(rec, win, p, t, b, v_in, kind):
    """Write one event into the record while it has room. Returns whether the run has
    recorded the collisions it was asked for (p.record_stop > 0)."""
    if win.n_rec < rec.shape[0]:
        e = rec[win.n_rec]
        e.time = t
        e.phase = b.theta
        e.v_before = v_in
        e.v_after = b.v
        e.kind = kind
        win.n_rec += 1
    if kind == KIND_RELEASE:
        return False
    win.n_rec_coll += 1
    return p.record_stop > 0 and win.n_rec_coll >= p.record_stop


@jit
def events(p, plate, b, win, hist, cyc, rel, ren, batch, rec, control):
    """The event loop: at most p.max_events steps from the bead ``b``. Returns (status, bead):
    the run's STATUS_* code and the bead at its end."""
    adaptive = p.n_batches_max > p.n_batches
    # without draws between two bead-bead events a repeated state means a repeated future
    deterministic = p.release_noise == 0.0 and p.eps_noise == 0.0
    can_jump = p.extrapolate_cycles and rec.shape[0] == 0 and p.eps_noise == 0.0
    for n_events in range(1, p.max_events + 1):
        if n_events % CHECK_EVERY == 0 and control[0] != 0:
            return STATUS_INTERRUPTED, b
        by_event = ren.t_event < win.t_stop
        horizon = max((ren.t_event if by_event else win.t_stop) - elapsed(b), 0.0)
        s, kind, big_h, b, z, vp = advance(p, plate, b, win, cyc, batch, horizon)
        if s == -2.0:
            return STATUS_ROOT_BUDGET, b
        kind, v_in, b = land(p, plate, b, ren, s, kind, z, vp)
        if kind == KIND_LAW_RANGE:
            return STATUS_LAW_RANGE, b
        if kind >= 0:  # an event of the bead and the plate
            hist.n_kind += 1
            t = elapsed(b)
            if t >= p.t_window:
                started, b = in_window(p, plate, b, win, hist, cyc, rel, batch, kind, t,
                                       min(win.t_stop, ren.t_event), deterministic, can_jump)
                if started:
                    continue
            if record(rec, win, p, t, b, v_in, kind):
                return STATUS_OK, b
        elif not by_event:  # the end of the window
            if adaptive:
                extended, b = extend_window(p, plate, b, win, batch)
                if extended:
                    continue
            return STATUS_OK, b
        else:  # a bead-bead event
            renewed, b = renewal(p, plate, b, win, ren, big_h)
            if renewed:
                forget(hist, cyc, rel)
    return STATUS_EVENT_BUDGET, b


@jit
def attractor_of(p, plate, b, win, hist, rel):
    """(attractor, period, bounces, events) of the run's end (see ``attractors.classify``),
    with the sticking cycles that a repeated release found, and the runs with no collision."""
    attractor, period, bounces, n_ev = classify(b.stuck and never_released(p, plate), hist.theta,
                                                hist.t, hist.kind, hist.n, p.release_noise,
                                                p.eps_noise)
    if rel.cycle_events > 0 and attractor not in (ATTRACTOR_STUCK, ATTRACTOR_STICKING_CYCLE):
        attractor = ATTRACTOR_STICKING_CYCLE
        period = rel.cycle_periods
        n_ev = rel.cycle_events
        bounces = rel.cycle_bounces
    if attractor == ATTRACTOR_CHAOTIC and win.n_coll == 0 and not b.stuck:
        attractor = ATTRACTOR_NO_COLLISION
    if attractor == ATTRACTOR_CHAOTIC:
        pattern_events, pattern_periods = release_pattern(rel.ring_ev, rel.ring_per, rel.n_ring)
        if pattern_events > 0:
            attractor = ATTRACTOR_STICKING_CYCLE
            period = pattern_periods
            n_ev = pattern_events
    return attractor, period, bounces, n_ev


@jit
def finish(p, plate, out, status, b, win, hist, rel, batch):
    """Write the run's observables into ``out`` (an OBSERVABLES record)."""
    adaptive = p.n_batches_max > p.n_batches
    window = win.t_stop - p.t_window
    k = int(round(window / p.batch_len)) if adaptive else batch.shape[0]
    mean, sem = batch_statistics(batch[:k], window, p.batch_len)
    attractor, period, bounces, n_ev = attractor_of(p, plate, b, win, hist, rel)
    out.mean_H = mean
    out.sem_H = sem
    out.n_collisions = win.n_coll
    out.n_bead_events = win.n_bead
    out.n_rejected_renewals = win.n_rej
    out.stuck_fraction = win.stuck_time / window
    out.attractor = attractor
    out.period = period
    out.n_bounces = bounces
    out.status = status
    out.n_sticks = win.n_sticks
    sticking = attractor == ATTRACTOR_STICKING_CYCLE
    out.cycle_events = n_ev if sticking else math.nan
    out.cycle_periods = period if sticking else math.nan
    out.periods_averaged = window / TWO_PI
    out.periods_extrapolated = win.extrapolated
    out.final_phase = b.theta
    out.final_h = b.h
    out.final_v = b.v
    out.final_stuck = b.stuck
    out.final_time = elapsed(b)
    out.n_recorded = win.n_rec


@jit
def run_point(p, plate, out, rec, control):
    """Simulate one bead (parameters ``p``, a PARAMS record) from elapsed time 0 and write its
    observables into ``out`` (an OBSERVABLES record). ``plate``: None for the sinusoid, or the
    run's harmonics (p.harmonics), see ``motion``.

    * Averages are taken over a window that starts at p.t_window and is split into batches of
      p.batch_len. With p.n_batches_max = p.n_batches the window ends at p.t_end. Otherwise
      (adaptive length) the run ends at the first batch boundary past p.n_batches batches where
      the batch-means sem_H / mean_H is at most p.target_rel_se, or at p.n_batches_max batches.
      The rule depends on the run's own numbers only, never on the order of runs.
    * Bead-bead events (rate nu_c per plate period, i.e. nu_c / 2 pi per unit time) are a
      Poisson process drawn from p.seed's stream. So are the regularisations: each release is
      delayed by a phase uniform in [0, p.release_noise] and each impact uses a restitution
      coefficient uniform in eps +- p.eps_noise. A zero consumes no draw.
    * Sticking cycles and exact cycles are found as the run goes (``repeats``); with
      p.extrapolate_cycles an exact cycle's average stands for the whole cycles that fit
      before the end.
    * Events (collisions, releases) are written into ``rec`` (EVENT records) while it has
      room; with p.record_stop > 0 the run stops after that many recorded collisions. The loop
      ends after at most p.max_events events (status STATUS_EVENT_BUDGET), or when another
      thread sets control[0] (looked at every CHECK_EVERY events; status STATUS_INTERRUPTED).
    """
    # One array of one record each: a record taken from an array is a view that does not keep
    # its array alive, so the arrays are named here and indexed at each call until the last.
    win = np.zeros(1, dtype=WINDOW)
    hist = np.zeros(1, dtype=HISTORY)
    cyc = np.zeros(1, dtype=CYCLE)
    rel = np.zeros(1, dtype=RELEASES)
    ren = np.zeros(1, dtype=RENEWALS)
    batch = np.zeros(p.n_batches_max, dtype=np.float64)
    b = start(p, plate, win[0], ren[0])
    status, b = events(p, plate, b, win[0], hist[0], cyc[0], rel[0], ren[0], batch, rec, control)
    finish(p, plate, out, status, b, win[0], hist[0], rel[0], batch)


@jit
def run_recorded(params, out, rec, control, plate):
    """Serial entry point: one run (``params``, ``out``: arrays of one record) with an event
    record ``rec`` (EVENT records; empty for none). ``control``: int64 array, [0] the stop
    flag (see ``run_point``). ``plate``: None, or the harmonics of every run (``motion``)."""
    run_point(params[0], plate, out[0], rec, control)


@jit
def _run_unrecorded(params, out, i, control, done, plate):
    """Run i of a batch without an event record; set done[i] if it ran to its end. A stop
    requested before it starts marks it interrupted without running it."""
    if control[0] != 0:
        out[i].status = STATUS_INTERRUPTED
        return
    run_point(params[i], plate, out[i], np.empty(0, dtype=EVENT), control)
    if out[i].status != STATUS_INTERRUPTED:
        done[i] = 1


@jit
def run_rows(params, out, control, done, plate):
    """Serial loop over the runs of ``params``: the same numbers as ``run_many``, without the
    start-up cost of the parallel runtime (for one-thread jobs). ``done[i]`` is set when run i
    has finished (progress); the loop stops early when control[0] is set. ``plate``: None
    (the sinusoid) or the harmonics that every run of ``params`` shares (see ``motion``)."""
    for i in range(params.shape[0]):
        _run_unrecorded(params, out, i, control, done, plate)


@jit_parallel
def run_many(params, out, control, done, plate):
    """Parallel entry point: every run of ``params`` (PARAMS records), one thread per run at a
    time, into ``out`` (OBSERVABLES records); ``control`` and ``done`` as in ``run_rows``.

    Each run seeds its own generator from its seed, so the results do not depend on which
    thread runs which point, nor on their order."""
    for i in prange(params.shape[0]):
        _run_unrecorded(params, out, i, control, done, plate)
