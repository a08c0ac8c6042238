"""Jitted kernels of the event-driven bead simulation (plain arrays and scalars only).

Dimensionless units, as in the paper: lengths in units of the vibration amplitude A, times in
units of 1/omega. The plate is at z(t) = cos(t + phi) and moves with velocity -sin(t + phi)
(the paper prints "-cos", a misprint: the velocity is the derivative of the position it gives).
The bead flies on h(t) = h_n + v_n (t - tau_n) - (t - tau_n)**2 / (2 Gamma)  (Eq. 1) and bounces
with v_n = (1 + eps) v_p - eps v  (Eq. 2). Its dimensionless energy is H_b = Gamma v**2 / 2 + h.

The public wrappers with input checks and docstrings for users are in ``simulate.py``; the
kernels here assume valid input.

The plate phase ``theta = t + phi`` is kept reduced to [0, 2 pi) and the elapsed time as a whole
number of plate periods plus a reduced remainder, so that neither loses precision over 10**7
periods (cos(6e7 + s) would carry an absolute phase error of ~1e-8).
"""

import math

import numpy as np
from numba import prange

from .._jit import jit, jit_parallel

TWO_PI = 2.0 * math.pi

# Event kinds written into the trajectory record and the attractor history.
KIND_COLLISION = 0
KIND_STICK = 1  # a collision after which the bead sticks (flight shorter than the cutoff)
KIND_RELEASE = 2  # a stuck bead leaves the plate

# Attractor codes of the observables.
ATTRACTOR_CHAOTIC = 0  # no period found among the recorded events (chaotic, or longer period)
ATTRACTOR_PERIODIC = 1
ATTRACTOR_STUCK = 2  # stuck on the plate for good (Gamma <= 1)
ATTRACTOR_STICKING_CYCLE = 3  # an orbit that repeats through a stick and a release
ATTRACTOR_NO_COLLISION = 4  # no collision in the window: the bead never came down

# Status codes.
STATUS_OK = 0
STATUS_EVENT_BUDGET = 1  # the run hit its bound on events before reaching its end time
STATUS_ROOT_BUDGET = 2  # one root search hit its bound on iterations
STATUS_INTERRUPTED = 3  # the caller asked the run to stop (control[0] != 0)

CHECK_EVERY = 1 << 15
"""Events between two looks at the stop flag (~10 ms of work)."""

MAX_ROOT_ITER = 100_000
"""Bound on the steps of one root search (a grazing approach needs ~log steps, never this)."""
MAX_RENEWAL_TRIES = 1000
"""Bound on rejection draws of one bead-bead renewal (see ``renew``)."""
HIST_LEN = 1024
"""Events kept to classify the attractor (periods of up to HIST_LEN // 2 events are found)."""
PERIOD_TOL = 1e-6
"""Phase and time tolerance (radians) for two events to count as the same point of an orbit."""
EXACT_TOL = 1e-12
"""Phase tolerance (radians) for an orbit to count as converged onto an exact cycle, whose
average may then be extrapolated (see ``run_point``)."""
NOISE_TOL_FACTOR = 10.0
"""With a regularisation of size x, events repeat (a perturbed stable orbit) if they agree to
NOISE_TOL_FACTOR * x (radians)."""
N_PATTERN = 16
"""Release intervals compared to recognise a sticking cycle under a noisy release."""
N_RELEASES = 64
"""Release states kept to recognise a sticking cycle (a release state seen before)."""

# --------------------------------------------------------------------------------------------
# What crosses the kernel boundary: named records. A new observable is one field of
# OBSERVABLES, written once in ``run_point``; the wrappers and the tables take it by name.
# --------------------------------------------------------------------------------------------
PARAMS = np.dtype(
    [
        ("gamma", np.float64),  # Gamma = A omega^2 / g
        ("eps", np.float64),  # restitution coefficient (Eq. 2)
        ("nu_c", np.float64),  # bead-bead events per plate period
        ("cutoff", np.float64),  # sticking cutoff on the time between two bounces (1/omega)
        ("t_window", np.float64),  # start of the averaging window (elapsed time, 1/omega)
        ("t_end", np.float64),  # end of the run
        ("phase0", np.float64),  # initial plate phase t + phi
        ("h0", np.float64),  # initial height (A)
        ("v0", np.float64),  # initial velocity (A omega)
        ("stuck0", np.bool_),  # the bead starts resting on the plate
        ("seed", np.uint64),  # seed of the run's random stream (bead-bead events)
        ("max_events", np.int64),  # bound on the events of the run
        ("n_batches", np.int64),  # batches of the window before the run may stop
        ("n_batches_max", np.int64),  # batches of the longest window (= n_batches: fixed length)
        ("batch_len", np.float64),  # length of one batch (1/omega)
        ("target_rel_se", np.float64),  # > 0: stop once sem_H / mean_H is below it
        ("release_noise", np.float64),  # each release delayed by U[0, release_noise] (radians)
        ("eps_noise", np.float64),  # each impact uses eps + U[-eps_noise, eps_noise]
        ("extrapolate_cycles", np.bool_),  # an exact cycle may end the run early (see run_point)
        ("record_stop", np.int64),  # > 0: stop after that many recorded collisions
    ]
)
"""One run's parameters (a row of the parameter table)."""

OBSERVABLES = np.dtype(
    [
        ("mean_H", np.float64),  # time average of H_b over the window
        ("sem_H", np.float64),  # its batch-means standard error
        ("n_collisions", np.int64),  # bead-plate collisions in the window
        ("n_bead_events", np.int64),  # bead-bead events in the window
        ("n_rejected_renewals", np.int64),  # of those, renewals that found no state above the plate
        ("stuck_fraction", np.float64),  # share of the window spent stuck on the plate
        ("attractor", np.int64),  # ATTRACTOR_* code
        ("period", np.int64),  # plate periods of the orbit (periodic runs), else 0
        ("n_bounces", np.int64),  # collisions per orbit period (periodic runs), else 0
        ("status", np.int64),  # STATUS_* code
        ("n_sticks", np.int64),  # times the bead stuck on the plate in the window
        ("cycle_events", np.float64),  # events of one sticking cycle, NaN without one
        ("cycle_periods", np.float64),  # plate periods of one sticking cycle, NaN without one
        ("periods_averaged", np.float64),  # length of the window (plate periods)
        ("periods_extrapolated", np.float64),  # of those, covered by an exact cycle's average
        ("final_phase", np.float64),  # final state: plate phase, height, velocity, stuck
        ("final_h", np.float64),
        ("final_v", np.float64),
        ("final_stuck", np.bool_),
        ("final_time", np.float64),  # elapsed time at the end of the run (1/omega)
        ("n_recorded", np.int64),  # events written into the event record
    ]
)
"""One run's results (a row of the output table)."""

INTERNAL_FIELDS = ("final_time", "n_recorded")
"""Fields of OBSERVABLES that the wrappers use but do not put in the tables of runs."""

EVENT = np.dtype(
    [
        ("time", np.float64),  # elapsed time of the event (1/omega)
        ("phase", np.float64),  # plate phase, reduced to [0, 2 pi)
        ("v_before", np.float64),  # bead velocity just before ...
        ("v_after", np.float64),  # ... and just after the event
        ("kind", np.int64),  # KIND_* code
    ]
)
"""One event of a recorded trajectory."""


# --------------------------------------------------------------------------------------------
# Random numbers: xoshiro256** seeded through splitmix64, so that a 64-bit seed fixes the stream
# on every platform and in every thread (numba's own np.random state is per thread).
# --------------------------------------------------------------------------------------------
@jit
def rng_init(seed, state):
    """Fill the 4-word xoshiro256** ``state`` from a 64-bit ``seed`` with splitmix64."""
    x = np.uint64(seed)
    for i in range(4):
        x = x + np.uint64(0x9E3779B97F4A7C15)
        z = x
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        state[i] = z ^ (z >> np.uint64(31))


@jit
def _rotl(x, k):
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@jit
def rng_uniform(state):
    """Next double, uniform in [0, 1), 53 random bits."""
    result = _rotl(state[1] * np.uint64(5), 7) * np.uint64(9)
    t = state[1] << np.uint64(17)
    state[2] ^= state[0]
    state[3] ^= state[1]
    state[1] ^= state[2]
    state[0] ^= state[3]
    state[2] ^= t
    state[3] = _rotl(state[3], 45)
    return float(result >> np.uint64(11)) * (1.0 / 9007199254740992.0)


# --------------------------------------------------------------------------------------------
# Geometry of one flight
# --------------------------------------------------------------------------------------------
@jit
def wrap_phase(theta):
    """Reduce a phase to [0, 2 pi)."""
    r = theta - TWO_PI * math.floor(theta / TWO_PI)
    if r >= TWO_PI:  # rounding of the line above for theta just below a multiple of 2 pi
        r -= TWO_PI
    return r


@jit
def first_contact(gamma, h, v, theta, s, s_max):
    """First root in [s, s_max] of the gap f(u) = h + v u - u^2/(2 Gamma) - cos(theta + u).

    The caller guarantees f > 0 on (0, s) (for a flight that starts on the plate it makes the
    first step itself, see ``flight_start``). Two exact moves, never a fixed-step scan:

    * while the bead is above the plate's crest (h(u) > 1 >= z) no contact is possible; the
      search jumps to the time the parabola comes down through 1 (a quadratic, solved exactly);
    * elsewhere, |f''| <= M = 1 + 1/Gamma gives f(u + d) >= f(u) + f'(u) d - M d^2 / 2, whose
      positive root d is a step over which f stays positive: no root can be skipped. The steps
      converge quadratically onto a simple root and geometrically past a near-grazing minimum.

    Guarantee: every u that the search steps over has f(u) > 0 by the bound above, up to the
    rounding of f itself; a root is reported where f <= tol with tol = 1e-12 plus 1e-15 times
    the size of the terms of f (a contact within ~1e-12 A counts as a collision).

    Returns
    -------
    (root, n_steps): root in [s, s_max], or -1.0 if f > 0 on all of [s, s_max], or -2.0 if the
    step bound MAX_ROOT_ITER was hit.
    """
    inv_g = 1.0 / gamma
    m = 1.0 + inv_g
    # Interval (s_lo, s_hi) where the bead is above the crest: h + v u - u^2/(2G) > 1.
    disc = v * v + 2.0 * (h - 1.0) * inv_g
    s_lo = math.inf
    s_hi = -math.inf
    if disc > 0.0:
        r = math.sqrt(disc)
        s_lo = gamma * (v - r)
        s_hi = gamma * (v + r)
    for it in range(MAX_ROOT_ITER):
        if s > s_lo and s < s_hi:
            s = s_hi
        if s > s_max:
            return -1.0, it
        hb = h + v * s - 0.5 * s * s * inv_g
        f = hb - math.cos(theta + s)
        tol = 1e-12 + 1e-15 * (abs(h) + abs(v * s) + 0.5 * s * s * inv_g)
        if f <= tol:
            return s, it
        fp = v - s * inv_g + math.sin(theta + s)
        root = math.sqrt(fp * fp + 2.0 * m * f)
        if fp > 0.0:
            s += (fp + root) / m
        else:
            s += 2.0 * f / (root - fp)
    return -2.0, MAX_ROOT_ITER


@jit
def flight_start(gamma, h, v, theta):
    """First safe time of a flight that starts at u = 0 in state (h, v), plate phase theta.

    * Bead above the plate (f(0) > 0): 0, the search may start there.
    * Bead on the plate moving away from it (f(0) = 0, f'(0) > 0, just after a bounce): the
      bound of ``first_contact`` gives f > 0 on (0, 2 f'(0) / M).
    * Bead on the plate moving with it (just released, f = f' = 0): f'' = cos(theta + u) - 1/G
      stays positive until cos comes down through 1/Gamma, so f > 0 until then.
    * Bead on the plate moving into it: 0, the search reports a contact at once.
    """
    f0 = h - math.cos(theta)
    if f0 > 1e-12:
        return 0.0
    fp0 = v + math.sin(theta)
    if fp0 > 1e-13:
        return 2.0 * fp0 / (1.0 + 1.0 / gamma)
    if fp0 >= -1e-13 and gamma > 1.0 and math.cos(theta) * gamma >= 1.0 - 1e-12:
        a = math.acos(1.0 / gamma)
        return wrap_phase(a - theta)
    return 0.0


@jit
def release_delay(gamma, theta):
    """Time a bead stuck at phase theta stays on the plate: until Gamma cos(theta) = 1 with cos
    increasing (the plate's downward acceleration then exceeds g). Infinite for Gamma <= 1."""
    if gamma <= 1.0:
        return math.inf
    inv_g = 1.0 / gamma
    if math.cos(theta) >= inv_g:
        return 0.0
    return wrap_phase(TWO_PI - math.acos(inv_g) - theta)


@jit
def stuck_integral(gamma, theta, s):
    """Exact integral of H_b = Gamma sin^2/2 + cos over the plate phase from theta to theta + s
    (a stuck bead moves with the plate: h = cos, v = -sin)."""
    t1 = theta + s
    return (
        0.25 * gamma * s
        - 0.125 * gamma * (math.sin(2.0 * t1) - math.sin(2.0 * theta))
        + math.sin(t1)
        - math.sin(theta)
    )


@jit
def renew(big_h, gamma, theta, h, v, rng):
    """Bead-bead collision: keep the energy H_b, draw the plate phase and the bead velocity.

    The phase is uniform in [0, 2 pi) and v uniform in [-sqrt(2 H_b / Gamma), +sqrt(2 H_b / G)]
    (the paper prints the left bound as -sqrt(2 H_b)/Gamma, a misprint: the two bounds must be
    opposite for the height h = H_b - Gamma v^2 / 2 to stay real on both sides). A draw that puts
    the bead below the plate (h < cos(phase)) is rejected and drawn again: this keeps the paper's
    distribution, conditioned on a physical state, and keeps H_b exactly. For H_b < 0 (a slow
    bead near the plate's trough) the paper's interval is empty; the velocity is then drawn in
    [-sqrt(2 (H_b + 1) / Gamma), +...], the widest interval whose heights stay above -1.

    Returns (theta, h, v, accepted); after MAX_RENEWAL_TRIES rejections the state is returned
    unchanged with accepted = False (counted by the caller).
    """
    e = big_h if big_h >= 0.0 else big_h + 1.0
    vmax = math.sqrt(2.0 * max(e, 0.0) / gamma)
    for _ in range(MAX_RENEWAL_TRIES):
        th = TWO_PI * rng_uniform(rng)
        vv = vmax * (2.0 * rng_uniform(rng) - 1.0)
        hh = big_h - 0.5 * gamma * vv * vv
        if hh - math.cos(th) > 1e-12:
            return th, hh, vv, True
    return theta, h, v, False


# --------------------------------------------------------------------------------------------
# Time averages over batches
# --------------------------------------------------------------------------------------------
@jit
def accumulate(batch, t_a, s, big_h, stuck, theta_a, gamma, t_w, batch_len):
    """Add the integral of H_b over the elapsed-time interval [t_a, t_a + s], clipped to the
    averaging window [t_w, t_w + len(batch) * batch_len], into the batches it overlaps.

    In flight H_b is the constant ``big_h``; a stuck bead's H_b follows the plate phase, which
    is ``theta_a`` at t_a, and is integrated exactly. Returns (stuck time inside the window,
    integral added).
    """
    nb = batch.shape[0]
    t_end = t_w + nb * batch_len
    lo = max(t_a, t_w)
    hi = min(t_a + s, t_end)
    if hi <= lo:
        return 0.0, 0.0
    k = min(int((lo - t_w) / batch_len), nb - 1)
    x = lo
    added = 0.0
    for _ in range(nb + 1):
        y = min(hi, t_w + (k + 1) * batch_len) if k < nb - 1 else hi
        if y > x:
            if stuck:
                d = stuck_integral(gamma, theta_a + (x - t_a), y - x)
            else:
                d = big_h * (y - x)
            batch[k] += d
            added += d
        x = y
        if x >= hi or k >= nb - 1:
            break
        k += 1
    return ((hi - lo) if stuck else 0.0), added


@jit
def _detect_period(hist_theta, hist_t, hist_kind, count, tol=PERIOD_TOL):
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


# --------------------------------------------------------------------------------------------
# The steps of one run
# --------------------------------------------------------------------------------------------
@jit
def _record_event(rec, n_rec, t, theta, v_in, v_out, kind):
    """Write one event into the record if it has room; return the new count."""
    if n_rec < rec.shape[0]:
        rec[n_rec].time = t
        rec[n_rec].phase = theta
        rec[n_rec].v_before = v_in
        rec[n_rec].v_after = v_out
        rec[n_rec].kind = kind
        return n_rec + 1
    return n_rec


@jit
def _batch_statistics(batch, window, batch_len):
    """Mean of H_b over the window and its batch-means standard error (NaN for one batch)."""
    n_batches = batch.shape[0]
    total = 0.0
    for k in range(n_batches):
        total += batch[k]
    mean = total / window
    var = 0.0
    for k in range(n_batches):
        d = batch[k] / batch_len - mean
        var += d * d
    sem = math.sqrt(var / (n_batches - 1) / n_batches) if n_batches > 1 else math.nan
    return mean, sem


@jit
def _classify(stuck, gamma, hist_theta, hist_t, hist_kind, n_hist, release_noise, eps_noise):
    """(attractor, period, bounces, events) of the end of a run from its recorded events: stuck
    for good (Gamma <= 1), a sticking cycle or a periodic orbit (the events repeat, see
    ``_detect_period``; a cycle that holds a stick is a sticking cycle), or chaotic.

    A regularisation that acts on the recorded events (``eps_noise`` always, ``release_noise``
    where they hold a release) widens the tolerance of a repeat to NOISE_TOL_FACTOR times its
    size: a stable orbit perturbed by the noise repeats to within it."""
    if stuck and gamma <= 1.0:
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
    p, q, bounces = _detect_period(hist_theta, hist_t, hist_kind, n_hist, tol)
    if p == 0:
        return ATTRACTOR_CHAOTIC, 0, 0, 0
    n = min(n_hist, hist_theta.shape[0])
    for j in range(n - p, n):
        if hist_kind[(n_hist - n + j) % hist_theta.shape[0]] == KIND_STICK:
            return ATTRACTOR_STICKING_CYCLE, q, bounces, p
    return ATTRACTOR_PERIODIC, q, bounces, p


@jit
def _release_pattern(ring_ev, ring_per, n_rel):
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
def _seen_release(rel_theta, n_rel, theta):
    """Index of a recorded release at exactly the phase theta (the state of a released bead is
    a function of its phase: h = cos, v = -sin), or -1."""
    for j in range(min(n_rel, rel_theta.shape[0])):
        if rel_theta[j] == theta:
            return j
    return -1


# --------------------------------------------------------------------------------------------
# One run
# --------------------------------------------------------------------------------------------
@jit
def run_point(p, out, rec, control):
    """Simulate one bead (parameters ``p``, a PARAMS record) from elapsed time 0 and write its
    observables into ``out`` (an OBSERVABLES record).

    * Averages are taken over a window that starts at p.t_window and is split into batches of
      p.batch_len. With p.n_batches_max = p.n_batches the window ends at p.t_end. Otherwise
      (adaptive length) the run ends at the first batch boundary past p.n_batches batches where
      the batch-means sem_H / mean_H is at most p.target_rel_se, or at p.n_batches_max batches.
      The rule depends on the run's own numbers only, never on the order of runs.
    * Bead-bead events (rate nu_c per plate period, i.e. nu_c / 2 pi per unit time) are a
      Poisson process drawn from p.seed's stream. So are the regularisations: each release is
      delayed by a phase uniform in [0, p.release_noise] and each impact uses a restitution
      coefficient uniform in eps +- p.eps_noise. A zero consumes no draw.
    * Sticking cycles: with a deterministic release every stick leads to the same release
      state, so a run that sticks repeats itself. A release at a phase seen before, bit for
      bit, is such a cycle (of any length); so is a repeat of the recorded events (see
      ``_classify``).
    * Early stop: with p.extrapolate_cycles, once the events repeat to EXACT_TOL (or a release
      repeats bit for bit), one more cycle is simulated to measure its integral of H_b, stuck
      time and collisions, and the whole cycles that fit before the end (or the next bead-bead
      event) are added from it; the last ones are simulated. mean_H agrees with running to the
      end to ~1e-13 relative.
    * Events (collisions, releases) are written into ``rec`` (EVENT records) while it has
      room; with p.record_stop > 0 the run stops after that many recorded collisions. The loop
      ends after at most p.max_events events (status STATUS_EVENT_BUDGET), or when another
      thread sets control[0] (looked at every CHECK_EVERY events; status STATUS_INTERRUPTED).
    """
    gamma = p.gamma
    eps = p.eps
    cutoff = p.cutoff
    t_w = p.t_window
    t_end = p.t_end
    release_noise = p.release_noise
    eps_noise = p.eps_noise
    rng = np.empty(4, dtype=np.uint64)
    rng_init(p.seed, rng)
    batch = np.zeros(p.n_batches_max, dtype=np.float64)
    batch_len = p.batch_len
    adaptive = p.n_batches_max > p.n_batches
    t_stop = t_w + p.n_batches * batch_len if adaptive else t_end
    hist_theta = np.empty(HIST_LEN, dtype=np.float64)
    hist_t = np.empty(HIST_LEN, dtype=np.float64)
    hist_kind = np.empty(HIST_LEN, dtype=np.int64)
    rel_theta = np.empty(N_RELEASES, dtype=np.float64)
    rel_t = np.empty(N_RELEASES, dtype=np.float64)
    rel_ev = np.empty(N_RELEASES, dtype=np.int64)
    rel_coll = np.empty(N_RELEASES, dtype=np.int64)
    ring_ev = np.empty(N_PATTERN + 1, dtype=np.int64)  # events and periods at each release
    ring_per = np.empty(N_PATTERN + 1, dtype=np.int64)
    n_ring = 0
    n_rel = 0
    # without draws between two bead-bead events a repeated state means a repeated future
    deterministic = release_noise == 0.0 and eps_noise == 0.0
    can_jump = p.extrapolate_cycles and rec.shape[0] == 0 and eps_noise == 0.0
    # cycle measurement: 0 idle, 1 measuring one cycle, 2 done
    cyc_mode = 0
    cyc_p = 0
    cyc_q = 0
    cyc_left = 0
    cyc_int = 0.0
    cyc_stuck = 0.0
    cyc_coll = 0
    cyc_sticks = 0
    cyc_theta = 0.0
    release_cycle_events = 0
    release_cycle_periods = 0
    release_cycle_bounces = 0
    extrapolated = 0.0
    rate = p.nu_c / TWO_PI
    theta = wrap_phase(p.phase0)
    h = p.h0
    v = p.v0
    stuck = p.stuck0
    n_per = 0  # elapsed time = TWO_PI * n_per + frac
    frac = 0.0
    t_event = math.inf if rate <= 0.0 else -math.log(1.0 - rng_uniform(rng)) / rate
    stuck_left = math.inf
    if stuck and release_noise > 0.0:
        stuck_left = release_delay(gamma, theta) + release_noise * rng_uniform(rng)
    n_coll = 0
    n_bead = 0
    n_rej = 0
    n_sticks = 0
    n_hist = 0
    n_kind = 0  # events (collisions, sticks, releases) so far
    n_rec = 0
    n_rec_coll = 0
    stuck_time = 0.0
    status = STATUS_EVENT_BUDGET
    n_events = 0
    start = 0.0 if stuck else flight_start(gamma, h, v, theta)
    cut = 0.0
    while n_events < p.max_events:
        n_events += 1
        if n_events % CHECK_EVERY == 0 and control[0] != 0:
            status = STATUS_INTERRUPTED
            break
        t = TWO_PI * n_per + frac
        by_event = t_event < t_stop
        horizon = max((t_event if by_event else t_stop) - t, 0.0)
        kind = -1
        if stuck:
            big_h = 0.0
            s = release_delay(gamma, theta) if release_noise == 0.0 else stuck_left
            if s <= horizon:
                kind = KIND_RELEASE
            else:
                s = horizon
            stuck_left -= s
            st, added = accumulate(batch, t, s, 0.0, True, theta, gamma, t_w, batch_len)
            stuck_time += st
            cyc_stuck += st
        else:
            big_h = 0.5 * gamma * v * v + h
            s, _ = first_contact(gamma, h, v, theta, start, horizon)
            if s == -2.0:
                status = STATUS_ROOT_BUDGET
                break
            if s >= 0.0:
                kind = KIND_COLLISION
            else:
                s = horizon
            _, added = accumulate(batch, t, s, big_h, False, theta, gamma, t_w, batch_len)
        cyc_int += added
        # advance the clock and the plate by s
        frac += s
        w = math.floor(frac / TWO_PI)
        n_per += int(w)
        frac -= TWO_PI * w
        theta = wrap_phase(theta + s)
        t = TWO_PI * n_per + frac
        v_in = v - s / gamma
        vp = -math.sin(theta)
        if stuck:
            h = math.cos(theta)
            v = vp
            v_in = vp
            if kind == KIND_RELEASE:
                stuck = False
                start = flight_start(gamma, h, v, theta)
        elif kind == KIND_COLLISION:
            h = math.cos(theta)
            e = eps
            if eps_noise > 0.0:
                e = min(max(eps + eps_noise * (2.0 * rng_uniform(rng) - 1.0), 0.0), 1.0)
            v = (1.0 + e) * vp - e * v_in
            if cut + s < cutoff:  # the whole flight, if a window boundary cut it
                kind = KIND_STICK
                stuck = True
                v = vp
                if release_noise > 0.0:
                    stuck_left = release_delay(gamma, theta) + release_noise * rng_uniform(rng)
            else:
                start = flight_start(gamma, h, v, theta)
        else:
            h = h + (v - 0.5 * s / gamma) * s
            v = v_in
        # flight time since the bead left the plate (by a bounce or a release), which the sticking
        # cutoff is on: window boundaries and bead-bead renewals cut a flight without ending it
        # (a renewal is not a bounce; resetting here made every collision within the cutoff of
        # a renewal a stick, ~1.6 % of them at nu_c = 1000)
        cut = cut + s if (kind < 0 and not stuck) else 0.0
        if kind >= 0:
            n_kind += 1
            if t >= t_w:
                if kind != KIND_RELEASE:
                    n_coll += 1
                    cyc_coll += 1
                if kind == KIND_STICK:
                    n_sticks += 1
                    cyc_sticks += 1
                i = n_hist % HIST_LEN
                hist_theta[i] = theta
                hist_t[i] = t
                hist_kind[i] = kind
                n_hist += 1
                if kind == KIND_RELEASE:
                    j = n_ring % (N_PATTERN + 1)
                    ring_ev[j] = n_kind
                    ring_per[j] = n_per if frac < math.pi else n_per + 1
                    n_ring += 1
                if kind == KIND_RELEASE and deterministic:
                    j = _seen_release(rel_theta, n_rel, theta)
                    if j >= 0:
                        release_cycle_events = n_kind - rel_ev[j]
                        release_cycle_periods = int(round((t - rel_t[j]) / TWO_PI))
                        release_cycle_bounces = n_coll - rel_coll[j]
                        rel_t[j] = t  # the next repeat then measures one cycle, not several
                        rel_ev[j] = n_kind
                        rel_coll[j] = n_coll
                        if cyc_mode == 0 and can_jump and release_cycle_periods > 0:
                            cyc_mode, cyc_p, cyc_q = 1, release_cycle_events, release_cycle_periods
                            cyc_left = cyc_p
                            cyc_int, cyc_stuck, cyc_coll, cyc_sticks = 0.0, 0.0, 0, 0
                            cyc_theta = theta
                            continue
                    else:
                        j = n_rel % N_RELEASES
                        rel_theta[j] = theta
                        rel_t[j] = t
                        rel_ev[j] = n_kind
                        rel_coll[j] = n_coll
                        n_rel += 1
                if cyc_mode == 0 and can_jump and n_hist % HIST_LEN == 0:
                    pp, qq, _ = _detect_period(hist_theta, hist_t, hist_kind, n_hist, EXACT_TOL)
                    if pp > 0:
                        cyc_mode, cyc_p, cyc_q, cyc_left = 1, pp, qq, pp
                        cyc_int, cyc_stuck, cyc_coll, cyc_sticks = 0.0, 0.0, 0, 0
                        cyc_theta = theta
                        continue
                if cyc_mode == 1:
                    cyc_left -= 1
                    if cyc_left == 0:
                        cyc_mode = 2
                        d = theta - cyc_theta
                        d -= TWO_PI * round(d / TWO_PI)
                        cyc_len = TWO_PI * cyc_q
                        n_jump = int(math.floor((min(t_stop, t_event) - t) / cyc_len)) - 1
                        if abs(d) <= EXACT_TOL and n_jump >= 1:
                            span = n_jump * cyc_len
                            accumulate(batch, t, span, cyc_int / cyc_len, False, theta, gamma,
                                       t_w, batch_len)
                            stuck_time += n_jump * cyc_stuck
                            n_coll += n_jump * cyc_coll
                            n_sticks += n_jump * cyc_sticks
                            n_per += n_jump * cyc_q
                            extrapolated += n_jump * cyc_q
                            for k in range(HIST_LEN):
                                hist_t[k] += span
                            for k in range(N_RELEASES):
                                rel_t[k] += span
                                rel_coll[k] += n_jump * cyc_coll
            n_rec = _record_event(rec, n_rec, t, theta, v_in, v, kind)
            if kind != KIND_RELEASE:
                n_rec_coll += 1
                if p.record_stop > 0 and n_rec_coll >= p.record_stop:
                    status = STATUS_OK
                    break
        elif not by_event:
            if adaptive and t_stop < t_end:
                k = int(round((t_stop - t_w) / batch_len))
                mean, sem = _batch_statistics(batch[:k], t_stop - t_w, batch_len)
                if not (abs(sem) <= p.target_rel_se * abs(mean)):
                    t_stop = t_w + (k + 1) * batch_len
                    # the flight goes on from where the window cut it: search from there
                    if not stuck:
                        start = flight_start(gamma, h, v, theta)
                    continue
            status = STATUS_OK
            break
        else:
            # bead-bead event: same energy, new phase and velocity
            if stuck:
                big_h = 0.5 * gamma * v * v + h
            th, hh, vv, ok = renew(big_h, gamma, theta, h, v, rng)
            if t_event >= t_w:
                n_bead += 1
                if not ok:
                    n_rej += 1
            if ok:
                theta, h, v = th, hh, vv
                stuck = False
                # the orbit so far says nothing about the one after a renewal
                n_hist = 0
                n_rel = 0
                n_ring = 0
                release_cycle_events = 0
                if cyc_mode == 1:
                    cyc_mode = 0
            if not stuck:
                start = flight_start(gamma, h, v, theta)
            t_event -= math.log(1.0 - rng_uniform(rng)) / rate
    window = t_stop - t_w
    k = int(round(window / batch_len)) if adaptive else batch.shape[0]
    mean, sem = _batch_statistics(batch[:k], window, batch_len)
    attractor, period, bounces, events = _classify(stuck, gamma, hist_theta, hist_t, hist_kind,
                                                   n_hist, release_noise, eps_noise)
    if release_cycle_events > 0 and attractor not in (ATTRACTOR_STUCK, ATTRACTOR_STICKING_CYCLE):
        attractor = ATTRACTOR_STICKING_CYCLE
        period = release_cycle_periods
        events = release_cycle_events
        bounces = release_cycle_bounces
    if attractor == ATTRACTOR_CHAOTIC and n_coll == 0 and not stuck:
        attractor = ATTRACTOR_NO_COLLISION
    if attractor == ATTRACTOR_CHAOTIC:
        pattern_events, pattern_periods = _release_pattern(ring_ev, ring_per, n_ring)
        if pattern_events > 0:
            attractor = ATTRACTOR_STICKING_CYCLE
            period = pattern_periods
            events = pattern_events
    out.mean_H = mean
    out.sem_H = sem
    out.n_collisions = n_coll
    out.n_bead_events = n_bead
    out.n_rejected_renewals = n_rej
    out.stuck_fraction = stuck_time / window
    out.attractor = attractor
    out.period = period
    out.n_bounces = bounces
    out.status = status
    out.n_sticks = n_sticks
    sticking = attractor == ATTRACTOR_STICKING_CYCLE
    out.cycle_events = events if sticking else math.nan
    out.cycle_periods = period if sticking else math.nan
    out.periods_averaged = window / TWO_PI
    out.periods_extrapolated = extrapolated
    out.final_phase = theta
    out.final_h = h
    out.final_v = v
    out.final_stuck = stuck
    out.final_time = TWO_PI * n_per + frac
    out.n_recorded = n_rec


@jit
def run_recorded(params, out, rec, control):
    """Serial entry point: one run (``params``, ``out``: arrays of one record) with an event
    record ``rec`` (EVENT records; empty for none). ``control``: int64 array, [0] the stop
    flag (see ``run_point``)."""
    run_point(params[0], out[0], rec, control)


@jit
def _run_unrecorded(params, out, i, control, done):
    """Run i of a batch without an event record; set done[i] if it ran to its end. A stop
    requested before it starts marks it interrupted without running it."""
    if control[0] != 0:
        out[i].status = STATUS_INTERRUPTED
        return
    run_point(params[i], out[i], np.empty(0, dtype=EVENT), control)
    if out[i].status != STATUS_INTERRUPTED:
        done[i] = 1


@jit
def run_rows(params, out, control, done):
    """Serial loop over the runs of ``params``: the same numbers as ``run_many``, without the
    start-up cost of the parallel runtime (for one-thread jobs). ``done[i]`` is set when run i
    has finished (progress); the loop stops early when control[0] is set."""
    for i in range(params.shape[0]):
        _run_unrecorded(params, out, i, control, done)


@jit_parallel
def run_many(params, out, control, done):
    """Parallel entry point: every run of ``params`` (PARAMS records), one thread per run at a
    time, into ``out`` (OBSERVABLES records); ``control`` and ``done`` as in ``run_rows``.

    Each run seeds its own generator from its seed, so the results do not depend on which
    thread runs which point, nor on their order."""
    for i in prange(params.shape[0]):
        _run_unrecorded(params, out, i, control, done)
