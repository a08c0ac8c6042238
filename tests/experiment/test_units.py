"""The unit conversions against hand-computed values (the paper's steel bead, nu = 60 Hz)."""

import math

import pytest

from bouncing_bead import units

NU = 60.0


def test_steel_bead_of_10_mm():
    # m = 7800 pi 0.01^3 / 6 = 7.8e-3 pi / 6 kg
    assert units.bead_mass(0.01, 7800.0) == pytest.approx(4.0840704e-3, rel=1e-7)
    with pytest.raises(ValueError, match="must be > 0"):
        units.bead_mass(-0.01, 7800.0)


def test_amplitude_is_gamma_g_over_omega_squared():
    # A = Gamma g / (2 pi nu)^2: 9.81 / (120 pi)^2 = 6.9025056e-5 m at Gamma = 1
    assert units.amplitude(1.0, NU) == pytest.approx(6.9025056e-5, rel=1e-7)
    assert units.amplitude(2.5, NU) == pytest.approx(2.5 * 6.9025056e-5, rel=1e-7)
    assert units.amplitude(1.0, NU, g=1.62) == pytest.approx(1.62 / (120 * math.pi) ** 2)


def test_energy_unit_is_m_g2_over_omega2():
    m = 7800.0 * math.pi * 0.01**3 / 6.0
    assert units.energy_unit(m, NU) == pytest.approx(2.7654703e-6, rel=1e-7)
    # = m g A at Gamma = 1: the unit of Eq. (6), E_k in units of m g^2 / omega^2
    assert units.energy_unit(m, NU) == pytest.approx(m * 9.81 * units.amplitude(1.0, NU))
