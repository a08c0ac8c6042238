"""The impact law: a constant restitution or the viscoelastic law, as inputs, in plain Python.

The law is handed to the kernel as a code (``LAW_CONSTANT``, ``LAW_VISCOELASTIC``) and the one
parameter b of the viscoelastic law, Eq. (V1) (``ViscoelasticRestitution``):
    eps(w) = 1 - x + (3/5) x^2,  x = b w^{1/5},  w = Gamma u
with u = v_plate - v_bead the relative impact speed in the kernel's units (A omega), so that w
is in units of g / omega. ``law_parameters`` builds (code, b) from a spec; ``impact_eps`` is
the law itself, once: the kernel compiles it (``loop.impact``), and the classes below, the laws
as inputs (their checks, their physical units, which ``analysis.periodic`` uses too), call it.
The codes live with the kernel's others in ``records``. Nothing here is compiled on import: the
workflow checks a config's law at every Snakemake start without importing numba.
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass

from .records import LAW_CONSTANT, LAW_VISCOELASTIC, TWO_PI

VISCO_C2_OVER_C1_SQ = 3.0 / 5.0
"""gamma_2 / gamma_1^2 of the viscoelastic law (Ramirez et al. 1999, C_2 = (3/5) C_1^2)."""
VISCO_X_MAX = 5.0 / 6.0
"""The truncated series 1 - x + (3/5) x^2 decreases with the speed for x = b w^{1/5} below
this (eps > 7/12 there); beyond it the law is not used."""


def impact_eps(law, b, eps, gamma, u):
    """Restitution of an impact at relative speed u = v_plate - v_bead_in >= 0 (units of
    A omega): ``eps`` for LAW_CONSTANT; for LAW_VISCOELASTIC eps(w) of Eq. (V1) with
    w = gamma u (a negative u, a rounding of a grazing impact, counts as 0), or NaN (no
    coefficient) where x = b w^{1/5} >= VISCO_X_MAX, beyond the range of the series.

    Plain Python that numba compiles into the kernel (``loop.impact``); with gamma = 1 it takes
    w itself (``ViscoelasticRestitution``)."""
    if law == LAW_CONSTANT:
        return eps
    w = gamma * max(u, 0.0)
    x = b * w**0.2
    if x >= VISCO_X_MAX:
        return math.nan
    return 1.0 - x + VISCO_C2_OVER_C1_SQ * x * x

_KEYS = {"constant": ("law",), "viscoelastic": ("law", "u_ref")}


def _positive(value, name):
    """``value`` as a finite float > 0, or ValueError naming it."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"restitution law: {name}={value!r} must be a number") from None
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"restitution law: {name}={value!r} must be finite and > 0")
    return x


def law_parameters(spec, eps, nu=None, g=None):
    """(law_code, b) of a run's impact law, for ``impact_eps``.

    ``spec``: None or {'law': 'constant'} (eps is the coefficient; b = 0), or
    {'law': 'viscoelastic', 'u_ref': speed in m/s (optional)}: the law with eps(u_ref) = eps,
    the run's own eps, so that a sweep over eps stays a sweep over the restitution at one
    speed. u_ref is converted to w_ref = u_ref 2 pi nu / g (units of g/omega) with the drive
    frequency ``nu`` (Hz) and gravity ``g`` (m/s^2); without it the anchor is the period-1
    impact speed of the sinusoid at constant eps, ``ViscoelasticRestitution.reference_speed``.
    ValueError naming the key for a spec outside these forms.
    """
    if spec is None:
        return LAW_CONSTANT, 0.0
    if not isinstance(spec, Mapping):
        raise ValueError(f"restitution {spec!r}: expected a mapping with key 'law' "
                         f"({' or '.join(repr(k) for k in _KEYS)})")
    spec = {k: v for k, v in spec.items() if v is not None}  # a null key is an unset one
    law = spec.get("law")
    if law not in _KEYS:
        raise ValueError(f"restitution: 'law'={law!r} must be one of {sorted(_KEYS)}")
    extra = sorted(set(spec) - set(_KEYS[law]))
    if extra:
        hint = (" (the law is anchored at the run's eps: eps(u_ref) = eps)"
                if "eps_ref" in extra or "eps" in extra else "")
        raise ValueError(f"restitution {law!r}: unknown key(s) {extra}; allowed: "
                         f"{list(_KEYS[law])}{hint}")
    if law == "constant":
        return LAW_CONSTANT, 0.0
    w_ref = None
    if spec.get("u_ref") is not None:
        u_ref = _positive(spec["u_ref"], "restitution.u_ref (m/s)")
        if nu is None or g is None:
            raise ValueError("restitution 'viscoelastic' with u_ref (m/s) needs the drive "
                             "frequency nu (Hz) and gravity g (m/s^2) to convert it")
        w_ref = u_ref * TWO_PI * _positive(nu, "nu (Hz)") / _positive(g, "g (m/s^2)")
    return LAW_VISCOELASTIC, ViscoelasticRestitution.from_anchor(float(eps), w_ref).b


# --------------------------------------------------------------------------------------------
# The laws as inputs (plain Python)
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ConstantRestitution:
    """eps(u) = eps, in [0, 1) (Eq. 2 of the paper)."""

    eps: float

    def __post_init__(self):
        if not (math.isfinite(self.eps) and 0.0 <= self.eps < 1.0):
            raise ValueError(f"restitution eps={self.eps!r}: must be in [0, 1)")

    def __call__(self, w):
        return self.eps

    def derivative(self, w):
        return 0.0

    def describe(self):
        return {"law": "constant", "eps": self.eps}


@dataclass(frozen=True)
class ViscoelasticRestitution:
    """The viscoelastic law of Ramirez, Poschel, Brilliantov & Schwager, Phys. Rev. E 60, 4465
    (1999), to its second order.

    Physical units (u the normal impact speed relative to the plate, m/s):
        eps(u) = 1 - gamma_1 u^{1/5} + gamma_2 u^{2/5} -+ ...,  gamma_2 = (3/5) gamma_1^2
    (their C_1 = 1.15344, C_2 = 0.79826 = (3/5) C_1^2, with gamma_1 = C_1 A alpha^{2/5}, A the
    dissipative constant and alpha the elastic one of the Hertz contact), so that the law has
    the one material parameter gamma_1, in (s/m)^{1/5}.

    In units of g/omega (w = u omega / g = Gamma u_kernel, u_kernel in units of A omega), Eq. (V1):
        eps(w) = 1 - b w^{1/5} + (3/5) b^2 w^{2/5},  b = gamma_1 (g / omega)^{1/5}
    and in the kernel's units eps = 1 - b (Gamma u)^{1/5} + (3/5) b^2 (Gamma u)^{2/5}.

    The truncated series is used where it decreases with the speed, x = b w^{1/5} < 5/6
    (eps > 7/12); a speed beyond that raises ValueError. ``from_anchor`` fixes b by eps at a
    reference speed; ``gamma1(nu, g)`` gives gamma_1 in SI units.
    """

    b: float

    def __post_init__(self):
        if not (math.isfinite(self.b) and self.b >= 0.0):
            raise ValueError(f"viscoelastic law: b={self.b!r} must be finite and >= 0")

    @staticmethod
    def reference_speed(eps_ref):
        """The impact speed of the period-1 orbit on the sinusoid at constant eps_ref, in units of
        g/omega: pi + Gamma_1 = 2 pi / (1 + eps_ref) (independent of Gamma)."""
        return TWO_PI / (1.0 + eps_ref)

    @classmethod
    def from_anchor(cls, eps_ref, w_ref=None):
        """The law with eps(w_ref) = eps_ref exactly (w_ref in units of g/omega; default: the
        period-1 impact speed of the sinusoid, ``reference_speed(eps_ref)``)."""
        if not (math.isfinite(eps_ref) and 7.0 / 12.0 < eps_ref <= 1.0):
            raise ValueError(f"viscoelastic law: eps_ref={eps_ref!r} must be in (7/12, 1], "
                             "where the second-order series decreases with the speed")
        if w_ref is None:
            w_ref = cls.reference_speed(eps_ref)
        if not (math.isfinite(w_ref) and w_ref > 0):
            raise ValueError(f"viscoelastic law: reference speed {w_ref!r} must be > 0")
        c = VISCO_C2_OVER_C1_SQ
        # the small root of 1 - x + c x^2 = eps_ref, written to keep its digits as x -> 0
        disc = 1.0 - 4.0 * c * (1.0 - eps_ref)
        x = 2.0 * (1.0 - eps_ref) / (1.0 + math.sqrt(disc))
        return cls(x / w_ref**0.2)

    @classmethod
    def from_gamma1(cls, gamma1, nu, g):
        """The law of gamma_1 (in (s/m)^{1/5}) at drive frequency nu (Hz) and gravity g (m/s^2)."""
        return cls(gamma1 * (g / (TWO_PI * nu)) ** 0.2)

    def sinusoid_impact_speed(self, k):
        """The impact speed w_k (units of g/omega) of the period-k orbit on the sinusoid: the root
        of w = pi k + Gamma_k(eps(w)) = 2 pi k / (1 + eps(w)), the same at every Gamma."""
        from scipy.optimize import brentq

        f = lambda w: w - TWO_PI * k / (1.0 + self(w))  # noqa: E731
        return brentq(f, math.pi * k, TWO_PI * k, xtol=1e-15)

    def gamma1(self, nu, g):
        """gamma_1 in (s/m)^{1/5} at drive frequency nu (Hz) and gravity g (m/s^2)."""
        return self.b * (TWO_PI * nu / g) ** 0.2

    def _out_of_range(self, w):
        return ValueError(f"viscoelastic law: impact speed w={w!r} (units of g/omega) is "
                          "beyond the range of the second-order series (b w^{1/5} < 5/6)")

    def __call__(self, w):
        e = impact_eps(LAW_VISCOELASTIC, self.b, math.nan, 1.0, w)
        if math.isnan(e):
            raise self._out_of_range(w)
        return e

    def derivative(self, w):
        """d eps / d w."""
        x = self.b * w**0.2
        if x >= VISCO_X_MAX:
            raise self._out_of_range(w)
        return (-1.0 + 2.0 * VISCO_C2_OVER_C1_SQ * x) * 0.2 * x / w

    def describe(self):
        return {"law": "viscoelastic", "b": self.b}


def restitution_law(spec):
    """An impact law from a mapping: {'law': 'constant', 'eps': e} or {'law': 'viscoelastic',
    'eps_ref': e, 'w_ref': speed in g/omega (optional)} or {'law': 'viscoelastic',
    'gamma1': (s/m)^{1/5}, 'nu': Hz, 'g': m/s^2}."""
    law = spec.get("law")
    if law == "constant":
        return ConstantRestitution(float(spec["eps"]))
    if law == "viscoelastic":
        if "gamma1" in spec:
            return ViscoelasticRestitution.from_gamma1(float(spec["gamma1"]),
                                                       float(spec["nu"]), float(spec["g"]))
        return ViscoelasticRestitution.from_anchor(float(spec["eps_ref"]), spec.get("w_ref"))
    raise ValueError(f"restitution law {law!r}: must be 'constant' or 'viscoelastic'")
