"""The event loop of one run (``run_point``), its steps, and the kernel's entry points.

A run moves the bead from event to event: a collision with the plate (Eq. 2), a stick (a
bounce after a flight shorter than the cutoff), a release, a bead-bead renewal, or the end of
the averaging window. One collision, followed through the code: ``events`` asks ``advance`` to
move the bead, which finds the contact through the plate's interface (``plate.contact``: the
sinusoid's closed forms in ``sinusoid``, a series in ``series``) and adds the flight to the
tally (``tally.flight``); ``land`` applies the event, ``impact`` with the impact law
(``restitution.impact_eps``); the event is then counted and looked at for a repeat
(``attractors.in_window``). ``run_point``'s docstring states what a run does; the public
wrappers, with input checks and docstrings for users, are in ``api``.

At high nu_c most events are bead-bead renewals high above the plate: after one, ``glide``
takes the renewals that follow in a row, as long as no flight between them can reach the
plate, without the contact search or the tally of each flight.
"""

import math

import numpy as np

from .._jit import borrowed, jit, jit_step
from . import impact_stats, tally
from . import plate as plates
from .attractors import classify, forget, in_window, release_pattern
from .plate import wrap_phase
from .records import (
    ATTRACTOR_CHAOTIC,
    ATTRACTOR_NO_COLLISION,
    ATTRACTOR_STICKING_CYCLE,
    ATTRACTOR_STUCK,
    CHECK_EVERY,
    CYCLE,
    HISTORY,
    KIND_COLLISION,
    KIND_NONE,
    KIND_RELEASE,
    KIND_RENEWAL,
    KIND_STICK,
    NO_TURNS,
    RELEASES,
    RENEWALS,
    SEARCH_BUDGET,
    SEARCH_FOUND,
    STATUS_EVENT_BUDGET,
    STATUS_INTERRUPTED,
    STATUS_LAW_RANGE,
    STATUS_OK,
    STATUS_ROOT_BUDGET,
    TALLY_COLLISIONS,
    TALLY_FLIGHT,
    TALLY_REJECTED,
    TALLY_RENEWALS,
    TALLY_STICKS,
    TALLY_STUCK,
    TWO_PI,
    TWO_PI_INSIDE,
    WINDOW,
    WINDOW_ROW,
    Bead,
    Landing,
    Step,
)
from .renewal import renew
from .restitution import impact_eps
from .rng import rng_init, rng_uniform

law_eps = jit_step(impact_eps)
"""The impact law of ``restitution``, compiled into the loop."""

CLEAR_MARGIN = 1e-9
"""Time (1/omega) by which a flight must end before the bead could come down to the plate's
crest for ``glide`` to skip its contact search; the rounding of that time is added to it."""
EPS = 2.0 ** -52
"""The float64 machine epsilon."""


# --------------------------------------------------------------------------------------------
# The bead
# --------------------------------------------------------------------------------------------
@jit_step
def bead_with(b, theta=None, h=None, v=None, stuck=None, n_per=None, frac=None, start=None,
              cut=None, stuck_left=None):
    """The bead ``b`` with the fields given changed (numba has no ``_replace``; an omitted
    field costs nothing, it is resolved when the loop is compiled)."""
    return Bead(theta=b.theta if theta is None else theta, h=b.h if h is None else h,
                v=b.v if v is None else v, stuck=b.stuck if stuck is None else stuck,
                n_per=b.n_per if n_per is None else n_per,
                frac=b.frac if frac is None else frac,
                start=b.start if start is None else start, cut=b.cut if cut is None else cut,
                stuck_left=b.stuck_left if stuck_left is None else stuck_left)


@jit_step
def elapsed(b):
    """Elapsed time of the run (1/omega)."""
    return TWO_PI * b.n_per + b.frac


@jit_step
def take_off(p, plate, b, z, vp):
    """A flight starts, the plate at z with velocity vp: where its contact search may begin."""
    return bead_with(b, start=plates.flight_start(plate, p.gamma, b.h, b.v, b.theta, z, vp))


@jit_step
def take_off_here(p, plate, b):
    """``take_off`` where the plate's position and velocity at the bead's phase are not known
    yet: they are computed here."""
    z, vp = plates.state(plate, b.theta)
    return take_off(p, plate, b, z, vp)


@jit_step
def time_on_plate(p, plate, theta, ren):
    """A bead sticks at phase theta: its time on the plate under a noisy release, drawn once
    (with a deterministic release it is recomputed where needed, ``plate.release_delay``)."""
    if p.release_noise > 0.0:
        return (plates.release_delay(plate, p.gamma, theta).s
                + p.release_noise * rng_uniform(ren.rng))
    return math.inf


# --------------------------------------------------------------------------------------------
# The steps
# --------------------------------------------------------------------------------------------
@jit_step
def advance(p, plate, b, tal, batch, horizon, z0, vp0, turns):
    """Move the bead to its next event, or by ``horizon`` if none comes first, adding the
    flight or the stay on the plate to the tally (and to the cycle being measured). z0, vp0:
    the plate's position and velocity at the bead's phase where the loop knows them (the
    impact that started the flight found them, by ``turns`` rotations, ``records.Search``),
    NaN where it does not.

    Returns a ``records.Step``: the bead moved along with the plate's phase and the clock (its
    height and velocity are for ``land`` to set), and for a collision the plate's position and
    velocity there, from the evaluation of the contact search that found it."""
    t = elapsed(b)
    kind = KIND_NONE
    stuck_left = b.stuck_left
    z = math.nan
    vp = math.nan
    turned = 0
    if b.stuck:
        big_h = 0.0
        if p.release_noise == 0.0:
            found = plates.release_delay(plate, p.gamma, b.theta)
            if found.found == SEARCH_BUDGET:
                return Step(STATUS_ROOT_BUDGET, 0.0, kind, big_h, b, z, vp, 0)
            s = found.s
        else:
            s = stuck_left
        if s <= horizon:
            kind = KIND_RELEASE
        else:
            s = horizon
        stuck_left -= s
        tally.on_plate(tal, batch, t, s, b.theta, p, plate)
    else:
        big_h = 0.5 * p.gamma * b.v * b.v + b.h
        found = plates.contact(plate, p.gamma, b.h, b.v, b.theta, b.start, horizon, z0, vp0,
                               turns)
        if found.found == SEARCH_BUDGET:
            return Step(STATUS_ROOT_BUDGET, 0.0, kind, big_h, b, z, vp, 0)
        s = found.s
        if found.found == SEARCH_FOUND:
            kind = KIND_COLLISION
            z = found.z
            vp = found.vp
            turned = found.turns
        tally.flight(tal, batch, t, s, big_h, b.theta, p, plate)
    return Step(STATUS_OK, s, kind, big_h, elapse(b, s, stuck_left), z, vp, turned)


@jit_step
def elapse(b, s, stuck_left):
    """The bead ``b`` moved on by a time s along with the plate's phase and the clock (its
    height and velocity unchanged), ``stuck_left`` its time left on the plate."""
    frac = b.frac + s
    n_per = b.n_per
    if not 0.0 < frac < TWO_PI_INSIDE:  # (inside, w below is 0 and frac unchanged: skip it)
        w = math.floor(frac / TWO_PI)
        n_per += int(w)
        frac -= TWO_PI * w
    theta = wrap_phase(b.theta + s)
    return bead_with(b, theta=theta, n_per=n_per, frac=frac, stuck_left=stuck_left)


@jit_step
def coast(p, b, s):
    """The height and velocity of a bead in flight after a time s that ends in no event (a
    window boundary or a bead-bead event cuts it), the clock already moved on (``elapse``).
    Returns (the velocity there, the bead)."""
    v_in = b.v - s / p.gamma
    return v_in, bead_with(b, h=b.h + (b.v - 0.5 * s / p.gamma) * s, v=v_in, stuck=False)


@jit_step
def impact(p, plate, b, ren, s, v_in, z, vp):
    """A collision with the plate (Eq. 2) at the bead's phase, the plate at height z with
    velocity vp; a bounce after a flight shorter than the cutoff is a stick instead. Returns a
    ``records.Landing``: STATUS_LAW_RANGE (the bead unchanged) for an impact speed outside the
    range of the impact law."""
    e = law_eps(p.law, p.law_b, p.eps, p.gamma, vp - v_in)
    if math.isnan(e):
        return Landing(STATUS_LAW_RANGE, KIND_COLLISION, v_in, b)
    if p.eps_noise > 0.0:
        e = min(max(e + p.eps_noise * (2.0 * rng_uniform(ren.rng) - 1.0), 0.0), 1.0)
    v = (1.0 + e) * vp - e * v_in
    if b.cut + s < p.cutoff:  # the whole flight, if a window boundary cut it
        left = time_on_plate(p, plate, b.theta, ren)
        stuck_left = left if p.release_noise > 0.0 else b.stuck_left
        return Landing(STATUS_OK, KIND_STICK, v_in,
                       bead_with(b, h=z, v=vp, stuck=True, stuck_left=stuck_left))
    return Landing(STATUS_OK, KIND_COLLISION, v_in,
                   take_off(p, plate, bead_with(b, h=z, v=v, stuck=False), z, vp))


@jit_step
def land(p, plate, step, ren):
    """The bead's state at the end of the step ``step`` (``advance``). Returns a
    ``records.Landing``: the event (a collision may become a stick), the velocity before it,
    and the bead after it."""
    b = step.bead
    s = step.s
    kind = step.kind
    v_in = b.v - s / p.gamma
    if b.stuck:
        z, vp = plates.state(plate, b.theta)
        v_in = vp
        b = bead_with(b, h=z, v=vp, stuck=kind != KIND_RELEASE)
        if kind == KIND_RELEASE:
            b = take_off(p, plate, b, z, vp)
    elif kind == KIND_COLLISION:
        landed = impact(p, plate, b, ren, s, v_in, step.z, step.vp)
        if landed.status != STATUS_OK:
            return landed
        kind = landed.kind
        b = landed.bead
    else:
        v_in, b = coast(p, b, s)
    # flight time since the bead left the plate (by a bounce or a release), which the sticking
    # cutoff is on: window boundaries and bead-bead renewals cut a flight without ending it
    # (a renewal is not a bounce; resetting here made every collision within the cutoff of
    # a renewal a stick, ~1.6 % of them at nu_c = 1000)
    cut = b.cut + s if (kind == KIND_NONE and not b.stuck) else 0.0
    return Landing(STATUS_OK, kind, v_in, bead_with(b, cut=cut))


@jit_step
def extend_window(p, plate, b, win, batch):
    """At the end of the window of an adaptive run: one batch more if the standard error is
    still above its target (and the longest window is not reached). Returns (extended,
    bead)."""
    if win.t_stop >= p.t_end:
        return False, b
    k = int(round((win.t_stop - p.t_window) / p.batch_len))
    mean, sem = tally.batch_statistics(batch[:k], win.t_stop - p.t_window, p.batch_len)
    if abs(sem) <= p.target_rel_se * abs(mean):
        return False, b
    win.t_stop = p.t_window + (k + 1) * p.batch_len
    if b.stuck:
        return True, b
    # the flight goes on from where the window cut it: search from there
    return True, take_off_here(p, plate, b)


@jit_step
def renewal(p, plate, b, tal, ren, big_h):
    """A bead-bead event: the same energy, a new phase and velocity (``renewal.renew``), and
    the time of the next one. Returns (renewed, bead)."""
    if b.stuck:
        big_h = 0.5 * p.gamma * b.v * b.v + b.h
    th, hh, vv, ok = renew(plate, big_h, p.gamma, b.theta, b.h, b.v, ren.rng)
    if ren.t_event >= p.t_window:
        tally.renewal(tal, ok)
    if ok:
        # renew accepted it above the plate by GAP_TOL: flight_start's first case, start 0
        b = bead_with(b, theta=th, h=hh, v=vv, stuck=False, start=0.0)
    elif not b.stuck:
        b = take_off_here(p, plate, b)
    ren.t_event = next_event(ren, ren.t_event)
    return ok, b


@jit_step
def next_event(ren, t):
    """The time of the bead-bead event after the one at elapsed time t (an exponential draw
    from the run's stream)."""
    return t - math.log(1.0 - rng_uniform(ren.rng)) / ren.rate


@jit_step
def bead_event(p, plate, b, win, tal, hist, cyc, rel, ren, imp, rec, big_h):
    """A bead-bead event (``renewal``) and what an accepted renewal ends: the orbit's history
    and the impact statistics' clean pairs; recorded where the run keeps a record. Returns
    (renewed, bead)."""
    v_in = b.v
    renewed, b = renewal(p, plate, b, tal, ren, big_h)
    if renewed:
        forget(hist, cyc, rel)
        if p.impact_stats > 0:
            impact_stats.renewed(imp)
        if rec.shape[0] > 0:
            record(rec, win, p, elapsed(b), b, v_in, KIND_RENEWAL)
    return renewed, b


@jit
def glide(p, plate, b, win, tal, ren, batch, rec, n_max):
    """After an accepted renewal: at most n_max more bead-bead events, as long as the flight
    up to each of them cannot meet the plate. Returns (events made, bead, whether the last
    renewal was accepted: if not, the bead flies on and its flight's start is the caller's to
    find, ``take_off_here``). A function of its own, not inlined into ``events``: it is
    called once per run of renewals, and inlined it made the loop's compile about 4 s longer.

    Every renewal keeps the bead's energy H_b, so while the bead flies above the plate's crest
    it comes down through the crest at the speed R = sqrt(2 (H_b - crest) / Gamma), whatever
    the renewal drew: the flight from height h > crest with velocity v stays above the crest
    for the time Gamma (v + R). A flight shorter than that (less CLEAR_MARGIN) ends at the next
    bead-bead event, with no contact search, no clock or tally update of its own: the flights
    of a run of them are added to the tally and the clock at once, at the constant H_b (at
    nu_c = 1000, nearly every event of a run). The draws are those of the
    event-by-event loop, in the same order: the phase and velocity of each renewal
    (``renewal.renew``), then the time of the next event. Stops before a flight that may meet
    the plate or that the window's end cuts (``events`` takes it on, with the contact search),
    after a rejected renewal (the bead flies on), and at n_max. The orbit's history and the
    impact statistics' clean pairs, which an accepted renewal ends, were ended by the renewal
    before glide (``bead_event``), and no collision comes in between.
    ``p.event_by_event``: make none (the loop takes every event, tests)."""
    if p.event_by_event:
        return 0, b, True
    gamma = p.gamma
    crest = plate.crest
    big_h = 0.5 * gamma * b.v * b.v + b.h
    if not big_h > crest:
        return 0, b, True
    r = math.sqrt(2.0 * (big_h - crest) / gamma)
    # the crest time's error from the rounding of h = H_b - Gamma v^2 / 2 (a few ulp of H_b,
    # over the slope R of the crossing) and of Gamma (v + R) itself (|v| <= vmax)
    vmax = math.sqrt(2.0 * big_h / gamma)
    margin = CLEAR_MARGIN + 16.0 * EPS * ((abs(big_h) + 1.0) / r + gamma * (vmax + r))
    t0 = elapsed(b)
    t = t0
    t_event = ren.t_event
    theta, h, v = b.theta, b.h, b.v
    made = 0
    ok = True
    for _ in range(n_max):
        tau = t_event - t
        if not (t_event < win.t_stop and h > crest and gamma * (v + r) - tau > margin):
            break
        # the flight reaches the next event, at t_event, above the crest
        th, hh, vv, ok = renew(plate, big_h, gamma, theta, h, v, ren.rng)
        if t_event >= p.t_window:
            tally.renewal(tal, ok)
        made += 1
        if ok:
            if rec.shape[0] > 0:
                record(rec, win, p, t_event, bead_with(b, theta=th, v=vv), v - tau / gamma,
                       KIND_RENEWAL)
            theta, h, v = th, hh, vv
        else:  # no state drawn: the bead flies on from where the flight took it
            _, flying = coast(p, bead_with(b, h=h, v=v), tau)
            theta, h, v = wrap_phase(theta + tau), flying.h, flying.v
        t = t_event
        t_event = next_event(ren, t_event)
        if not ok:
            break
    ren.t_event = t_event
    if made == 0:
        return 0, b, True
    flown = t - t0
    tally.flight(tal, batch, t0, flown, big_h, b.theta, p, plate)
    moved = elapse(b, flown, b.stuck_left)
    return made, bead_with(moved, theta=theta, h=h, v=v, stuck=False, start=0.0,
                           cut=b.cut + flown), ok


# --------------------------------------------------------------------------------------------
# The run
# --------------------------------------------------------------------------------------------
@jit
def start(p, plate, windows, renewals):
    """The state at elapsed time 0: the window's end, the first bead-bead event, and the bead
    (a stuck bead's first noisy release drawn). Returns the bead. ``windows``, ``renewals``:
    the run's arrays of one record (see ``run_point``)."""
    win = windows[0]
    ren = renewals[0]
    rng_init(p.seed, ren.rng)
    adaptive = p.n_batches_max > p.n_batches
    win.t_stop = p.t_window + p.n_batches * p.batch_len if adaptive else p.t_end
    ren.rate = p.nu_c / TWO_PI
    theta = wrap_phase(p.phase0)
    ren.t_event = math.inf if ren.rate <= 0.0 else -math.log(1.0 - rng_uniform(ren.rng)) / ren.rate
    stuck_left = math.inf
    if p.stuck0:
        stuck_left = time_on_plate(p, plate, theta, ren)
    b = Bead(theta=theta, h=p.h0, v=p.v0, stuck=p.stuck0, n_per=0, frac=0.0, start=0.0,
             cut=0.0, stuck_left=stuck_left)
    return b if p.stuck0 else take_off_here(p, plate, b)


@jit
def record(rec, win, p, t, b, v_in, kind):
    """Write one event at elapsed time t >= p.record_from into the record while it has room.
    Returns whether the run has recorded the collisions it was asked for (p.record_stop > 0)."""
    if t < p.record_from:
        return False
    if win.n_rec < rec.shape[0]:
        e = rec[win.n_rec]
        e.time = t
        e.phase = b.theta
        e.v_before = v_in
        e.v_after = b.v
        e.kind = kind
        win.n_rec += 1
    if kind == KIND_RELEASE or kind == KIND_RENEWAL:
        return False
    win.n_rec_coll += 1
    return p.record_stop > 0 and win.n_rec_coll >= p.record_stop


@jit
def events(p, plate, b, windows, tal, histories, cycles, releases, renewals, batch, rec, imp,
           control):
    """The event loop: at most p.max_events steps from the bead ``b``. Returns (status, bead):
    the run's STATUS_* code and the bead at its end. The records are given as the run's arrays
    of one record each (see ``run_point``); ``imp``: the run's impact statistics."""
    win = windows[0]
    hist = histories[0]
    cyc = cycles[0]
    rel = releases[0]
    ren = renewals[0]
    adaptive = p.n_batches_max > p.n_batches
    # without draws between two bead-bead events a repeated state means a repeated future
    deterministic = p.release_noise == 0.0 and p.eps_noise == 0.0
    can_jump = p.extrapolate_cycles and rec.shape[0] == 0 and p.eps_noise == 0.0
    n_events = 0
    # the plate's state at the bead's phase, known after a bounce (the impact's, which the next
    # flight's contact search may rotate, ``plate.contact``): NaN where it is not
    z0, vp0, turns = math.nan, math.nan, NO_TURNS if p.no_turns else 0
    while n_events < p.max_events:
        n_events += 1
        if n_events % CHECK_EVERY == 0 and control[0] != 0:
            return STATUS_INTERRUPTED, b
        by_event = ren.t_event < win.t_stop
        horizon = max((ren.t_event if by_event else win.t_stop) - elapsed(b), 0.0)
        step = advance(p, plate, b, tal, batch, horizon, z0, vp0, turns)
        if step.status != STATUS_OK:
            return step.status, step.bead
        landed = land(p, plate, step, ren)
        b = landed.bead
        if landed.status != STATUS_OK:
            return landed.status, b
        kind = landed.kind
        # only a bounce leaves the bead on the plate at a known state; whatever else moves it
        # (a stick, a release, a bead-bead event, the window's end) comes with another kind
        z0 = step.z if kind == KIND_COLLISION else math.nan
        vp0, turns = step.vp, NO_TURNS if p.no_turns else step.turns
        if kind != KIND_NONE:  # an event of the bead and the plate
            hist.n_kind += 1
            t = elapsed(b)
            if t >= p.t_window:
                if (kind != KIND_RELEASE and p.impact_stats > 0
                        and imp[impact_stats.S_N] < p.impact_stats):
                    impact_stats.add(imp, b.theta, step.vp, landed.v_in, b.v, kind == KIND_STICK)
                started, periods = in_window(p, plate, b, win, tal, hist, cyc, rel, batch, kind,
                                             t, min(win.t_stop, ren.t_event),
                                             (deterministic, can_jump))
                if periods > 0:
                    b = bead_with(b, n_per=b.n_per + periods)
                if started:
                    continue
            if record(rec, win, p, t, b, landed.v_in, kind):
                return STATUS_OK, b
        elif not by_event:  # the end of the window
            if adaptive:
                extended, b = extend_window(p, plate, b, win, batch)
                if extended:
                    continue
            return STATUS_OK, b
        else:  # a bead-bead event
            renewed, b = bead_event(p, plate, b, win, tal, hist, cyc, rel, ren, imp, rec,
                                    step.big_h)
            if renewed:  # within the budget, and up to the next look at control[0]
                last = min(p.max_events, (n_events // CHECK_EVERY + 1) * CHECK_EVERY - 1)
                made, b, ok = glide(p, plate, b, win, tal, ren, batch, rec, last - n_events)
                n_events += made
                if not ok:
                    b = take_off_here(p, plate, b)
    return STATUS_EVENT_BUDGET, b


@jit
def attractor_of(p, plate, b, tal, hist, rel):
    """(attractor, period, bounces, events) of the run's end (see ``attractors.classify``),
    with the sticking cycles that a repeated release found, and the runs with no collision."""
    attractor, period, bounces, n_ev = classify(
        b.stuck and plates.never_releases(plate, p.gamma), hist.theta, hist.t, hist.kind, hist.n,
        p.release_noise, p.eps_noise)
    if rel.cycle_events > 0 and attractor not in (ATTRACTOR_STUCK, ATTRACTOR_STICKING_CYCLE):
        attractor = ATTRACTOR_STICKING_CYCLE
        period = rel.cycle_periods
        n_ev = rel.cycle_events
        bounces = rel.cycle_bounces
    if (attractor == ATTRACTOR_CHAOTIC and tally.count(tal, WINDOW_ROW, TALLY_COLLISIONS) == 0
            and not b.stuck):
        attractor = ATTRACTOR_NO_COLLISION
    if attractor == ATTRACTOR_CHAOTIC:
        pattern_events, pattern_periods = release_pattern(rel.ring_ev, rel.ring_per, rel.n_ring)
        if pattern_events > 0:
            attractor = ATTRACTOR_STICKING_CYCLE
            period = pattern_periods
            n_ev = pattern_events
    return attractor, period, bounces, n_ev


@jit
def finish(p, plate, out, status, b, windows, tal, histories, releases, batch):
    """Write the run's observables into ``out`` (an OBSERVABLES record); the records as the
    run's arrays of one record each (see ``run_point``)."""
    win = windows[0]
    hist = histories[0]
    rel = releases[0]
    adaptive = p.n_batches_max > p.n_batches
    window = win.t_stop - p.t_window
    k = int(round(window / p.batch_len)) if adaptive else batch.shape[0]
    mean, sem = tally.batch_statistics(batch[:k], window, p.batch_len)
    attractor, period, bounces, n_ev = attractor_of(p, plate, b, tal, hist, rel)
    counts = tal[WINDOW_ROW]
    out.mean_H = mean
    out.sem_H = sem
    out.n_collisions = tally.count(tal, WINDOW_ROW, TALLY_COLLISIONS)
    out.n_bead_events = tally.count(tal, WINDOW_ROW, TALLY_RENEWALS)
    out.n_rejected_renewals = tally.count(tal, WINDOW_ROW, TALLY_REJECTED)
    out.stuck_fraction = counts[TALLY_STUCK] / window
    out.flight_fraction = counts[TALLY_FLIGHT] / window
    out.attractor = attractor
    out.period = period
    out.n_bounces = bounces
    out.status = status
    out.n_sticks = tally.count(tal, WINDOW_ROW, TALLY_STICKS)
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
def run_point(p, plate, out, rec, imp, control):
    """Simulate one bead (parameters ``p``, a PARAMS record) from elapsed time 0 and write its
    observables into ``out`` (an OBSERVABLES record), and the statistics of its first
    p.impact_stats collisions in the window into ``imp`` (``impact_stats``: a float64 array of
    impact_stats.N_SLOTS, zeros; untouched for 0). ``plate``: the run's plate, a
    ``plate.Sinusoid`` or a ``plate.Series`` (the loop is compiled once for each).

    * Averages are taken over a window that starts at p.t_window and is split into batches of
      p.batch_len. With p.n_batches_max = p.n_batches the window ends at p.t_end. Otherwise
      (adaptive length) the run ends at the first batch boundary past p.n_batches batches where
      the batch-means sem_H / mean_H is at most p.target_rel_se, or at p.n_batches_max batches.
      The rule depends on the run's own numbers only, never on the order of runs.
    * Bead-bead events (rate nu_c per plate period, i.e. nu_c / 2 pi per unit time) are a
      Poisson process drawn from p.seed's stream. So are the regularisations: each release is
      delayed by a phase uniform in [0, p.release_noise] and each impact uses a restitution
      coefficient uniform in eps +- p.eps_noise. A zero consumes no draw.
    * Sticking cycles and exact cycles are found as the run goes (``attractors``); with
      p.extrapolate_cycles an exact cycle's tally stands for the whole cycles that fit
      before the end.
    * Events (collisions, releases, accepted renewals) from elapsed time p.record_from on are
      written into ``rec`` (EVENT records) while it has room; with p.record_stop > 0 the run
      stops after that many recorded collisions. The loop ends after at most p.max_events
      events (status STATUS_EVENT_BUDGET), or when another thread sets control[0] (looked at
      every CHECK_EVERY events; status STATUS_INTERRUPTED).
    """
    # One array of one record each, handed to the functions below as arrays, which take the
    # record from it: a record taken from an array is a view that does not keep its array
    # alive, and numba frees an array after its last use. Taken here (``hist[0]`` as an
    # argument), the views of the last call that used an array pointed into freed memory while
    # that call ran, which a new allocation (this thread's or the other's, starting its next
    # run) could take: the history that ``finish`` classifies changed in 1 of 128 runs of one
    # job, from one run to the next (tests/sim/test_kernel.py, the records outlive their calls).
    win = np.zeros(1, dtype=WINDOW)
    hist = np.zeros(1, dtype=HISTORY)
    cyc = np.zeros(1, dtype=CYCLE)
    rel = np.zeros(1, dtype=RELEASES)
    ren = np.zeros(1, dtype=RENEWALS)
    batch = np.zeros(p.n_batches_max, dtype=np.float64)
    tal = win[0].tally  # a view into the record: no reference count (records.WINDOW)
    b = start(p, plate, win, ren)
    # the loop's arrays as views without a reference count (_jit.borrowed): ``batch`` is in
    # use below, after them; the others are the caller's
    status, b = events(p, plate, b, win, tal, hist, cyc, rel, ren, borrowed(batch),
                       borrowed(rec), borrowed(imp), borrowed(control))
    finish(p, plate, out, status, b, win, tal, hist, rel, batch)


# --------------------------------------------------------------------------------------------
# Entry points
# --------------------------------------------------------------------------------------------
@jit
def run_rows(params, out, imp, control, done, plate, rec):
    """The kernel's entry point: every run of ``params`` (PARAMS records) in turn, into
    ``out`` (OBSERVABLES records), the impact statistics of run i into imp[i] (runs x
    impact_stats.N_SLOTS, zeros), and ``done[i]`` set when run i has finished (progress).
    ``control``: int64 array, [0] the stop flag (see ``run_point``): a stop requested before a
    run starts marks it interrupted without running it. ``plate``: the plate that every run of
    ``params`` shares (``plate.Sinusoid``, ``plate.Series``). ``rec``: the event record (EVENT
    records) of a call with one run; empty for none (every run of a call with several).

    Each run seeds its own generator from its seed, so its numbers do not depend on the other
    rows of the call: ``api`` runs several threads, each calling this on one row at a time (the
    kernel releases the GIL), for the same numbers as one call. One entry point, not one per
    use: numba optimises and generates the machine code of the whole loop again for each
    compiled function that calls it (about 1.5 s each, per plate)."""
    for i in range(params.shape[0]):
        if control[0] != 0:
            out[i].status = STATUS_INTERRUPTED
            continue
        run_point(params[i], plate, out[i], rec, imp[i], control)
        if out[i].status != STATUS_INTERRUPTED:
            done[i] = 1
