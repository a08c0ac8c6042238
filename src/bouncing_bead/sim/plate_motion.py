"""The plate's motion as an input, in plain Python: the Fourier series of Eq. (P1) with its
checks (``PlateMotion``) and the bounds of it that the kernels of ``plate`` use
(``plate_bounds``). Nothing here is compiled: the workflow checks a config's plate at every
Snakemake start without importing numba."""

import math
from dataclasses import dataclass, field

import numpy as np

from .records import TWO_PI


def plate_bounds(harm, n):
    """(crest, m2, m3, m4): z <= crest = 1 + sum a_k and |z^(j)| <= m_j = 1 + sum k^j a_k."""
    crest = 1.0
    m2 = 1.0
    m3 = 1.0
    m4 = 1.0
    for i in range(n):
        k = harm[i, 0]
        a = abs(harm[i, 1])
        crest += a
        m2 += k * k * a
        m3 += k**3 * a
        m4 += k**4 * a
    return crest, m2, m3, m4


SCALAR_TERMS = 7
"""Most harmonics for which ``PlateMotion.derivative`` at one float takes its scalar path (numpy
sums 8 terms or more pairwise, in another order)."""


@dataclass(frozen=True)
class PlateMotion:
    """The plate's displacement as a Fourier series in the drive phase, Eq. (P1).

    Parameters
    ----------
    harmonics : sequence of (k, a_k, phi_k)
        Each harmonic's order k (an integer >= 2), displacement amplitude a_k >= 0 relative to
        the fundamental's, and phase phi_k (radians). Empty: the plain sinusoid cos theta.

    The fundamental must dominate the acceleration, sum k^2 a_k < 1, so that Gamma (the
    fundamental's peak acceleration) names the drive and the plate has one upward stroke per
    period; otherwise ValueError.
    """

    harmonics: tuple = ()
    _k: np.ndarray = field(init=False, repr=False, compare=False)
    _a: np.ndarray = field(init=False, repr=False, compare=False)
    _phi: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        clean = []
        for h in self.harmonics:
            try:
                k, a, phi = h
            except (TypeError, ValueError):
                raise ValueError(f"plate harmonic {h!r}: expected (k, amplitude, phase)") from None
            if isinstance(k, bool) or not float(k).is_integer() or int(k) < 2:
                raise ValueError(f"plate harmonic order k={k!r}: must be an integer >= 2 (k = 1 "
                                 "is the fundamental, amplitude 1 and phase 0 by definition)")
            a, phi = float(a), float(phi)
            if not (math.isfinite(a) and a >= 0):
                raise ValueError(f"plate harmonic k={int(k)}: amplitude {a!r} must be finite "
                                 "and >= 0 (a sign goes into the phase)")
            if not math.isfinite(phi):
                raise ValueError(f"plate harmonic k={int(k)}: phase {phi!r} must be finite")
            clean.append((int(k), a, phi))
        ks = [k for k, _, _ in clean]
        if len(set(ks)) != len(ks):
            raise ValueError(f"plate harmonics: order given twice in {ks}")
        share = sum(k * k * a for k, a, _ in clean)
        if share >= 1.0:
            raise ValueError(f"plate harmonics: sum k^2 a_k = {share:.4g} >= 1; the fundamental "
                             "must dominate the acceleration (sum k^2 a_k < 1)")
        object.__setattr__(self, "harmonics", tuple(clean))
        object.__setattr__(self, "_k", np.array(ks, dtype=float))
        object.__setattr__(self, "_a", np.array([a for _, a, _ in clean]))
        object.__setattr__(self, "_phi", np.array([p for _, _, p in clean]))

    @property
    def is_sinusoid(self):
        return not any(a > 0 for _, a, _ in self.harmonics)

    def derivative(self, theta, order=0):
        """d^order z / d theta^order at theta (a float or an array), Eq. (P1)."""
        # d^n/dtheta^n cos(k theta + phi) = k^n cos(k theta + phi + n pi / 2)
        shift = order * math.pi / 2
        if (isinstance(theta, float) and math.isfinite(theta)
                and len(self.harmonics) <= SCALAR_TERMS):
            return self._derivative_scalar(theta, order, shift)
        out = np.cos(theta + shift)
        if self._k.size:
            th = np.asarray(theta, dtype=float)[..., None]
            out = out + (self._a * self._k**order
                         * np.cos(self._k * th + self._phi + shift)).sum(axis=-1)
        return out

    def _derivative_scalar(self, theta, order, shift):
        """``derivative`` at one float theta with math's functions: the numbers of the array
        code below, bit for bit, ~7x faster (the periodic-orbit searches call it millions of
        times). numpy sums fewer than 8 terms one after the other from the first, as here."""
        out = math.cos(theta + shift)
        if not self.harmonics:
            return np.float64(out)
        total = None
        for k, a, phi in self.harmonics:
            term = a * float(k) ** order * math.cos(float(k) * theta + phi + shift)
            total = term if total is None else total + term
        return np.float64(out + total)

    def state(self, theta):
        """(z, z') at one phase theta, as floats: cos and -sin, the kernel's own numbers, on
        the sinusoid (``derivative`` would give cos(theta + pi/2) for -sin theta)."""
        if self.is_sinusoid:
            return math.cos(theta), -math.sin(theta)
        return float(self.z(theta)), float(self.dz(theta))

    def z(self, theta):
        return self.derivative(theta, 0)

    def dz(self, theta):
        return self.derivative(theta, 1)

    def d2z(self, theta):
        return self.derivative(theta, 2)

    @property
    def accel_bound(self):
        """An upper bound of |z''|: 1 + sum k^2 a_k."""
        return 1.0 + float((self._k**2 * self._a).sum())

    def acceleration_shares(self):
        """{k: k^2 a_k}: each harmonic's share of the acceleration (the fundamental's is 1)."""
        return {k: k * k * a for k, a, _ in self.harmonics}

    def _extremum(self, order, sign, grid=4096):
        """(max of sign * d^order z over a period, where it is): a grid, then a bracketed root
        of the next derivative."""
        from scipy.optimize import brentq
        th = np.linspace(0.0, TWO_PI, grid, endpoint=False)
        f = sign * self.derivative(th, order)
        i = int(np.argmax(f))
        lo, hi = th[i] - TWO_PI / grid, th[i] + TWO_PI / grid
        g = lambda t: sign * float(self.derivative(t, order + 1))  # noqa: E731
        if g(lo) > 0 > g(hi):
            t = brentq(g, lo, hi, xtol=1e-15)
        else:  # the extremum is on a grid point to rounding
            t = th[i]
        return sign * float(self.derivative(t, order)), t % TWO_PI

    def peak_acceleration_ratio(self):
        """max |z''| over a period: the series' true peak acceleration is Gamma times this."""
        return max(self._extremum(2, 1.0)[0], self._extremum(2, -1.0)[0])

    def upstroke(self):
        """(theta_a, theta_peak, theta_b): the plate moves up (z' > 0) on (theta_a, theta_b),
        fastest at theta_peak (theta_a < theta_peak < theta_b < theta_a + 2 pi)."""
        from scipy.optimize import brentq
        vmax, peak = self._extremum(1, 1.0)
        th = np.linspace(peak, peak + TWO_PI, 4097)
        s = np.sign(self.dz(th))
        changes = np.flatnonzero(s[:-1] != s[1:])
        if len(changes) != 2:
            raise ValueError("plate harmonics: the plate velocity changes sign "
                             f"{len(changes)} times per period; only one upward stroke per "
                             "period is supported")
        f = lambda t: float(self.dz(t))  # noqa: E731
        b = brentq(f, th[changes[0]], th[changes[0] + 1], xtol=1e-15)
        a = brentq(f, th[changes[1]], th[changes[1] + 1], xtol=1e-15) - TWO_PI
        return a, peak, b
