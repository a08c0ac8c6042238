"""The published values of Geminard & Laroche, Phys. Rev. E 68, 031305 (2003): the one home of
every number the reproduction compares with (the fits, the figures and the report import them;
nothing here is used to compute a result).

- Eq. (3), nu_c = 0: <E> = a (m g^2/omega^2) (Gamma - Gamma_s) Gamma / ((1 - eps) + b (1 - eps)^2),
  with a, b, Gamma_s and the ranges of Gamma and eps in which it holds;
- Eq. (7): Gamma_s = Gamma_s0 exp(-nu_c / nu_c*), with nu_c* = c (1 - eps)^p nu;
- Eq. (8): a = a* + (a0 - a*) exp(-nu_c / nu_c*);
- Fig. 3 (experiment): the Gamma at which the bead locks on, or leaves, an orbit of the ramp.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Published:
    """A value as printed in the paper, its printed error (None: none given) and where."""

    value: float
    error: float | None
    where: str


@dataclass(frozen=True)
class Threshold:
    """A transition Gamma of the experiment's ramp (direction 'down' or 'up'), as read in the
    paper (no error given)."""

    gamma: float
    direction: str
    where: str


# The constants of the fits, in the order of the constants table (name: as in the tables).
CONSTANTS = {
    "a0": Published(3.8, 0.1, "below Eq. (3): a = a^0 = 3.8 +- 0.1 (simulations, nu_c = 0)"),
    "b": Published(4.45, 0.02, "below Eq. (3): b = 4.45 +- 0.02 (simulations, nu_c = 0)"),
    "Gamma_s0": Published(0.85, 0.01, "below Eq. (3): Gamma_s = Gamma_s^0 = 0.85 +- 0.01; "
                                      "abstract: it does not depend on eps"),
    "nu_c_star_prefactor": Published(1.4, 0.3, "below Eq. (7): nu_c* = (1.4 +- 0.3) "
                                               "(1 - eps)^(1.5 +- 0.1) nu"),
    "nu_c_star_exponent": Published(1.5, 0.1, "below Eq. (7): nu_c* = (1.4 +- 0.3) "
                                              "(1 - eps)^(1.5 +- 0.1) nu"),
    "a_star": Published(1.7, 0.1, "below Eq. (8): a* = 1.7 +- 0.1, with the nu_c* of Eq. (7)"),
}

# Below Eq. (8): "successfully described to within 10% by Eq. (3) for eps in [0.7, 0.95] and
# Gamma in [1.0, 2.5] (Fig. 5)".
EQ3_GAMMA_RANGE = (1.0, 2.5)
EQ3_EPS_RANGE = (0.7, 0.95)

# The hysteresis of the experiment's ramp, text beside Fig. 3 (nu = 60 Hz, eps = 0.88).
THRESHOLDS = {
    "lock_k2": Threshold(1.5, "down", "Fig. 3 text: decreasing Gamma, the bead synchronizes "
                                      "for Gamma ~ 1.5, then follows k = 2"),
    "lock_k1": Threshold(0.7, "down", "Fig. 3 text: k = 2 down to Gamma ~ 0.7; below 0.7 k = 1"),
    "stick": Threshold(0.2, "down", "Fig. 3 text: k = 1 down to Gamma_1 ~ 0.2, below which the "
                                    "bead sticks to the plate"),
    "leave_k1": Threshold(1.07, "up", "Fig. 3 text: increasing Gamma, the bead leaves k = 1 "
                                      "(energy grows as Eq. (1)) above Gamma > 1.07"),
}


def value(name):
    """The published value of constant ``name``."""
    return CONSTANTS[name].value
