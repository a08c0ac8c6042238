"""The steps of the event loop, each on the records of ``records``: move the bead to its next
event, apply the event (an impact, a stick, a release), a bead-bead renewal, and the end of a
batch of an adaptive window."""

import math

from .._jit import jit
from .averages import accumulate, batch_statistics
from .flight import first_contact, flight_start, release_delay, wrap_phase
from .records import (
    KIND_COLLISION,
    KIND_NONE,
    KIND_RELEASE,
    KIND_STICK,
    TWO_PI,
)
from .renewal import renew
from .rng import rng_uniform


@jit
def elapsed(bead):
    """Elapsed time of the run (1/omega)."""
    return TWO_PI * bead.n_per + bead.frac


@jit
def take_off(p, bead):
    """A flight starts: where its contact search may begin (see ``flight.flight_start``)."""
    bead.start = flight_start(p.gamma, bead.h, bead.v, bead.theta)


@jit
def noisy_release(p, bead, ren):
    """A bead that sticks under a noisy release: its time on the plate, drawn once."""
    if p.release_noise > 0.0:
        bead.stuck_left = release_delay(p.gamma, bead.theta) + p.release_noise * rng_uniform(
            ren.rng
        )


@jit
def advance(p, bead, win, cyc, batch, horizon):
    """Move the bead to its next event, or by ``horizon`` if none comes first, adding the
    integral of H_b on the way into the batches (and into the cycle being measured).

    Returns (s, kind, big_h): the time moved (-2.0: a contact search hit its bound), the
    KIND_* of the event that ends the step (KIND_NONE at the horizon), and H_b of the flight
    (0 for a stuck bead)."""
    t = elapsed(bead)
    kind = KIND_NONE
    if bead.stuck:
        big_h = 0.0
        s = release_delay(p.gamma, bead.theta) if p.release_noise == 0.0 else bead.stuck_left
        if s <= horizon:
            kind = KIND_RELEASE
        else:
            s = horizon
        bead.stuck_left -= s
        st, added = accumulate(batch, t, s, 0.0, True, bead.theta, p.gamma, p.t_window,
                               p.batch_len)
        win.stuck_time += st
        cyc.stuck += st
    else:
        big_h = 0.5 * p.gamma * bead.v * bead.v + bead.h
        s, _ = first_contact(p.gamma, bead.h, bead.v, bead.theta, bead.start, horizon)
        if s == -2.0:
            return s, kind, big_h
        if s >= 0.0:
            kind = KIND_COLLISION
        else:
            s = horizon
        _, added = accumulate(batch, t, s, big_h, False, bead.theta, p.gamma, p.t_window,
                              p.batch_len)
    cyc.integral += added
    # the clock and the plate
    bead.frac += s
    w = math.floor(bead.frac / TWO_PI)
    bead.n_per += int(w)
    bead.frac -= TWO_PI * w
    bead.theta = wrap_phase(bead.theta + s)
    return s, kind, big_h


@jit
def impact(p, bead, ren, s, v_in, vp):
    """A collision with the plate (Eq. 2); a bounce after a flight shorter than the cutoff is a
    stick instead. Returns KIND_COLLISION or KIND_STICK."""
    bead.h = math.cos(bead.theta)
    e = p.eps
    if p.eps_noise > 0.0:
        e = min(max(p.eps + p.eps_noise * (2.0 * rng_uniform(ren.rng) - 1.0), 0.0), 1.0)
    bead.v = (1.0 + e) * vp - e * v_in
    if bead.cut + s < p.cutoff:  # the whole flight, if a window boundary cut it
        bead.stuck = True
        bead.v = vp
        noisy_release(p, bead, ren)
        return KIND_STICK
    take_off(p, bead)
    return KIND_COLLISION


@jit
def land(p, bead, ren, s, kind):
    """The bead's state at the end of a step of length s that ended with ``kind``. Returns
    (kind, v_in): the event (a collision may become a stick) and the velocity before it."""
    v_in = bead.v - s / p.gamma
    vp = -math.sin(bead.theta)
    if bead.stuck:
        bead.h = math.cos(bead.theta)
        bead.v = vp
        v_in = vp
        if kind == KIND_RELEASE:
            bead.stuck = False
            take_off(p, bead)
    elif kind == KIND_COLLISION:
        kind = impact(p, bead, ren, s, v_in, vp)
    else:
        bead.h = bead.h + (bead.v - 0.5 * s / p.gamma) * s
        bead.v = v_in
    # flight time since the bead left the plate (by a bounce or a release), which the sticking
    # cutoff is on: window boundaries and bead-bead renewals cut a flight without ending it
    # (a renewal is not a bounce; resetting here made every collision within the cutoff of
    # a renewal a stick, ~1.6 % of them at nu_c = 1000)
    bead.cut = bead.cut + s if (kind < 0 and not bead.stuck) else 0.0
    return kind, v_in


@jit
def extend_window(p, bead, win, batch):
    """At the end of the window of an adaptive run: one batch more if the standard error is
    still above its target (and the longest window is not reached). Returns whether it was
    extended."""
    if win.t_stop >= p.t_end:
        return False
    k = int(round((win.t_stop - p.t_window) / p.batch_len))
    mean, sem = batch_statistics(batch[:k], win.t_stop - p.t_window, p.batch_len)
    if abs(sem) <= p.target_rel_se * abs(mean):
        return False
    win.t_stop = p.t_window + (k + 1) * p.batch_len
    # the flight goes on from where the window cut it: search from there
    if not bead.stuck:
        take_off(p, bead)
    return True


@jit
def renewal(p, bead, win, ren, big_h):
    """A bead-bead event: the same energy, a new phase and velocity (``renewal.renew``), and
    the time of the next one. Returns whether the bead's state was renewed."""
    if bead.stuck:
        big_h = 0.5 * p.gamma * bead.v * bead.v + bead.h
    th, hh, vv, ok = renew(big_h, p.gamma, bead.theta, bead.h, bead.v, ren.rng)
    if ren.t_event >= p.t_window:
        win.n_bead += 1
        if not ok:
            win.n_rej += 1
    if ok:
        bead.theta, bead.h, bead.v = th, hh, vv
        bead.stuck = False
    if not bead.stuck:
        take_off(p, bead)
    ren.t_event -= math.log(1.0 - rng_uniform(ren.rng)) / ren.rate
    return ok
