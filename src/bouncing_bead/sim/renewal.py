"""Bead-bead collisions: the paper's renewal of the bead's phase and velocity at fixed energy."""

import math

from .._jit import jit, jit_step
from .plate import plate_derivative
from .records import GAP_TOL, MAX_RENEWAL_TRIES, TWO_PI
from .rng import rng_uniform


@jit_step
def above_plate(h, theta):
    """h - cos(theta) > GAP_TOL, without the cosine above the crest: cos <= 1 and rounding is
    monotone, so h - 1 > GAP_TOL implies h - cos(theta) > GAP_TOL as computed (the same
    decision, bit for bit)."""
    return h - 1.0 > GAP_TOL or h - math.cos(theta) > GAP_TOL


@jit_step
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
    unchanged with accepted = False (counted by the caller). An accepted state has
    h - cos(theta) > GAP_TOL: its flight may start its contact search at once (``flight_start``
    gives 0 for it).
    """
    e = big_h if big_h >= 0.0 else big_h + 1.0
    vmax = math.sqrt(2.0 * max(e, 0.0) / gamma)
    for _ in range(MAX_RENEWAL_TRIES):
        th = TWO_PI * rng_uniform(rng)
        vv = vmax * (2.0 * rng_uniform(rng) - 1.0)
        hh = big_h - 0.5 * gamma * vv * vv
        if above_plate(hh, th):
            return th, hh, vv, True
    return theta, h, v, False


@jit
def renew_series(big_h, gamma, theta, h, v, rng, harm, n, crest):
    """``renew`` over a plate with harmonics (``harm``, ``n`` rows, ``crest`` its bound of
    ``plate_motion.plate_bounds``): its position z(phase) for cos(phase), and -crest for the
    trough -1 (the widest interval of heights above it when H_b < 0). The same draws, in the
    same order, as ``renew``."""
    e = big_h if big_h >= 0.0 else big_h + crest
    vmax = math.sqrt(2.0 * max(e, 0.0) / gamma)
    for _ in range(MAX_RENEWAL_TRIES):
        th = TWO_PI * rng_uniform(rng)
        vv = vmax * (2.0 * rng_uniform(rng) - 1.0)
        hh = big_h - 0.5 * gamma * vv * vv
        if hh - plate_derivative(harm, n, th, 0) > GAP_TOL:
            return th, hh, vv, True
    return theta, h, v, False
