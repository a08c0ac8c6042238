"""The steps of the event loop: move the bead to its next event, apply the event (an impact, a
stick, a release), a bead-bead renewal, and the end of a batch of an adaptive window.

Each step takes the run's parameters ``p`` and its ``plate`` (None for the sinusoid, see
``motion``), the bead as a ``records.Bead``, and returns the new bead; the colder state is in
the records it is given (``records``)."""

import math

from .._jit import jit_step
from .averages import accumulate, batch_statistics
from .flight import wrap_phase
from .motion import (
    contact,
    plate_state,
    restitution,
    safe_start,
    safe_start_from,
    time_to_release,
)
from .records import (
    KIND_COLLISION,
    KIND_LAW_RANGE,
    KIND_NONE,
    KIND_RELEASE,
    KIND_STICK,
    TWO_PI,
    TWO_PI_INSIDE,
    Bead,
)
from .renewal import renew, renew_series
from .rng import rng_uniform


@jit_step
def elapsed(b):
    """Elapsed time of the run (1/omega)."""
    return TWO_PI * b.n_per + b.frac


@jit_step
def take_off(p, plate, b):
    """A flight starts: where its contact search may begin (see ``flight.flight_start``)."""
    start = safe_start(p, plate, b.h, b.v, b.theta)
    return Bead(b.theta, b.h, b.v, b.stuck, b.n_per, b.frac, start, b.cut, b.stuck_left)


@jit_step
def take_off_from(p, plate, b, z, vp):
    """``take_off`` with the plate's position z and velocity vp at the bead's phase known."""
    return Bead(b.theta, b.h, b.v, b.stuck, b.n_per, b.frac,
                safe_start_from(p, plate, b.h, b.v, b.theta, z, vp), b.cut, b.stuck_left)


@jit_step
def time_on_plate(p, plate, theta, ren):
    """A bead sticks at phase theta: its time on the plate under a noisy release, drawn once
    (with a deterministic release it is recomputed where needed, ``motion.time_to_release``)."""
    if p.release_noise > 0.0:
        return time_to_release(p, plate, theta) + p.release_noise * rng_uniform(ren.rng)
    return math.inf


@jit_step
def advance(p, plate, b, win, cyc, batch, horizon):
    """Move the bead to its next event, or by ``horizon`` if none comes first, adding the
    integral of H_b on the way into the batches (and into the cycle being measured).

    Returns (s, kind, big_h, bead, z, vp): the time moved (-2.0: a search hit its bound), the
    KIND_* of the event that ends the step (KIND_NONE at the horizon), H_b of the flight (0 for
    a stuck bead), the bead moved along with the plate's phase and the clock (its height and
    velocity are for ``land`` to set), and for a collision the plate's position and velocity
    there, from the evaluation of the contact search that found it (NaN otherwise)."""
    t = elapsed(b)
    kind = KIND_NONE
    stuck_left = b.stuck_left
    z = math.nan
    vp = math.nan
    if b.stuck:
        big_h = 0.0
        s = time_to_release(p, plate, b.theta) if p.release_noise == 0.0 else stuck_left
        if s < 0.0:  # the series' release search hit its bound (never for the sinusoid)
            return -2.0, kind, big_h, b, z, vp
        if s <= horizon:
            kind = KIND_RELEASE
        else:
            s = horizon
        stuck_left -= s
        st, added = accumulate(batch, t, s, 0.0, True, b.theta, p, plate)
        win.stuck_time += st
        cyc.stuck += st
    else:
        big_h = 0.5 * p.gamma * b.v * b.v + b.h
        s, _, z, vp = contact(p, plate, b.h, b.v, b.theta, b.start, horizon)
        if s == -2.0:
            return s, kind, big_h, b, z, vp
        if s >= 0.0:
            kind = KIND_COLLISION
        else:
            s = horizon
        _, added = accumulate(batch, t, s, big_h, False, b.theta, p, plate)
    cyc.integral += added
    # the clock and the plate
    frac = b.frac + s
    n_per = b.n_per
    if not 0.0 < frac < TWO_PI_INSIDE:  # (inside, w below is 0 and frac unchanged: skip it)
        w = math.floor(frac / TWO_PI)
        n_per += int(w)
        frac -= TWO_PI * w
    theta = wrap_phase(b.theta + s)
    return s, kind, big_h, Bead(theta, b.h, b.v, b.stuck, n_per, frac, b.start, b.cut,
                                stuck_left), z, vp


@jit_step
def impact(p, plate, b, ren, s, v_in, h, vp):
    """A collision with the plate (Eq. 2) at the bead's phase, the plate at height h; a bounce
    after a flight shorter than the cutoff is a stick instead. Returns (kind, bead):
    KIND_COLLISION or KIND_STICK, or KIND_LAW_RANGE for an impact speed outside the range of
    the impact law (the bead then unchanged)."""
    e = restitution(p, vp - v_in)
    if e < 0.0:
        return KIND_LAW_RANGE, b
    if p.eps_noise > 0.0:
        e = min(max(e + p.eps_noise * (2.0 * rng_uniform(ren.rng) - 1.0), 0.0), 1.0)
    v = (1.0 + e) * vp - e * v_in
    if b.cut + s < p.cutoff:  # the whole flight, if a window boundary cut it
        left = time_on_plate(p, plate, b.theta, ren)
        return KIND_STICK, Bead(b.theta, h, vp, True, b.n_per, b.frac, b.start, b.cut,
                                left if p.release_noise > 0.0 else b.stuck_left)
    b = Bead(b.theta, h, v, False, b.n_per, b.frac, b.start, b.cut, b.stuck_left)
    return KIND_COLLISION, take_off_from(p, plate, b, h, vp)


@jit_step
def land(p, plate, b, ren, s, kind, z_hit, vp_hit):
    """The bead's state at the end of a step of length s that ended with ``kind``; z_hit and
    vp_hit: the plate's position and velocity at a collision (``advance``). Returns
    (kind, v_in, bead): the event (a collision may become a stick), the velocity before it,
    and the bead after it."""
    v_in = b.v - s / p.gamma
    if b.stuck:
        z, vp = plate_state(p, plate, b.theta)
        v_in = vp
        b = Bead(b.theta, z, vp, kind != KIND_RELEASE, b.n_per, b.frac, b.start, b.cut,
                 b.stuck_left)
        if kind == KIND_RELEASE:
            b = take_off_from(p, plate, b, z, vp)
    elif kind == KIND_COLLISION:
        kind, b = impact(p, plate, b, ren, s, v_in, z_hit, vp_hit)
    else:
        b = Bead(b.theta, b.h + (b.v - 0.5 * s / p.gamma) * s, v_in, False, b.n_per, b.frac,
                 b.start, b.cut, b.stuck_left)
    # flight time since the bead left the plate (by a bounce or a release), which the sticking
    # cutoff is on: window boundaries and bead-bead renewals cut a flight without ending it
    # (a renewal is not a bounce; resetting here made every collision within the cutoff of
    # a renewal a stick, ~1.6 % of them at nu_c = 1000)
    cut = b.cut + s if (kind < 0 and not b.stuck) else 0.0
    return kind, v_in, Bead(b.theta, b.h, b.v, b.stuck, b.n_per, b.frac, b.start, cut,
                            b.stuck_left)


@jit_step
def extend_window(p, plate, b, win, batch):
    """At the end of the window of an adaptive run: one batch more if the standard error is
    still above its target (and the longest window is not reached). Returns (extended,
    bead)."""
    if win.t_stop >= p.t_end:
        return False, b
    k = int(round((win.t_stop - p.t_window) / p.batch_len))
    mean, sem = batch_statistics(batch[:k], win.t_stop - p.t_window, p.batch_len)
    if abs(sem) <= p.target_rel_se * abs(mean):
        return False, b
    win.t_stop = p.t_window + (k + 1) * p.batch_len
    # the flight goes on from where the window cut it: search from there
    return True, (b if b.stuck else take_off(p, plate, b))


@jit_step
def renewal(p, plate, b, win, ren, big_h):
    """A bead-bead event: the same energy, a new phase and velocity (``renewal.renew``), and
    the time of the next one. Returns (renewed, bead)."""
    if b.stuck:
        big_h = 0.5 * p.gamma * b.v * b.v + b.h
    if plate is None:
        th, hh, vv, ok = renew(big_h, p.gamma, b.theta, b.h, b.v, ren.rng)
    else:
        th, hh, vv, ok = renew_series(big_h, p.gamma, b.theta, b.h, b.v, ren.rng, plate,
                                      p.n_harmonics, p.plate_crest)
    if ren.t_event >= p.t_window:
        win.n_bead += 1
        if not ok:
            win.n_rej += 1
    if ok and plate is None:
        # renew accepted it above the plate by GAP_TOL: flight_start's first case, start 0
        b = Bead(th, hh, vv, False, b.n_per, b.frac, 0.0, b.cut, b.stuck_left)
    else:
        if ok:
            b = Bead(th, hh, vv, False, b.n_per, b.frac, b.start, b.cut, b.stuck_left)
        if not b.stuck:
            b = take_off(p, plate, b)
    ren.t_event -= math.log(1.0 - rng_uniform(ren.rng)) / ren.rate
    return ok, b
