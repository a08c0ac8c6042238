"""The plate as the event loop sees it: one interface, one module per plate motion.

A plate is a small named tuple whose type says which motion it is: ``Sinusoid`` (the paper's
z = cos theta, module ``sinusoid``) or ``Series`` (a Fourier series, module ``series``). Each
module provides the same operations, and the loop calls them through the functions below, which
numba resolves by the plate's type when it compiles: the loop never tests which plate it has,
and each plate's loop is compiled without the other's code.

===================  ===========================================================================
``state``            (z, z'): the plate's position and velocity at a phase
``contact``          the first contact of a flight in [s, s_max], a ``records.Search``
``flight_start``     where the contact search of a flight that starts now may begin
``release_delay``    how long a bead stuck at a phase stays on the plate, a ``records.Search``
``never_releases``   a stuck bead stays stuck for good
``stuck_integral``   the exact integral of H_b for a bead that moves with the plate
``above``            a state clears the plate by more than GAP_TOL
===================  ===========================================================================

Each operation takes the plate first and gamma second where it needs gravity. Both plates also
carry their ``crest`` (z <= crest) and ``trough`` (z >= trough) as fields. Adding a plate motion
is one module that defines these operations on its own named tuple, and one line in
``IMPLEMENTATIONS``. The safe steps that every contact search takes (``contact_step``,
``takeoff_step``) and the reduction of a phase (``wrap_phase``) are here too: they do not
depend on the plate.
"""

import functools
import importlib
import math
from collections import namedtuple

from numba.extending import overload

from .._jit import jit_step
from .records import TWO_PI, TWO_PI_INSIDE

Sinusoid = namedtuple("Sinusoid", ["crest", "trough"])
"""The plain sinusoid z = cos theta (``sinusoid``); ``SINUSOID`` is the one instance."""
SINUSOID = Sinusoid(1.0, -1.0)

Series = namedtuple("Series", ["harm", "n", "crest", "trough", "m2", "m3", "m4"])
"""A plate z = cos theta + sum_k a_k cos(k theta + phi_k) (``series``): ``harm`` its rows
(k, a_k, phi_k), the first ``n`` in use, and its bounds (``plate_motion.plate_bounds``):
crest = -trough = 1 + sum a_k, |z^(j)| <= m_j."""

IMPLEMENTATIONS = {Sinusoid: "sinusoid", Series: "series"}
"""The module of this package that implements each plate."""


def _operation(inline):
    """Make the stub it decorates an operation of the interface: numba replaces a call of it by
    the function of the same name (and the same arguments) in the module of the plate's type,
    inlined into the caller where ``inline`` (the operations of every event: a call that LLVM
    does not inline costs a few ns, and one collision or renewal makes several), called
    otherwise (those of a stick or a release, as large as they are rare). Called from Python,
    the stub says so."""
    return functools.partial(_register, inline="always" if inline else "never")


def _register(stub, inline):
    name = stub.__name__

    @functools.wraps(stub)
    def resolve(plate, *args):
        module = IMPLEMENTATIONS.get(getattr(plate, "instance_class", None))
        if module is None:
            return None  # not a plate: numba reports no implementation for its type
        return getattr(importlib.import_module(f".{module}", __package__), name).py_func

    @functools.wraps(stub)
    def refuse(*args):
        raise TypeError(f"plate.{name} is an operation of the compiled loop; call the plate "
                        f"module's own function (sinusoid.{name}, series.{name}) from Python")

    overload(refuse, inline=inline)(resolve)
    return refuse


@_operation(inline=True)
def state(plate, theta):
    """(z, z'): the plate's position and velocity at phase theta (units A, A omega)."""


@_operation(inline=True)
def contact(plate, gamma, h, v, theta, s, s_max, z0, vp0, turns):
    """The first contact in [s, s_max] of the flight h + v u - u^2 / (2 Gamma) that starts at
    phase theta, a ``records.Search``. The caller guarantees a positive gap on (0, s)
    (``flight_start``); a contact is a gap of at most GAP_TOL + GAP_REL_TOL times the size of
    its terms, and no root is stepped over. z0, vp0: the plate's position and velocity at
    theta where the caller knows them (NaN: not known), made by ``turns`` rotations
    (``records.Search.turns``); a plate may carry its state along the flight from them."""


@_operation(inline=True)
def flight_start(plate, gamma, h, v, theta, z, vp):
    """The first safe time of a flight that starts now in state (h, v) at phase theta, the plate
    at z with velocity vp there: the gap is positive on (0, start)."""


@_operation(inline=False)
def release_delay(plate, gamma, theta):
    """How long a bead stuck at phase theta stays on the plate, until the plate's downward
    acceleration exceeds g, a ``records.Search`` (SEARCH_NONE, s = inf: never)."""


@_operation(inline=False)
def never_releases(plate, gamma):
    """A stuck bead stays stuck for good: the plate's downward acceleration never exceeds g."""


@_operation(inline=False)
def stuck_integral(plate, gamma, theta, s):
    """The exact integral of H_b over the phases theta to theta + s of a bead that moves with
    the plate."""


@_operation(inline=True)
def above(plate, h, theta):
    """The height h clears the plate at phase theta by more than GAP_TOL."""


# --------------------------------------------------------------------------------------------
# What does not depend on the plate
# --------------------------------------------------------------------------------------------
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
