"""The impact law of the kernel: a constant restitution or the viscoelastic law.

The law is handed to the kernel as a code (``LAW_CONSTANT``, ``LAW_VISCOELASTIC``) and the one
parameter b of the viscoelastic law, Eq. (V1) of ``analysis.periodic``:
    eps(w) = 1 - x + (3/5) x^2,  x = b w^{1/5},  w = Gamma u
with u = v_plate - v_bead the relative impact speed in the kernel's units (A omega), so that w
is in units of g / omega. ``law_parameters`` builds (code, b) from a spec, ``impact_eps``
evaluates the law in the kernel. The codes live with the kernel's others in ``records``; this
module is the home of the law's constants, which ``analysis.periodic`` imports from here.
"""

import math
from collections.abc import Mapping

from .._jit import jit
from .records import LAW_CONSTANT, LAW_VISCOELASTIC

VISCO_C2_OVER_C1_SQ = 3.0 / 5.0
"""gamma_2 / gamma_1^2 of the viscoelastic law (Ramirez et al. 1999, C_2 = (3/5) C_1^2)."""
VISCO_X_MAX = 5.0 / 6.0
"""The truncated series 1 - x + (3/5) x^2 decreases with the speed for x = b w^{1/5} below
this (eps > 7/12 there); beyond it the law is not used."""
OUT_OF_RANGE = -1.0
"""What ``impact_eps`` returns for an impact speed beyond the viscoelastic series' range."""

_KEYS = {"constant": ("law",), "viscoelastic": ("law", "eps_ref", "u_ref")}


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


def _positive(value, name):
    """``value`` as a finite float > 0, or ValueError naming it."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"restitution law: {name}={value!r} must be a number") from None
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"restitution law: {name}={value!r} must be finite and > 0")
    return x


def law_parameters(spec, nu=None, g=None):
    """(law_code, b) of an impact-law spec, for ``impact_eps``.

    ``spec``: {'law': 'constant'} (the run's eps is the coefficient; b = 0) or
    {'law': 'viscoelastic', 'eps_ref': e, 'u_ref': speed in m/s (optional)}: the law with
    eps = e at the reference speed, u_ref converted to w_ref = u_ref 2 pi nu / g (units of
    g/omega) with the drive frequency ``nu`` (Hz) and gravity ``g`` (m/s^2); without u_ref, at
    ``periodic.ViscoelasticRestitution.reference_speed(e)`` (the period-1 impact speed of the
    sinusoid). ValueError for a spec outside these forms.
    """
    from ..analysis import periodic  # periodic imports this module: no cycle at import

    if not isinstance(spec, Mapping):
        raise ValueError(f"restitution law spec {spec!r}: expected a mapping with key 'law'")
    law = spec.get("law")
    if law not in _KEYS:
        raise ValueError(f"restitution law: 'law'={law!r} must be one of {sorted(_KEYS)}")
    extra = sorted(set(spec) - set(_KEYS[law]))
    if extra:
        hint = " (the constant law's eps is the run's 'eps')" if law == "constant" else ""
        raise ValueError(f"restitution law {law!r}: unknown key(s) {extra}; allowed: "
                         f"{list(_KEYS[law])}{hint}")
    if law == "constant":
        return LAW_CONSTANT, 0.0
    if "eps_ref" not in spec:
        raise ValueError("restitution law 'viscoelastic': key 'eps_ref' (eps at the reference "
                         "speed, in (7/12, 1]) is required")
    w_ref = None
    if spec.get("u_ref") is not None:
        u_ref = _positive(spec["u_ref"], "'u_ref' (m/s)")
        if nu is None or g is None:
            raise ValueError("restitution law 'viscoelastic': 'u_ref' (m/s) needs the drive "
                             "frequency nu (Hz) and gravity g (m/s^2) to convert it")
        w_ref = u_ref * 2.0 * math.pi * _positive(nu, "nu (Hz)") / _positive(g, "g (m/s^2)")
    try:
        eps_ref = float(spec["eps_ref"])
    except (TypeError, ValueError):
        raise ValueError(f"restitution law 'viscoelastic': 'eps_ref'={spec['eps_ref']!r} must "
                         "be a number") from None
    visco = periodic.restitution_law({"law": "viscoelastic", "eps_ref": eps_ref, "w_ref": w_ref})
    return LAW_VISCOELASTIC, visco.b
