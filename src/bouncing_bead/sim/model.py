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
ATTRACTOR_STUCK = 2

# Status codes.
STATUS_OK = 0
STATUS_EVENT_BUDGET = 1  # the run hit its bound on events before reaching its end time
STATUS_ROOT_BUDGET = 2  # one root search hit its bound on iterations

MAX_ROOT_ITER = 100_000
"""Bound on the steps of one root search (a grazing approach needs ~log steps, never this)."""
MAX_RENEWAL_TRIES = 1000
"""Bound on rejection draws of one bead-bead renewal (see ``renew``)."""
HIST_LEN = 1024
"""Events kept to classify the attractor (periods of up to HIST_LEN // 2 events are found)."""
PERIOD_TOL = 1e-6
"""Phase and time tolerance (radians) for two events to count as the same point of an orbit."""

# Layout of the per-point output arrays.
F_MEAN_H, F_SEM_H, F_STUCK_FRACTION, F_THETA, F_H, F_V, F_ELAPSED = range(7)
N_F = 7
(
    I_COLLISIONS,
    I_BEAD_EVENTS,
    I_REJECTED,
    I_ATTRACTOR,
    I_PERIOD,
    I_BOUNCES,
    I_STUCK,
    I_STATUS,
    I_EVENTS,
) = range(9)
N_I = 9

# Columns of the parameter table of ``run_many``.
(
    P_GAMMA,
    P_EPS,
    P_NU_C,
    P_CUTOFF,
    P_T_WINDOW,
    P_T_END,
    P_THETA0,
    P_H0,
    P_V0,
    P_STUCK0,
    P_MAX_EVENTS,
    P_N_BATCHES,
) = range(12)
N_P = 12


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
    is ``theta_a`` at t_a, and is integrated exactly. Returns the stuck time inside the window.
    """
    nb = batch.shape[0]
    t_end = t_w + nb * batch_len
    lo = max(t_a, t_w)
    hi = min(t_a + s, t_end)
    if hi <= lo:
        return 0.0
    k = min(int((lo - t_w) / batch_len), nb - 1)
    x = lo
    for _ in range(nb + 1):
        y = min(hi, t_w + (k + 1) * batch_len) if k < nb - 1 else hi
        if y > x:
            if stuck:
                batch[k] += stuck_integral(gamma, theta_a + (x - t_a), y - x)
            else:
                batch[k] += big_h * (y - x)
        x = y
        if x >= hi or k >= nb - 1:
            break
        k += 1
    return (hi - lo) if stuck else 0.0


@jit
def _detect_period(hist_theta, hist_t, hist_kind, count):
    """Smallest lag p (in events) over which the recorded events repeat: same plate phase, same
    kind, and a whole number q of plate periods apart, for every pair in the record.

    Returns (p, q, bounces) with bounces the collisions among p events, or (0, 0, 0)."""
    n_hist = hist_theta.shape[0]
    n = min(count, n_hist)
    first = count - n  # index (in event order) of the oldest recorded event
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
            if abs(d) > PERIOD_TOL:
                ok = False
                break
            dt = hist_t[a] - hist_t[b]
            qq = int(round(dt / TWO_PI))
            if qq < 1 or abs(dt - TWO_PI * qq) > PERIOD_TOL * max(1.0, qq) or (q >= 0 and qq != q):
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
# One run
# --------------------------------------------------------------------------------------------
@jit
def run_point(
    gamma,
    eps,
    nu_c,
    cutoff,
    t_w,
    t_end,
    seed,
    theta0,
    h0,
    v0,
    stuck0,
    max_events,
    batch,
    out_f,
    out_i,
    hist_theta,
    hist_t,
    hist_kind,
    rec_t,
    rec_theta,
    rec_vin,
    rec_vout,
    rec_kind,
    rec_stop,
):
    """Simulate one bead from elapsed time 0 to t_end and write its observables.

    Averages are taken over the window [t_w, t_end] split into len(batch) batches. Bead-bead
    events (rate nu_c per plate period, i.e. nu_c / 2 pi per unit time) are a Poisson process
    drawn from ``seed``. Events (collisions, releases) are written into the rec_* arrays while
    they have room; with rec_stop > 0 the run stops after that many recorded collisions.
    The loop ends after at most ``max_events`` events (status STATUS_EVENT_BUDGET if hit).
    """
    rng = np.empty(4, dtype=np.uint64)
    rng_init(seed, rng)
    batch[:] = 0.0
    n_batches = batch.shape[0]
    batch_len = (t_end - t_w) / n_batches
    rate = nu_c / TWO_PI
    theta = wrap_phase(theta0)
    h = h0
    v = v0
    stuck = stuck0
    n_per = 0  # elapsed time = TWO_PI * n_per + frac
    frac = 0.0
    t_event = math.inf if rate <= 0.0 else -math.log(1.0 - rng_uniform(rng)) / rate
    n_coll = 0
    n_bead = 0
    n_rej = 0
    n_hist = 0
    n_rec = 0
    n_rec_coll = 0
    stuck_time = 0.0
    status = STATUS_EVENT_BUDGET
    n_events = 0
    start = 0.0 if stuck else flight_start(gamma, h, v, theta)
    while n_events < max_events:
        n_events += 1
        t = TWO_PI * n_per + frac
        by_event = t_event < t_end
        horizon = max((t_event if by_event else t_end) - t, 0.0)
        kind = -1
        if stuck:
            big_h = 0.0
            s = release_delay(gamma, theta)
            if s <= horizon:
                kind = KIND_RELEASE
            else:
                s = horizon
            stuck_time += accumulate(batch, t, s, 0.0, True, theta, gamma, t_w, batch_len)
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
            accumulate(batch, t, s, big_h, False, theta, gamma, t_w, batch_len)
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
            v = (1.0 + eps) * vp - eps * v_in
            if s < cutoff:
                kind = KIND_STICK
                stuck = True
                v = vp
            else:
                start = flight_start(gamma, h, v, theta)
        else:
            h = h + (v - 0.5 * s / gamma) * s
            v = v_in
        if kind >= 0:
            if t >= t_w:
                if kind != KIND_RELEASE:
                    n_coll += 1
                i = n_hist % HIST_LEN
                hist_theta[i] = theta
                hist_t[i] = t
                hist_kind[i] = kind
                n_hist += 1
            if n_rec < rec_t.shape[0]:
                rec_t[n_rec] = t
                rec_theta[n_rec] = theta
                rec_vin[n_rec] = v_in
                rec_vout[n_rec] = v
                rec_kind[n_rec] = kind
                n_rec += 1
            if kind != KIND_RELEASE:
                n_rec_coll += 1
                if rec_stop > 0 and n_rec_coll >= rec_stop:
                    status = STATUS_OK
                    break
        elif not by_event:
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
                n_hist = 0  # the orbit so far says nothing about the one after a renewal
            if not stuck:
                start = flight_start(gamma, h, v, theta)
            t_event -= math.log(1.0 - rng_uniform(rng)) / rate
    window = t_end - t_w
    total = 0.0
    for k in range(n_batches):
        total += batch[k]
    mean = total / window
    var = 0.0
    for k in range(n_batches):
        d = batch[k] / batch_len - mean
        var += d * d
    sem = math.sqrt(var / (n_batches - 1) / n_batches) if n_batches > 1 else math.nan
    attractor = ATTRACTOR_CHAOTIC
    p, q, bounces = 0, 0, 0
    if stuck and gamma <= 1.0:
        attractor = ATTRACTOR_STUCK
    else:
        p, q, bounces = _detect_period(hist_theta, hist_t, hist_kind, n_hist)
        if p > 0:
            attractor = ATTRACTOR_PERIODIC
    out_f[F_MEAN_H] = mean
    out_f[F_SEM_H] = sem
    out_f[F_STUCK_FRACTION] = stuck_time / window
    out_f[F_THETA] = theta
    out_f[F_H] = h
    out_f[F_V] = v
    out_f[F_ELAPSED] = TWO_PI * n_per + frac
    out_i[I_COLLISIONS] = n_coll
    out_i[I_BEAD_EVENTS] = n_bead
    out_i[I_REJECTED] = n_rej
    out_i[I_ATTRACTOR] = attractor
    out_i[I_PERIOD] = q
    out_i[I_BOUNCES] = bounces
    out_i[I_STUCK] = 1 if stuck else 0
    out_i[I_STATUS] = status
    out_i[I_EVENTS] = n_rec


@jit
def _run_row(params, seed, out_f, out_i, rec_t, rec_theta, rec_vin, rec_vout, rec_kind, rec_stop):
    """Run the point described by one row of the parameter table (layout P_*)."""
    batch = np.empty(int(params[P_N_BATCHES]), dtype=np.float64)
    hist_theta = np.empty(HIST_LEN, dtype=np.float64)
    hist_t = np.empty(HIST_LEN, dtype=np.float64)
    hist_kind = np.empty(HIST_LEN, dtype=np.int64)
    run_point(
        params[P_GAMMA],
        params[P_EPS],
        params[P_NU_C],
        params[P_CUTOFF],
        params[P_T_WINDOW],
        params[P_T_END],
        seed,
        params[P_THETA0],
        params[P_H0],
        params[P_V0],
        params[P_STUCK0] != 0.0,
        int(params[P_MAX_EVENTS]),
        batch,
        out_f,
        out_i,
        hist_theta,
        hist_t,
        hist_kind,
        rec_t,
        rec_theta,
        rec_vin,
        rec_vout,
        rec_kind,
        rec_stop,
    )


@jit
def run_one(params, seed, out_f, out_i, rec_t, rec_theta, rec_vin, rec_vout, rec_kind, rec_stop):
    """Serial entry point: one parameter row, optional event record."""
    _run_row(params, seed, out_f, out_i, rec_t, rec_theta, rec_vin, rec_vout, rec_kind, rec_stop)


@jit
def _run_row_unrecorded(params, seed, out_f, out_i):
    """One parameter row without an event record (the batch entry points)."""
    no_rec_f = np.empty(0, dtype=np.float64)
    no_rec_i = np.empty(0, dtype=np.int64)
    _run_row(params, seed, out_f, out_i, no_rec_f, no_rec_f, no_rec_f, no_rec_f, no_rec_i, 0)


@jit
def run_rows(params, seeds, out_f, out_i):
    """Serial loop over the rows of ``params``: the same numbers as ``run_many``, without the
    start-up cost of the parallel runtime (for one-thread jobs)."""
    for i in range(params.shape[0]):
        _run_row_unrecorded(params[i], seeds[i], out_f[i], out_i[i])


@jit_parallel
def run_many(params, seeds, out_f, out_i):
    """Parallel entry point: every row of ``params`` (n, N_P), one thread per point at a time.

    Each point seeds its own generator from ``seeds[i]``, so the results do not depend on which
    thread runs which point, nor on their order."""
    for i in prange(params.shape[0]):
        _run_row_unrecorded(params[i], seeds[i], out_f[i], out_i[i])
