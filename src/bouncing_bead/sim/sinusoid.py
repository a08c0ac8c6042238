"""The paper's plate, z = cos theta: the plate interface (``plate``) in closed forms.

The plate is at z(t) = cos(t + phi) and moves with velocity -sin(t + phi) (the paper prints
"-cos", a misprint: the velocity is the derivative of the position it gives). The bead flies on
h(t) = h_n + v_n (t - tau_n) - (t - tau_n)**2 / (2 Gamma)  (Eq. 1). The plate phase
``theta = t + phi`` is kept reduced to [0, 2 pi) (cos(6e7 + s) would carry an absolute phase
error of ~1e-8).

Each operation of the interface is a function of the same name here (``state``, ``contact``,
``flight_start``, ``release_delay``, ``never_releases``, ``stuck_integral``, ``above``); the
contact search evaluates the plate's cosine and sine together with ``cos_sin``, below, or,
along a short flight that starts where they are known (after an impact), rotates them
(``turn``, at the end).

``cos_sin``: libm's sincos reduces an argument beyond 2.4 rad with tables in extra precision:
about 35 ns per call on the reference machine, 40 % of a plate collision at Gamma ~ 1.1-1.2
(perf), and a call, around which every live floating-point value of the search is stored and
loaded again. ``cos_sin`` is inlined instead:

* x is reduced by pi/2 in two parts (Cody and Waite): n = round(x 2/pi), and n pi/2 as
  n PIO2_1 + n PIO2_1T, where PIO2_1 holds the first 33 bits of pi/2, so that n PIO2_1 and
  x - n PIO2_1 are exact (for |x| < REDUCE_MAX); the rounding of the reduced
  argument is kept as a tail y1 (y = y0 + y1, |y| <= pi/4 + a rounding);
* sin y and cos y are the Taylor series to the terms whose remainder is below 1e-19 on
  |y| <= pi/4 (y^17/17! and y^16/16!), their leading terms summed as in fdlibm's kernels
  (k_sin.c, k_cos.c: the tail y1 enters to first order, and the rounding of 1 - y^2/2 is
  carried), the rest by Estrin's scheme, which halves the chain of dependent operations;
* the quadrant n mod 4 swaps them and sets their signs.

Its error is below 0.8 ulp, libm's below 0.52 (tests: against long double on 10^7 arguments
and at the multiples of pi/2); about 3 % of its values differ from libm's in the last bit.
Either is far below the contact search's tolerance, GAP_TOL = 1e-12 on a gap of order 1.
Beyond REDUCE_MAX it is libm's.
"""

import math

from .._jit import jit, jit_step
from .plate import contact_step, takeoff_step, wrap_phase
from .records import (
    GAP_REL_TOL,
    GAP_TOL,
    MAX_ROOT_ITER,
    NO_TURNS,
    RELEASE_TOL,
    SEARCH_BUDGET,
    SEARCH_FOUND,
    SEARCH_NONE,
    TAKEOFF_TOL,
    TWO_PI,
    Search,
)


@jit_step
def state(plate, theta):
    """(z, z') = (cos theta, -sin theta)."""
    return math.cos(theta), -math.sin(theta)


@jit_step
def contact(plate, gamma, h, v, theta, s, s_max, z0, vp0, turns):
    """First root in [s, s_max] of the gap f(u) = h + v u - u^2/(2 Gamma) - cos(theta + u).

    The caller guarantees f > 0 on (0, s) (for a flight that starts on the plate it makes the
    first step itself, see ``flight_start``). Two exact moves, never a fixed-step scan:

    * while the bead is above the plate's crest (h(u) > 1 >= z) no contact is possible; the
      search jumps to the time the parabola comes down through 1 (a quadratic, solved exactly);
    * elsewhere it steps by ``plate.contact_step``: the curvature f''(u) = cos(theta + u) -
      1/Gamma at the point and |f'''| <= 1 bound f from below over the step, and |f''| <= M =
      1 + 1/Gamma where that bound is the weaker one; the step ends where the lower bound
      reaches 0, so f stays positive over it and no root can be skipped. The steps converge
      cubically onto a simple root and geometrically past a near-grazing minimum.

    Guarantee: every u that the search steps over has f(u) > 0 by the bounds above, up to the
    rounding of f itself; a root is reported where f <= tol with tol = GAP_TOL plus GAP_REL_TOL
    times the size of the terms of f (a contact within ~GAP_TOL counts as a collision).

    The plate's cosine and sine at theta + u: ``cos_sin`` (inlined), or the rotation (``turn``)
    of the last state known, at theta + u_k, by u - u_k where that is at most TURN_MAX: a dozen
    multiplications where ``cos_sin`` reduces its argument and sums two series of degree 17,
    with an error of about an ulp of its own (tests). The last state known is the search's
    previous evaluation or, at its first, the caller's: z0 = cos theta and vp0 = -sin theta
    (NaN: not known; after a bounce, the impact's), made by ``turns`` rotations (NO_TURNS:
    rotate none, tests). A rotated state's error grows by about an ulp with each rotation (and
    by the rounding of u - u_k, an ulp of u), so the rotation is used while fewer than
    TURNS_MAX made it (some 1e-13 at most, below GAP_TOL), and the state is computed at its own
    phase after that. The steps that close on a root are short, and so are the flights of an
    inelastic collapse: the rotation serves both.

    Returns a ``records.Search``: SEARCH_FOUND with the root in [s, s_max] and the plate's
    position cos(theta + root) and velocity -sin(theta + root) there, from the evaluation that
    found it, with its ``turns`` (the rotations that made it, 0 where it was computed at its
    phase);
    SEARCH_NONE (s = s_max) if f > 0 on all of [s, s_max]; SEARCH_BUDGET if the step
    bound MAX_ROOT_ITER was hit.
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
    # the last state known: (cos, sin) at theta + u_k, made by t_k rotations (z0 == z0: the
    # caller's is known, not NaN)
    rotate = turns != NO_TURNS
    c_k, s_k, u_k, t_k = z0, -vp0, 0.0, turns
    known = rotate and turns < TURNS_MAX and z0 == z0
    for it in range(MAX_ROOT_ITER):
        if s > s_lo and s < s_hi:
            s = s_hi
        if s > s_max:
            return Search(SEARCH_NONE, s_max, it, math.nan, math.nan, 0)
        if known and s - u_k <= TURN_MAX:  # (s only grows: s - u_k >= 0)
            c, sn = turn(c_k, s_k, s - u_k)
            t_k += 1
        else:
            c, sn = cos_sin(theta + s)  # inlined; the impact takes both at the root
            t_k = 0
        c_k, s_k, u_k = c, sn, s
        known = rotate and t_k < TURNS_MAX
        hb = h + v * s - 0.5 * s * s * inv_g
        f = hb - c
        tol = GAP_TOL + GAP_REL_TOL * (abs(h) + abs(v * s) + 0.5 * s * s * inv_g)
        if f <= tol:
            return Search(SEARCH_FOUND, s, it, c, -sn, t_k)
        s += contact_step(f, v - s * inv_g + sn, inv_g - c, m, 1.0)
    return Search(SEARCH_BUDGET, s, MAX_ROOT_ITER, math.nan, math.nan, 0)


@jit_step
def flight_start(plate, gamma, h, v, theta, z, vp):
    """First safe time of a flight that starts at u = 0 in state (h, v), plate phase theta, the
    plate at z = cos(theta) with velocity vp = -sin(theta) (``state``; after an impact, from the
    contact search's evaluation: the same numbers, bit for bit, as v - vp is v + sin(theta)
    exactly).

    * Bead above the plate (f(0) > 0): 0, the search may start there.
    * Bead on the plate moving away from it (f(0) = 0, f'(0) > 0, just after a bounce): the
      first step from 0 (``plate.takeoff_step``, at most 2 f'(0) / M): f > 0 over it.
    * Bead on the plate moving with it (just released, f = f' = 0): f'' = cos(theta + u) - 1/G
      stays positive until cos comes down through 1/Gamma, so f > 0 until then.
    * Bead on the plate moving into it: 0, the search reports a contact at once.
    """
    f0 = h - z
    if f0 > GAP_TOL:
        return 0.0
    fp0 = v - vp
    if fp0 > TAKEOFF_TOL:
        inv_g = 1.0 / gamma
        return takeoff_step(fp0, inv_g - z, 1.0 + inv_g, 1.0)
    if fp0 >= -TAKEOFF_TOL and gamma > 1.0 and z * gamma >= 1.0 - RELEASE_TOL:
        a = math.acos(1.0 / gamma)
        return wrap_phase(a - theta)
    return 0.0


@jit
def release_delay(plate, gamma, theta):
    """Time a bead stuck at phase theta stays on the plate: until Gamma cos(theta) = 1 with cos
    increasing (the plate's downward acceleration then exceeds g); SEARCH_NONE (inf) for
    Gamma <= 1. A closed form: never SEARCH_BUDGET."""
    if gamma <= 1.0:
        return Search(SEARCH_NONE, math.inf, 0, math.nan, math.nan, 0)
    inv_g = 1.0 / gamma
    if math.cos(theta) >= inv_g:
        return Search(SEARCH_FOUND, 0.0, 0, math.nan, math.nan, 0)
    return Search(SEARCH_FOUND, wrap_phase(TWO_PI - math.acos(inv_g) - theta), 0, math.nan,
                  math.nan, 0)


@jit
def never_releases(plate, gamma):
    """Gamma <= 1: the plate's downward acceleration never exceeds g."""
    return gamma <= 1.0


@jit
def stuck_integral(plate, gamma, theta, s):
    """Exact integral of H_b = Gamma sin^2/2 + cos over the plate phase from theta to theta + s
    (a stuck bead moves with the plate: h = cos, v = -sin)."""
    t1 = theta + s
    return (
        0.25 * gamma * s
        - 0.125 * gamma * (math.sin(2.0 * t1) - math.sin(2.0 * theta))
        + math.sin(t1)
        - math.sin(theta)
    )


@jit_step
def above(plate, h, theta):
    """h - cos(theta) > GAP_TOL, without the cosine above the crest: cos <= 1 and rounding is
    monotone, so h - 1 > GAP_TOL implies h - cos(theta) > GAP_TOL as computed (the same
    decision, bit for bit)."""
    return h - 1.0 > GAP_TOL or h - math.cos(theta) > GAP_TOL


# --------------------------------------------------------------------------------------------
# The cosine and sine of the contact search
# --------------------------------------------------------------------------------------------
INV_PIO2 = 6.36619772367581382433e-01
"""2 / pi."""
PIO2_1 = 1.57079632673412561417e00
"""pi / 2 to 33 significant bits (the rest of the significand is 0)."""
PIO2_1T = 6.07710050650619224932e-11
"""pi / 2 - PIO2_1, to double precision."""
REDUCE_MAX = 1024.0
"""|x| below which the reduction is used: n = round(x 2 / pi) < 2^20 keeps n PIO2_1 exact, and
n times the error of PIO2_1 + PIO2_1T as pi / 2 (~1e-26) stays below an ulp of the smallest
values of cos and sin met (the search's phases are below ~100)."""

S1, S2, S3, S4 = -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0
S5, S6 = -1.0 / 39916800.0, 1.0 / 6227020800.0
S7, S8 = -1.0 / 1307674368000.0, 1.0 / 355687428096000.0
"""(-1)^k / (2k+1)!: sin y = y + S1 y^3 + ... + S8 y^17 + O(y^19)."""
C1, C2, C3, C4 = 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40320.0, -1.0 / 3628800.0
C5, C6, C7 = 1.0 / 479001600.0, -1.0 / 87178291200.0, 1.0 / 20922789888000.0
"""(-1)^k / (2k)!, k >= 2: cos y = 1 - y^2/2 + C1 y^4 + ... + C7 y^16 + O(y^18)."""


@jit_step
def cos_sin(x):
    """(cos x, sin x), to within 0.8 ulp (see the module's docstring)."""
    if not abs(x) < REDUCE_MAX:
        return math.cos(x), math.sin(x)
    n = math.floor(x * INV_PIO2 + 0.5)
    r = x - n * PIO2_1  # exact
    w = n * PIO2_1T
    y0 = r - w
    y1 = (r - y0) - w
    z = y0 * y0
    z2 = z * z
    z4 = z2 * z2
    rs = (S2 + S3 * z) + z2 * (S4 + S5 * z) + z4 * ((S6 + S7 * z) + z2 * S8)
    v = z * y0
    s = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * S1)
    rc = z * ((C1 + C2 * z) + z2 * (C3 + C4 * z) + z4 * ((C5 + C6 * z) + z2 * C7))
    hz = 0.5 * z
    wc = 1.0 - hz
    c = wc + (((1.0 - wc) - hz) + (z * rc - y0 * y1))
    q = int(n) & 3
    if q == 0:
        return c, s
    if q == 1:
        return -s, c
    if q == 2:
        return -c, -s
    return s, -c


# --------------------------------------------------------------------------------------------
# The cosine and sine carried along a flight
# --------------------------------------------------------------------------------------------
TURN_MAX = 0.25
"""Longest offset u that ``turn`` takes: its series' remainders (u^13/13!, u^14/14!) are below
3e-18 there."""
TURNS_MAX = 32
"""Rotations in a row after which the plate's state is computed at its own phase again: each
adds about an ulp of 1, and the rounding of its offset u - u_k and of the phase theta + u that
the loop keeps an ulp of the phase (below 8e-15 for the phases of a search, < 40), so a
rotated state stays within some 2e-13 of cos and sin at its phase, below GAP_TOL."""


@jit_step
def turn(c0, s0, u):
    """(cos(theta + u), sin(theta + u)) from c0 = cos theta, s0 = sin theta, for 0 <= u <=
    TURN_MAX: the rotation by u, c0 cos u - s0 sin u and s0 cos u + c0 sin u, written as c0 and
    s0 plus small corrections (cos u - 1 and sin u by their series, Estrin's scheme) so that
    each result is rounded once near its own size: within about an ulp of the rotation of
    (c0, s0) (tests), and exact for u = 0. The series are cos_sin's, to u^11 and u^12 (S1-S5,
    C1-C5)."""
    z = u * u
    z2 = z * z
    ps = z * ((S1 + S2 * z) + z2 * ((S3 + S4 * z) + z2 * S5))
    su = u + u * ps  # sin u
    cm = z * ((-0.5 + C1 * z) + z2 * ((C2 + C3 * z) + z2 * (C4 + C5 * z)))  # cos u - 1
    return c0 + (c0 * cm - s0 * su), s0 + (s0 * cm + c0 * su)
