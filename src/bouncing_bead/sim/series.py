"""A plate that moves as a Fourier series: the plate interface (``plate``) for ``plate.Series``.

Units are the kernel's (``records``): lengths in units of the fundamental's amplitude A, times in
units of 1/omega, gravity 1/Gamma. The plate is the series of ``plate_motion.PlateMotion``,
    z(theta) = cos theta + sum_k a_k cos(k theta + phi_k)                        (P1)
handed to the kernels as ``harm``, a float64 array of shape (m, 3) with rows (k, a_k, phi_k), of
which the first ``n`` are used (n = 0: the sinusoid of ``sinusoid``). The bead flies on
h(u) = h + v u - u^2 / (2 Gamma); the gap is f(u) = h(u) - z(theta + u).

The searches below are the ones of ``sinusoid`` with the sinusoid's constants replaced by bounds
of the series (``plate_motion.plate_bounds``, once per run): z <= crest = 1 + sum a_k and
|z^(j)| <= m_j = 1 + sum k^j a_k. With n = 0 they return the numbers of ``sinusoid`` to
rounding. Each operation of the interface (``plate``) is a function of the same name here, on a
``plate.Series``. The tolerances are the kernel's (``records``), applied by the same rules.
"""

import math

from .._jit import jit
from .plate import contact_step, takeoff_step
from .records import (
    GAP_REL_TOL,
    GAP_TOL,
    MAX_ROOT_ITER,
    RELEASE_TOL,
    SEARCH_BUDGET,
    SEARCH_FOUND,
    SEARCH_NONE,
    TAKEOFF_TOL,
    TWO_PI,
    Search,
)

REFINE_LEVEL = 1e-9
"""Value of |z'' + 1/Gamma| below which the curvature search stops its safe steps and brackets
the crossing (only a switch: the crossing is then found to full precision)."""
TANGENT_STEP = 1e-15
"""Step (radians) past a point where z'' + 1/Gamma and z''' both vanish to rounding, where the
bound gives no step (an exact tangency, which is not a crossing)."""
MAX_BISECT = 200
"""Bound on the bisection steps of one bracketed crossing (~55 reach adjacent doubles)."""


@jit
def _cos_derivative(c, s, order):
    """d^order/dx^order of cos x, from c = cos x and s = sin x."""
    r = order % 4
    if r == 0:
        return c
    if r == 1:
        return -s
    if r == 2:
        return -c
    return s


@jit
def plate_triple(harm, n, x, order):
    """(z^(order)(x), z^(order + 1)(x), z^(order + 2)(x)): one cos and one sin per term of the
    series. The contact search takes (z, z', z'') from one call (order 0)."""
    c = math.cos(x)
    s = math.sin(x)
    d0 = _cos_derivative(c, s, order)
    d1 = _cos_derivative(c, s, order + 1)
    d2 = _cos_derivative(c, s, order + 2)
    for i in range(n):
        k = harm[i, 0]
        y = k * x + harm[i, 2]
        c = math.cos(y)
        s = math.sin(y)
        ak = harm[i, 1] * k**order
        d0 += ak * _cos_derivative(c, s, order)
        d1 += ak * k * _cos_derivative(c, s, order + 1)
        d2 += ak * k * k * _cos_derivative(c, s, order + 2)
    return d0, d1, d2


@jit
def plate_pair(harm, n, x, order):
    """(z^(order)(x), z^(order + 1)(x)): the first two of ``plate_triple``."""
    d0, d1, _ = plate_triple(harm, n, x, order)
    return d0, d1


@jit
def plate_derivative(harm, n, theta, order):
    """d^order z / d theta^order at theta, Eq. (P1), fundamental included (order 0..4)."""
    return plate_pair(harm, n, theta, order)[0]


@jit
def _safe_step(g, gp, m):
    """Positive root d of g + gp d - m d^2 / 2 = 0 (g >= 0): g stays >= 0 over the step when
    |g''| <= m. Written without cancellation on either sign of gp."""
    root = math.sqrt(gp * gp + 2.0 * m * g)
    if gp > 0.0:
        return (gp + root) / m
    if root - gp > 0.0:
        return 2.0 * g / (root - gp)
    return 0.0


@jit
def _above(gamma, inv_g, h, v, level):
    """(s_lo, s_hi): the parabola h + v u - u^2 / (2 Gamma) is above ``level`` on (s_lo, s_hi)
    (an empty interval, inf and -inf, if it never is); inv_g = 1 / Gamma."""
    disc = v * v + 2.0 * (h - level) * inv_g
    if not disc > 0.0:
        return math.inf, -math.inf
    r = math.sqrt(disc)
    return gamma * (v - r), gamma * (v + r)


@jit
def contact(plate, gamma, h, v, theta, s, s_max, z0, vp0, turns):
    """First root in [s, s_max] of the gap f(u) = h + v u - u^2/(2 Gamma) - z(theta + u).

    ``sinusoid.contact`` for the series: the caller guarantees f > 0 on (0, s)
    (``flight_start``). While the parabola is above the crest (h(u) > crest >= z) the search
    jumps to where it comes down through it (a quadratic, solved exactly); elsewhere it steps
    by ``plate.contact_step``, from the curvature -f'' = 1/Gamma + z'' at the point,
    |f''| <= M = 1/Gamma + m2 and |f'''| <= m3: f stays positive over the step, no root is
    skipped. A root is reported where f <= GAP_TOL + GAP_REL_TOL (|h| + |v u| + u^2 / (2 Gamma)).
    With n = 0 the operations are those of ``sinusoid.contact`` in its order.

    Returns a ``records.Search`` as ``sinusoid.contact`` does, with the plate's position and
    velocity at the root. The plate's state at theta (z0, vp0, turns) is not used: every
    evaluation is the series' own.
    """
    harm, n, m3 = plate.harm, plate.n, plate.m3
    inv_g = 1.0 / gamma
    m = inv_g + plate.m2
    s_lo, s_hi = _above(gamma, inv_g, h, v, plate.crest)
    for it in range(MAX_ROOT_ITER):
        if s > s_lo and s < s_hi:
            s = s_hi
        if s > s_max:
            return Search(SEARCH_NONE, s_max, it, math.nan, math.nan, 0)
        z, dz, d2z = plate_triple(harm, n, theta + s, 0)
        f = h + v * s - 0.5 * s * s * inv_g - z
        tol = GAP_TOL + GAP_REL_TOL * (abs(h) + abs(v * s) + 0.5 * s * s * inv_g)
        if f <= tol:
            return Search(SEARCH_FOUND, s, it, z, dz, 0)
        s += contact_step(f, v - s * inv_g - dz, inv_g + d2z, m, m3)
    return Search(SEARCH_BUDGET, s, MAX_ROOT_ITER, math.nan, math.nan, 0)


@jit
def _curvature_gap(harm, n, x, inv_g, sign):
    """g = sign (z''(x) + 1/Gamma) and g' = sign z'''(x)."""
    z2, z3 = plate_pair(harm, n, x, 2)
    return sign * (z2 + inv_g), sign * z3


@jit
def _bisect(harm, n, theta, inv_g, sign, lo, hi):
    """Shrink [lo, hi] (g(lo) >= 0 > g(hi), g monotone) until the plate phases theta + lo and
    theta + hi are adjacent doubles."""
    for _ in range(MAX_BISECT):
        mid = 0.5 * (lo + hi)
        x = theta + mid
        if mid <= lo or mid >= hi or x == theta + lo or x == theta + hi:
            break
        if _curvature_gap(harm, n, x, inv_g, sign)[0] < 0.0:
            hi = mid
        else:
            lo = mid
    return lo, hi


@jit
def _curvature_crossing(harm, n, theta, inv_g, sign, m3, m4, s_max):
    """First downward zero in [0, s_max] of g(s) = sign (z''(theta + s) + 1/Gamma).

    Safe steps: |g'| <= m3 and |g''| <= m4 give g >= 0 over the larger of g / m3 and the
    positive root of g + g' d - m4 d^2 / 2. Near the zero (g <= REFINE_LEVEL, g' < 0) the
    upper bound g + g' d + m4 d^2 / 2 is negative past its first root d_neg and g is monotone
    up to -g' / m4: a bracket with a unique zero, shrunk by bisection.

    Returns (found, lo, hi): SEARCH_FOUND with g >= 0 on [0, lo] (by the bound, to the
    rounding of g; as evaluated at lo), g(hi) <= 0 (< 0 but where g rounds to 0 exactly),
    theta + lo and theta + hi adjacent doubles (lo = hi = 0 if g(0) <= 0 and g'(0) <= 0);
    SEARCH_NONE, (s, inf) with s > s_max, if g has no zero there; SEARCH_BUDGET, (s, inf), if
    MAX_ROOT_ITER was hit, g >= 0 on [0, s].
    """
    s = 0.0
    prev = 0.0  # the last point with g > 0
    for _ in range(MAX_ROOT_ITER):
        if s > s_max:
            return SEARCH_NONE, s, math.inf
        g, gp = _curvature_gap(harm, n, theta + s, inv_g, sign)
        if gp <= 0.0 and g <= REFINE_LEVEL and gp * gp > 2.0 * m4 * g:
            if g <= 0.0:  # at 0, or a step that converged onto the zero to rounding
                if s > 0.0:
                    return (SEARCH_FOUND, *_bisect(harm, n, theta, inv_g, sign, prev, s))
                return SEARCH_FOUND, s, s
            d_safe = _safe_step(g, gp, m4)
            d_neg = 2.0 * g / (math.sqrt(gp * gp - 2.0 * m4 * g) - gp)
            d_mid = -gp / m4
            tight = s + min(2.0 * d_neg - d_safe, d_mid)
            if _curvature_gap(harm, n, theta + tight, inv_g, sign)[0] < 0.0:
                lo = s + d_safe
                if _curvature_gap(harm, n, theta + lo, inv_g, sign)[0] < 0.0:
                    lo = s  # rounding: start from the point evaluated
                return (SEARCH_FOUND, *_bisect(harm, n, theta, inv_g, sign, lo, tight))
            wide = s + d_mid  # rounding defeated the tight bracket: g >= 0 up to ``tight``
            if _curvature_gap(harm, n, theta + wide, inv_g, sign)[0] < 0.0:
                return (SEARCH_FOUND, *_bisect(harm, n, theta, inv_g, sign, tight, wide))
            s = wide
            continue
        gc = max(g, 0.0)
        if g > 0.0:
            prev = s
        d = max(_safe_step(gc, gp, m4), gc / m3)
        s += d if d > TANGENT_STEP else TANGENT_STEP
    return SEARCH_BUDGET, s, math.inf


@jit
def flight_start(plate, gamma, h, v, theta, z, vp):
    """First safe time of a flight that starts at u = 0 in state (h, v), plate phase theta
    (``sinusoid.flight_start`` for the series; the search of the gap may start there). The
    plate's z and vp at theta are recomputed here with z'' (the same numbers).

    * Bead above the plate (f(0) > GAP_TOL): 0.
    * Bead on the plate moving away from it (f'(0) > TAKEOFF_TOL, just after a bounce): the
      first step from 0 (``plate.takeoff_step``, at most 2 f'(0) / M, M = 1/Gamma + m2).
    * Bead on the plate moving with it (just released, f = f' = 0, -Gamma z''(theta) >=
      1 - RELEASE_TOL): f'' = -1/Gamma - z''(theta + u) >= 0 until z'' rises back to
      -1/Gamma; that time, from below (f'' >= 0 up to it), by a search that cannot skip it.
    * Bead on the plate moving into it: 0, the search reports a contact at once.
    """
    harm, n, m2, m3, m4 = plate.harm, plate.n, plate.m2, plate.m3, plate.m4
    z0, z1, z2 = plate_triple(harm, n, theta, 0)
    if h - z0 > GAP_TOL:
        return 0.0
    fp0 = v - z1
    if fp0 > TAKEOFF_TOL:
        inv_g = 1.0 / gamma
        return takeoff_step(fp0, inv_g + z2, inv_g + m2, m3)
    if fp0 >= -TAKEOFF_TOL and -gamma * plate_derivative(harm, n, theta, 2) >= 1.0 - RELEASE_TOL:
        _, lo, _ = _curvature_crossing(harm, n, theta, 1.0 / gamma, -1.0, m3, m4, TWO_PI)
        return lo
    return 0.0


@jit
def release_delay(plate, gamma, theta):
    """Time a bead stuck at phase theta stays on the plate: the first s >= 0 at which
    z''(theta + s) < -1/Gamma (the plate's downward acceleration exceeds g), a
    ``records.Search``.

    0 if z''(theta) <= -1/Gamma already (``sinusoid.release_delay``'s rule), SEARCH_NONE (inf)
    if z'' >= -1/Gamma over a whole period. The crossing is found by safe steps that cannot
    skip it and a bisection to adjacent doubles of the phase; the result is the first phase
    past it (z'' < -1/Gamma there). SEARCH_BUDGET if the step bound MAX_ROOT_ITER was hit
    (never in practice).
    """
    harm, n = plate.harm, plate.n
    inv_g = 1.0 / gamma
    if plate_derivative(harm, n, theta, 2) + inv_g <= 0.0:
        return Search(SEARCH_FOUND, 0.0, 0, math.nan, math.nan, 0)
    found, lo, hi = _curvature_crossing(harm, n, theta, inv_g, 1.0, plate.m3, plate.m4, TWO_PI)
    if found == SEARCH_BUDGET:
        return Search(SEARCH_BUDGET, lo, MAX_ROOT_ITER, math.nan, math.nan, 0)
    return Search(found, hi, 0, math.nan, math.nan, 0)


@jit
def never_releases(plate, gamma):
    """z'' >= -1/Gamma over a whole period: the plate's downward acceleration never exceeds g."""
    return release_delay(plate, gamma, 0.0).found == SEARCH_NONE


@jit
def above(plate, h, theta):
    """h - z(theta) > GAP_TOL."""
    return h - plate_derivative(plate.harm, plate.n, theta, 0) > GAP_TOL


@jit
def state(plate, theta):
    """(z, z') at theta."""
    return plate_pair(plate.harm, plate.n, theta, 0)


@jit
def _cos_integral(k, c, theta, s):
    """Integral of cos(k phi + c) over [theta, theta + s], without cancellation for small s."""
    if k == 0.0:
        return s * math.cos(c)
    half = 0.5 * k * s
    return 2.0 * math.cos(k * theta + c + half) * math.sin(half) / k


@jit
def _term(harm, j):
    """(k, a, phi) of term j of the series: j = 0 the fundamental, j >= 1 row j - 1."""
    if j == 0:
        return 1.0, 1.0, 0.0
    return harm[j - 1, 0], harm[j - 1, 1], harm[j - 1, 2]


@jit
def stuck_integral(plate, gamma, theta, s):
    """Exact integral of H_b = Gamma z'^2 / 2 + z over the plate phase from theta to theta + s
    (a stuck bead moves with the plate), from the product of the two series:
    z' = -sum_i A_i k_i sin(alpha_i) and sin a sin b = (cos(a - b) - cos(a + b)) / 2.
    O(n^2) terms."""
    harm, n = plate.harm, plate.n
    int_z = 0.0
    int_v2 = 0.0
    for i in range(n + 1):
        ki, ai, pi_ = _term(harm, i)
        int_z += ai * _cos_integral(ki, pi_, theta, s)
        for j in range(i, n + 1):
            kj, aj, pj = _term(harm, j)
            w = ai * aj * ki * kj * (1.0 if i == j else 2.0)
            int_v2 += 0.5 * w * (_cos_integral(ki - kj, pi_ - pj, theta, s)
                                 - _cos_integral(ki + kj, pi_ + pj, theta, s))
    return 0.5 * gamma * int_v2 + int_z
