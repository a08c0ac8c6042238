"""Geometry of one flight over the plain sinusoid z = cos(theta), in closed forms.

The plate is at z(t) = cos(t + phi) and moves with velocity -sin(t + phi) (the paper prints
"-cos", a misprint: the velocity is the derivative of the position it gives). The bead flies on
h(t) = h_n + v_n (t - tau_n) - (t - tau_n)**2 / (2 Gamma)  (Eq. 1). The plate phase
``theta = t + phi`` is kept reduced to [0, 2 pi) (cos(6e7 + s) would carry an absolute phase
error of ~1e-8). ``plate`` holds the same steps for a plate with harmonics.
"""

import math

from .._jit import jit, jit_step
from .records import (
    GAP_REL_TOL,
    GAP_TOL,
    MAX_ROOT_ITER,
    RELEASE_TOL,
    TAKEOFF_TOL,
    TWO_PI,
    TWO_PI_INSIDE,
)
from .trig import cos_sin

ONE_THIRD = 1.0 / 3.0
SERIES_STEP_MAX = 0.5
"""Largest e = 2 k f / fp^2 at which ``contact_step`` takes the series of its root."""


@jit_step
def wrap_phase(theta):
    """Reduce a phase to [0, 2 pi)."""
    if 0.0 < theta < TWO_PI_INSIDE:
        # floor(theta / 2 pi) is 0 here, and theta - 2 pi * 0 is theta: the same number as the
        # line below gives, without its division (most phases after a short step)
        return theta
    r = theta - TWO_PI * math.floor(theta / TWO_PI)
    if r >= TWO_PI:  # rounding of the line above for theta just below a multiple of 2 pi
        r -= TWO_PI
    return r


@jit_step
def contact_step(f, fp, curv, m, m3):
    """A step d > 0 from a point u of a flight over which the gap f stays positive.

    Inputs: the gap f > 0 and its slope fp at u, curv = -f''(u) (the gap's curvature at u, as
    evaluated), and bounds over the whole flight: |f''| <= m and |f'''| <= m3.

    The step is the positive root of f + fp d - k d^2 / 2, a lower bound of f(u + d) over it:
    * everywhere with k = m;
    * on [0, D] with k = max(curv, 0) + m3 D / 3, since -f''(u + x) <= max(curv, 0) + m3 x
      there. Where the bead comes down onto the plate (fp < 0) D = f / -fp, where the
      tangent reaches 0; the root of the bound is before it, so the bound holds over the
      whole step. This k is used where it is the smaller.

    Near a simple root the local bound's error is O(d^3), against O(d^2) for m alone: the
    search needs fewer evaluations, most in the chattering, where the flights are short and
    the gap's curvature is far below m. The comparison of the two k is made without the
    division, which far from the contact (after most bead-bead renewals) is then not made.

    With the local k, the root is D g(e), g(e) = 2 / (1 + sqrt(1 + e)), e = 2 k f / fp^2:
    for e <= SERIES_STEP_MAX the step is D times the series of g to e^3, 1 - e/4 + e^2/8 -
    5 e^3/64, which is below g (an alternating series of decreasing terms, stopped after a
    negative one) by at most 7 e^4/128 of it: a step at most 0.4 % shorter than the root,
    and far less near the contact, where e -> 0 with f; for one division where the root
    takes two and a square root, in the chain of dependent operations of every evaluation."""
    kc = curv if curv > 0.0 else 0.0
    k = m
    if fp < 0.0 and m3 * f < 3.0 * (m - kc) * -fp:
        r = 1.0 / -fp
        big_d = f * r
        k = kc + m3 * big_d * ONE_THIRD
        e = 2.0 * k * big_d * r
        if e <= SERIES_STEP_MAX:
            return big_d * (1.0 + e * (-0.25 + e * (0.125 - 0.078125 * e)))
    root = math.sqrt(fp * fp + 2.0 * k * f)
    if fp > 0.0:
        return (fp + root) / k
    return 2.0 * f / (root - fp)


@jit_step
def takeoff_step(fp, curv, m, m3):
    """``contact_step``'s bound for a flight that leaves the plate (f = 0, fp > 0): on
    [0, D] with D = 2 fp / kc, the root of the local quadratic fp d - kc d^2 / 2
    (kc = max(curv, 0)), k = kc + m3 D / 3; the step 2 fp / k where that k is below m, else
    2 fp / m. 2 fp / k is written 6 fp kc / (3 kc^2 + 2 m3 fp): one division."""
    kc = curv if curv > 0.0 else 0.0
    den = 3.0 * kc * kc + 2.0 * m3 * fp
    if den < 3.0 * m * kc:
        return 6.0 * fp * kc / den
    return 2.0 * fp / m


@jit_step
def first_contact(gamma, h, v, theta, s, s_max):
    """First root in [s, s_max] of the gap f(u) = h + v u - u^2/(2 Gamma) - cos(theta + u).

    The caller guarantees f > 0 on (0, s) (for a flight that starts on the plate it makes the
    first step itself, see ``flight_start``). Two exact moves, never a fixed-step scan:

    * while the bead is above the plate's crest (h(u) > 1 >= z) no contact is possible; the
      search jumps to the time the parabola comes down through 1 (a quadratic, solved exactly);
    * elsewhere it steps by ``contact_step``: the curvature f''(u) = cos(theta + u) - 1/Gamma
      at the point and |f'''| <= 1 bound f from below over the step, and |f''| <= M = 1 + 1/Gamma
      where that bound is the weaker one; the step ends where the lower bound reaches 0, so f
      stays positive over it and no root can be skipped. The steps converge cubically onto a
      simple root and geometrically past a near-grazing minimum.

    Guarantee: every u that the search steps over has f(u) > 0 by the bounds above, up to the
    rounding of f itself; a root is reported where f <= tol with tol = GAP_TOL plus GAP_REL_TOL
    times the size of the terms of f (a contact within ~GAP_TOL counts as a collision).

    Returns
    -------
    (root, n_steps, z, vp): root in [s, s_max], or -1.0 if f > 0 on all of [s, s_max], or -2.0
    if the step bound MAX_ROOT_ITER was hit; the plate's position cos(theta + root) and
    velocity -sin(theta + root) at the root (NaN without one), from the evaluation that found
    it, for the impact (cos and sin of each evaluation: ``trig.cos_sin``, inlined).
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
            return -1.0, it, math.nan, math.nan
        c, sn = cos_sin(theta + s)  # inlined (``trig``); the impact takes both at the root
        hb = h + v * s - 0.5 * s * s * inv_g
        f = hb - c
        tol = GAP_TOL + GAP_REL_TOL * (abs(h) + abs(v * s) + 0.5 * s * s * inv_g)
        if f <= tol:
            return s, it, c, -sn
        s += contact_step(f, v - s * inv_g + sn, inv_g - c, m, 1.0)
    return -2.0, MAX_ROOT_ITER, math.nan, math.nan


@jit_step
def flight_start(gamma, h, v, theta):
    """First safe time of a flight that starts at u = 0 in state (h, v), plate phase theta.

    * Bead above the plate (f(0) > 0): 0, the search may start there.
    * Bead on the plate moving away from it (f(0) = 0, f'(0) > 0, just after a bounce): the
      first step from 0 (``takeoff_step``, at most 2 f'(0) / M): f > 0 over it.
    * Bead on the plate moving with it (just released, f = f' = 0): f'' = cos(theta + u) - 1/G
      stays positive until cos comes down through 1/Gamma, so f > 0 until then.
    * Bead on the plate moving into it: 0, the search reports a contact at once.
    """
    return flight_start_from(gamma, h, v, theta, math.cos(theta), -math.sin(theta))


@jit_step
def flight_start_from(gamma, h, v, theta, z, vp):
    """``flight_start`` with the plate's position z = cos(theta) and velocity vp = -sin(theta)
    given, where the caller has them (after an impact): the same numbers, bit for bit
    (v - vp is v + sin(theta) exactly), without computing them again."""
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
