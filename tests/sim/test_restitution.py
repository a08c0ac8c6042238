"""The kernel's impact law against the reference laws of ``analysis.periodic``."""

import math
import subprocess
import sys

import numpy as np
import pytest

from bouncing_bead.sim import restitution as R
from bouncing_bead.sim.loop import law_eps as impact_eps
from bouncing_bead.sim.restitution import ViscoelasticRestitution


def test_constant_law_returns_eps_at_every_speed():
    for u in (0.0, 0.3, 5.0, 1e6):
        assert impact_eps(R.LAW_CONSTANT, 0.4, 0.83, 2.5, u) == 0.83


def test_viscoelastic_law_is_periodic_law():
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(300):
        b = rng.uniform(0.0, 0.3)
        gamma = rng.uniform(0.5, 5.0)
        u = rng.exponential(3.0)
        law = ViscoelasticRestitution(b)
        got = impact_eps(R.LAW_VISCOELASTIC, b, 0.5, gamma, u)
        if b * (gamma * u) ** 0.2 < 5 / 6:
            assert got == pytest.approx(law(gamma * u), abs=1e-15)
            checked += 1
    assert checked > 250
    assert impact_eps(R.LAW_VISCOELASTIC, 0.2, 0.5, 2.0, 0.0) == 1.0  # elastic at rest
    assert impact_eps(R.LAW_VISCOELASTIC, 0.2, 0.5, 2.0, -1e-17) == 1.0  # rounding of a graze


def test_speed_beyond_the_series_range_gives_minus_one():
    b, gamma = 0.5, 2.0
    w_max = (5 / 6 / b) ** 5  # x = 5/6 here
    for w in (w_max * (1 + 1e-12), 2 * w_max, 1e9):
        assert math.isnan(impact_eps(R.LAW_VISCOELASTIC, b, 0.5, gamma, w / gamma))
        with pytest.raises(ValueError, match="beyond the range"):
            ViscoelasticRestitution(b)(w)
    below = impact_eps(R.LAW_VISCOELASTIC, b, 0.5, gamma, w_max * (1 - 1e-9) / gamma)
    assert below == pytest.approx(7 / 12, abs=1e-9)  # eps at the edge: 1 - 5/6 + (3/5)(25/36)


def test_law_parameters_build_the_law_anchored_at_the_runs_eps():
    assert R.law_parameters(None, 0.7) == (R.LAW_CONSTANT, 0.0)
    assert R.law_parameters({"law": "constant"}, 0.7) == (R.LAW_CONSTANT, 0.0)
    code, b = R.law_parameters({"law": "viscoelastic"}, 0.88)
    assert code == R.LAW_VISCOELASTIC
    w1 = 2 * math.pi / 1.88  # the period-1 impact speed of the sinusoid at eps = 0.88
    assert ViscoelasticRestitution(b)(w1) == pytest.approx(0.88, abs=1e-15)
    # a reference speed in m/s at nu = 50 Hz, g = 9.81: w = u 2 pi nu / g
    code, b = R.law_parameters({"law": "viscoelastic", "u_ref": 0.2}, 0.9, nu=50.0, g=9.81)
    w_ref = 0.2 * 2 * math.pi * 50.0 / 9.81
    assert impact_eps(code, b, 0.0, 1.0, w_ref) == pytest.approx(0.9, abs=1e-15)
    # and gamma_1 in SI units makes the same law at that speed
    g1 = ViscoelasticRestitution(b).gamma1(50.0, 9.81)
    assert 1 - g1 * 0.2**0.2 + 0.6 * g1**2 * 0.2**0.4 == pytest.approx(0.9, abs=1e-12)
    # u_ref None: the default anchor
    assert R.law_parameters({"law": "viscoelastic", "u_ref": None}, 0.88) == (
        R.law_parameters({"law": "viscoelastic"}, 0.88))


@pytest.mark.parametrize("spec, eps, kwargs, match", [
    ([("law", "constant")], 0.9, {}, "expected a mapping"),
    ({}, 0.9, {}, "'law'=None must be one of"),
    ({"law": "hertz"}, 0.9, {}, "'law'='hertz' must be one of"),
    ({"law": "constant", "eps": 0.9}, 0.9, {}, r"unknown key\(s\) \['eps'\].*run's eps"),
    ({"law": "viscoelastic", "eps_ref": 0.9}, 0.9, {}, r"unknown key\(s\) \['eps_ref'\]"),
    ({"law": "viscoelastic", "w_ref": 3.0}, 0.9, {}, r"unknown key\(s\) \['w_ref'\]"),
    ({"law": "viscoelastic"}, 0.5, {}, "eps_ref=0.5 must be in"),
    ({"law": "viscoelastic", "u_ref": 0.2}, 0.9, {"nu": 50.0}, "needs the drive"),
    ({"law": "viscoelastic", "u_ref": -0.2}, 0.9, {"nu": 50.0, "g": 9.81},
     r"restitution.u_ref \(m/s\)=-0.2 must be finite and > 0"),
    ({"law": "viscoelastic", "u_ref": 0.2}, 0.9, {"nu": 0.0, "g": 9.81},
     r"nu \(Hz\)=0.0 must be"),
])
def test_bad_specs_are_refused_by_name(spec, eps, kwargs, match):
    with pytest.raises(ValueError, match=match):
        R.law_parameters(spec, eps, **kwargs)


@pytest.mark.slow
def test_the_law_constants_have_one_home_and_no_import_cycle():
    # a fresh interpreter imports the kernel's law
    # first, without the analysis package
    code = ("import sys; from bouncing_bead.sim import restitution as R; "
            "print(R.law_parameters({'law': 'viscoelastic'}, 0.88)[0], "
            "'bouncing_bead.analysis' in sys.modules)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0 and res.stdout.strip() == "1 False", res.stderr
