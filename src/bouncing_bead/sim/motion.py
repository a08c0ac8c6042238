"""The plate and the impact law as the event loop sees them, from a run's PARAMS record.

Each function takes ``plate``: None for the plain sinusoid, whose closed forms (``flight``) it
then uses (the paper's model: its numbers are those of the closed forms, bit for bit), or the
run's harmonics (rows (k, a_k, phi_k), p.n_harmonics of them), whose series' searches
(``plate``) it uses. ``plate is None`` is decided when numba compiles, not at each event: the
loop is compiled once for the sinusoid, without the series' code, and once for a series, each
only when first called (``loop`` passes it down from the entry points); the impact law is the run's
constant eps or the law of ``restitution``. The series' bounds (p.plate_crest, p.plate_m2..m4)
are computed once per run by the caller that builds the record (``plate_motion.plate_bounds``).
"""

import math

from .._jit import jit, jit_step
from .flight import first_contact, flight_start, flight_start_from, release_delay, stuck_integral
from .plate import (
    plate_pair,
    series_first_contact,
    series_flight_start,
    series_release_delay,
    series_stuck_integral,
)
from .records import LAW_CONSTANT
from .restitution import OUT_OF_RANGE, VISCO_C2_OVER_C1_SQ, VISCO_X_MAX


@jit_step
def plate_state(p, plate, theta):
    """(z, z'): the plate's position and velocity at phase theta (units A, A omega)."""
    # the sinusoid's two values first, in one block: the compiler computes them as one
    # sincos (branching before them cost ~7 % of a collision on the sinusoid)
    z = math.cos(theta)
    vp = -math.sin(theta)
    if plate is not None:
        z, vp = plate_pair(plate, p.n_harmonics, theta, 0)
    return z, vp


@jit_step
def contact(p, plate, h, v, theta, s, s_max):
    """The first contact of a flight in [s, s_max] (``flight.first_contact``'s contract)."""
    if plate is None:
        return first_contact(p.gamma, h, v, theta, s, s_max)
    return series_first_contact(p.gamma, plate, p.n_harmonics, p.plate_crest,
                                p.plate_m2, p.plate_m3, h, v, theta, s, s_max)


@jit_step
def safe_start(p, plate, h, v, theta):
    """Where the contact search of a flight that starts now may begin (``flight_start``)."""
    if plate is None:
        return flight_start(p.gamma, h, v, theta)
    return series_flight_start(p.gamma, plate, p.n_harmonics, p.plate_m2, p.plate_m3,
                               p.plate_m4, h, v, theta)


@jit_step
def safe_start_from(p, plate, h, v, theta, z, vp):
    """``safe_start`` where the plate's position z and velocity vp at theta are known."""
    if plate is None:
        return flight_start_from(p.gamma, h, v, theta, z, vp)
    return series_flight_start(p.gamma, plate, p.n_harmonics, p.plate_m2, p.plate_m3,
                               p.plate_m4, h, v, theta)


@jit
def time_to_release(p, plate, theta):
    """Time a bead stuck at phase theta stays on the plate: until the plate's downward
    acceleration exceeds g. Infinite if it never does; -2.0 if a search hit its bound."""
    if plate is None:
        return release_delay(p.gamma, theta)
    return series_release_delay(p.gamma, plate, p.n_harmonics, p.plate_m3, p.plate_m4,
                                theta)


@jit
def stuck_area(p, plate, theta, s):
    """Exact integral of H_b over the plate phase from theta to theta + s for a stuck bead."""
    if plate is None:
        return stuck_integral(p.gamma, theta, s)
    return series_stuck_integral(p.gamma, plate, p.n_harmonics, theta, s)


@jit
def never_released(p, plate):
    """A stuck bead stays stuck for good: the plate's downward acceleration never exceeds g."""
    if plate is None:
        return p.gamma <= 1.0
    return time_to_release(p, plate, 0.0) == math.inf


@jit_step
def restitution(p, u):
    """The restitution coefficient of an impact at relative speed u (units of A omega), before
    the impact noise; negative (``restitution.OUT_OF_RANGE``) outside the law's range."""
    if p.law == LAW_CONSTANT:
        return p.eps
    return impact_eps(p.law, p.law_b, p.eps, p.gamma, u)


@jit
def impact_eps(law, b, eps, gamma, u):
    """Restitution of an impact at relative speed u = v_plate - v_bead_in >= 0 (units of
    A omega): ``eps`` for LAW_CONSTANT; for LAW_VISCOELASTIC eps(w) of Eq. (V1) with
    w = gamma u (a negative u, a rounding of a grazing impact, counts as 0), or OUT_OF_RANGE
    (-1.0) where b w^{1/5} >= VISCO_X_MAX."""
    if law == LAW_CONSTANT:
        return eps
    w = gamma * max(u, 0.0)
    x = b * w**0.2
    if x >= VISCO_X_MAX:
        return OUT_OF_RANGE
    return 1.0 - x + VISCO_C2_OVER_C1_SQ * x * x
