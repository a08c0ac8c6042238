"""The plate's cosine and sine at one phase, together, for the contact search (``flight``).

libm's sincos reduces an argument beyond 2.4 rad with tables in extra precision: about 35 ns
per call on the reference machine, 40 % of a plate collision at Gamma ~ 1.1-1.2 (perf), and
a call, around which every live floating-point value of the search is stored and loaded
again. ``cos_sin`` is inlined instead:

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

from .._jit import jit_step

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
