"""Physical units of the experiment (SI), the one home of the conversions between the
simulator's dimensionless units (lengths in A, times in 1/omega) and the lab's.

* ``bead_mass``: m = rho pi D^3 / 6 of a sphere;
* ``amplitude``: the plate's vibration amplitude A = Gamma g / omega^2, omega = 2 pi nu, from
  the paper's definition Gamma = A omega^2 / g;
* ``energy_unit``: m g^2 / omega^2, the unit of the energies of Eqs. (3) and (6).
"""

from __future__ import annotations

import math

G = 9.81
"""Gravity (m/s^2), the default of every conversion (the config's ``experiment.g``)."""


def bead_mass(diameter, density):
    """Mass (kg) of a sphere of ``diameter`` (m) and ``density`` (kg/m^3)."""
    if diameter <= 0 or density <= 0:
        raise ValueError(f"diameter and density must be > 0, got {diameter!r}, {density!r}")
    return density * math.pi * diameter**3 / 6.0


def amplitude(gamma, nu, g=G):
    """Vibration amplitude A = Gamma g / omega^2 (m) at frequency ``nu`` (Hz)."""
    return gamma * g / (2.0 * math.pi * nu) ** 2


def energy_unit(mass, nu, g=G):
    """m g^2 / omega^2 (J), the unit of Eqs. (3) and (6)."""
    return mass * g**2 / (2.0 * math.pi * nu) ** 2
