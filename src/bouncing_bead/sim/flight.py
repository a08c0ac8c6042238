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
    rounding of f itself; a root is reported where f <= tol with tol = GAP_TOL plus GAP_REL_TOL
    times the size of the terms of f (a contact within ~GAP_TOL counts as a collision).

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
        # the cosine and the sine in one block, before the test that may not need the sine:
        # the compiler then makes them one sincos call (~15 ns less per step than a sine
        # computed after the test; the same numbers)
        c = math.cos(theta + s)
        sn = math.sin(theta + s)
        hb = h + v * s - 0.5 * s * s * inv_g
        f = hb - c
        tol = GAP_TOL + GAP_REL_TOL * (abs(h) + abs(v * s) + 0.5 * s * s * inv_g)
        if f <= tol:
            return s, it
        fp = v - s * inv_g + sn
        root = math.sqrt(fp * fp + 2.0 * m * f)
        if fp > 0.0:
            s += (fp + root) / m
        else:
            s += 2.0 * f / (root - fp)
    return -2.0, MAX_ROOT_ITER


@jit_step
def flight_start(gamma, h, v, theta):
    """First safe time of a flight that starts at u = 0 in state (h, v), plate phase theta.

    * Bead above the plate (f(0) > 0): 0, the search may start there.
    * Bead on the plate moving away from it (f(0) = 0, f'(0) > 0, just after a bounce): the
      bound of ``first_contact`` gives f > 0 on (0, 2 f'(0) / M).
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
        return 2.0 * fp0 / (1.0 + 1.0 / gamma)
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
