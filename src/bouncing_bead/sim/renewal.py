"""Bead-bead collisions: the paper's renewal of the bead's phase and velocity at fixed energy."""

import math

from .._jit import jit_step
from . import plate as plates
from .records import MAX_RENEWAL_TRIES, TWO_PI
from .rng import rng_uniform


@jit_step
def renew(plate, big_h, gamma, theta, h, v, rng):
    """Bead-bead collision: keep the energy H_b, draw the plate phase and the bead velocity.

    The phase is uniform in [0, 2 pi) and v uniform in [-sqrt(2 H_b / Gamma), +sqrt(2 H_b / G)]
    (the paper prints the left bound as -sqrt(2 H_b)/Gamma, a misprint: the two bounds must be
    opposite for the height h = H_b - Gamma v^2 / 2 to stay real on both sides). A draw that puts
    the bead below the plate (``plate.above``) is rejected and drawn again: this keeps the
    paper's distribution, conditioned on a physical state, and keeps H_b exactly. For H_b < 0 (a
    slow bead near the plate's trough) the paper's interval is empty; the velocity is then drawn
    in [-sqrt(2 (H_b - trough) / Gamma), +...], the widest interval whose heights stay above the
    plate's trough (-1 for the sinusoid).

    Returns (theta, h, v, accepted); after MAX_RENEWAL_TRIES rejections the state is returned
    unchanged with accepted = False (counted by the caller). An accepted state clears the plate
    by GAP_TOL: its flight may start its contact search at once (``plate.flight_start`` gives 0
    for it).
    """
    e = big_h if big_h >= 0.0 else big_h - plate.trough
    vmax = math.sqrt(2.0 * max(e, 0.0) / gamma)
    for _ in range(MAX_RENEWAL_TRIES):
        th = TWO_PI * rng_uniform(rng)
        vv = vmax * (2.0 * rng_uniform(rng) - 1.0)
        hh = big_h - 0.5 * gamma * vv * vv
        if plates.above(plate, hh, th):
            return th, hh, vv, True
    return theta, h, v, False
