"""What a run ended on, from its last events: a periodic orbit, a sticking cycle, stuck for good
or chaotic (``classify``), and the two tests a sticking cycle is found by under a deterministic
and a noisy release (``seen_release``, ``release_pattern``)."""

import numpy as np

from .._jit import jit
from .records import (
    ATTRACTOR_CHAOTIC,
    ATTRACTOR_PERIODIC,
    ATTRACTOR_STICKING_CYCLE,
    ATTRACTOR_STUCK,
    KIND_RELEASE,
    KIND_STICK,
    N_PATTERN,
    NOISE_TOL_FACTOR,
    PERIOD_TOL,
    TWO_PI,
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
def classify(stuck_for_good, hist_theta, hist_t, hist_kind, n_hist, release_noise, eps_noise):
    """(attractor, period, bounces, events) of the end of a run from its recorded events: stuck
    for good (``stuck_for_good``: stuck where the plate never lets go, Gamma <= 1 on the
    sinusoid), a sticking cycle or a periodic orbit (the events repeat, see
    ``detect_period``; a cycle that holds a stick is a sticking cycle), or chaotic.

    A regularisation that acts on the recorded events (``eps_noise`` always, ``release_noise``
    where they hold a release) widens the tolerance of a repeat to NOISE_TOL_FACTOR times its
    size: a stable orbit perturbed by the noise repeats to within it."""
    if stuck_for_good:
        return ATTRACTOR_STUCK, 0, 0, 0
    tol = PERIOD_TOL
    noisy = eps_noise > 0.0  # impact noise acts at every event, release noise at releases
    if release_noise > 0.0:
        for j in range(min(n_hist, hist_theta.shape[0])):
            if hist_kind[j] == KIND_RELEASE:
                noisy = True
                break
    if noisy:
        tol = max(PERIOD_TOL, NOISE_TOL_FACTOR * (release_noise + eps_noise))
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
