"""Period-k orbits of the general model (analysis/periodic.py) against what is known without it:
the closed forms of sim/orbits.py, finite differences of the return map, the simulator
(which knows nothing of the orbits), a brute-force flight on a fine grid, and the limits of
the viscoelastic law."""

import math

import numpy as np
import pytest

import bouncing_bead as bb
from bouncing_bead.analysis import periodic as P
from bouncing_bead.sim import orbits
from bouncing_bead.sim.plate_motion import PlateMotion
from bouncing_bead.sim.restitution import (
    ConstantRestitution,
    ViscoelasticRestitution,
    restitution_law,
)

SINE = PlateMotion()
HARMONICS = [((2, 0.03, 0.7),), ((3, 0.03, 2.0),), ((2, 0.02, 4.0), (3, 0.04, 1.0))]


@pytest.mark.parametrize("k", [1, 2, 3])
@pytest.mark.parametrize("eps", [0.5, 0.8, 0.88, 0.95])
def test_sinusoid_constant_eps_bounds_are_the_closed_forms(k, eps):
    b = P.orbit_bounds(SINE, ConstantRestitution(eps), k, gamma_max=5.0)
    assert b.existence == pytest.approx(orbits.gamma_k(k, eps), abs=1e-8)
    assert b.stability == pytest.approx(orbits.stability_bound(k, eps), abs=1e-8)
    assert b.stability_end == "period_doubling" and not b.grazing
    # at the fold the plate moves up fastest (theta = 3 pi / 2), eigenvalue +1
    assert b.existence_orbit.theta == pytest.approx(1.5 * math.pi, abs=1e-5)
    assert np.min(np.abs(b.existence_orbit.eigenvalues - 1)) < 1e-7
    assert np.min(np.abs(b.stability_orbit.eigenvalues + 1)) < 1e-7


@pytest.mark.parametrize("eps, gamma", [(0.88, 0.6), (0.7, 1.1)])
def test_newton_finds_the_closed_form_orbit_and_its_stability(eps, gamma):
    theta, _, v = orbits.orbit_state(1, eps, gamma)
    orb = P.find_orbit(SINE, ConstantRestitution(eps), 1, gamma, theta + 0.2, 0.9 * math.pi)
    assert orb.theta == pytest.approx(theta, abs=1e-10)
    assert orb.v == pytest.approx(v, rel=1e-10)
    # trace and determinant of the closed-form Jacobian (sim/orbits.py docstring)
    gk = orbits.gamma_k(1, eps)
    tr = 1 + eps**2 - (1 + eps) ** 2 * math.sqrt(gamma**2 - gk**2)
    assert np.trace(orb.jacobian) == pytest.approx(tr, abs=1e-9)
    assert np.linalg.det(orb.jacobian) == pytest.approx(eps**2, abs=1e-9)
    assert orb.stable == (gamma < orbits.stability_bound(1, eps))


def _fd_jacobian(plate, law, theta, p, gamma, k, h=1e-6):
    def f(x):
        T, p1, *_ = P.return_map(plate, law, x[0], x[1], x[2], 2 * math.pi * k)
        return np.array([x[0] + T, p1])

    x0 = np.array([theta, p, gamma])
    return np.column_stack([(f(x0 + h * e) - f(x0 - h * e)) / (2 * h) for e in np.eye(3)])


@pytest.mark.parametrize("harmonics", [(), *HARMONICS])
@pytest.mark.parametrize("law", [ConstantRestitution(0.88),
                                 ViscoelasticRestitution.from_anchor(0.88)])
def test_jacobian_agrees_with_finite_differences(harmonics, law):
    plate = PlateMotion(harmonics)
    # off the orbit too: a state that is not a fixed point
    theta, p, gamma = 4.9, 1.1 * math.pi, 1.3
    _, _, J, dG, _, _ = P.return_map(plate, law, theta, p, gamma, 2 * math.pi)
    fd = _fd_jacobian(plate, law, theta, p, gamma, 1)
    np.testing.assert_allclose(np.column_stack([J, dG]), fd, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("k, eps, gamma", [(1, 0.88, 0.7), (2, 0.8, 0.9), (1, 0.6, 1.2)])
def test_stable_orbit_is_where_the_simulation_ends(k, eps, gamma):
    law = ConstantRestitution(eps)
    orb = P.find_orbit(SINE, law, k, gamma, P.orbit_guess(SINE, law, k, gamma) + 0.05)
    assert orb.stable
    # the simulator, started off the orbit, falls onto it
    df = bb.trajectory(gamma, eps, h0=math.cos(orb.theta + 0.03), v0=orb.v * 1.02,
                       phase0=orb.theta + 0.03, n_collisions=3000)
    phase, v_after = df["phase"].to_numpy()[-20:], df["v_after"].to_numpy()[-20:]
    d = (phase - orb.theta + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(d).max() < 1e-9
    np.testing.assert_allclose(v_after, orb.v, rtol=1e-9)
    np.testing.assert_allclose(np.diff(df["time"].to_numpy()[-20:]), 2 * math.pi * k, rtol=1e-9)


def _brute_force_first_contact(plate, theta, v, gamma, t_max, n=2_000_001):
    """First sign change of the gap on a fine grid (excluding t = 0), refined by bisection."""
    t = np.linspace(0.0, t_max, n)[1:]
    gap = plate.z(theta) + v * t - t**2 / (2 * gamma) - plate.z(theta + t)
    neg = np.flatnonzero(gap <= 0)
    if not neg.size:
        return None, gap.min()
    i = neg[0]
    lo, hi = t[i - 1], t[i]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        g = plate.z(theta) + v * mid - mid**2 / (2 * gamma) - plate.z(theta + mid)
        lo, hi = (mid, hi) if g > 0 else (lo, mid)
    return hi, gap[: max(i - 10, 1)].min()


@pytest.mark.parametrize("harmonics", HARMONICS)
@pytest.mark.parametrize("k", [1, 2])
def test_harmonic_orbit_checked_by_brute_force_flight(harmonics, k):
    plate = PlateMotion(harmonics)
    law = ConstantRestitution(0.85)
    b = P.orbit_bounds(plate, law, k, gamma_max=4.0)
    gamma = 0.5 * (b.existence + b.stability)
    orb = P.find_orbit(plate, law, k, gamma, P.orbit_guess(plate, law, k, gamma))
    assert orb.stable
    T = 2 * math.pi * k
    tc, min_gap = _brute_force_first_contact(plate, orb.theta, orb.v, gamma, 1.01 * T)
    assert tc == pytest.approx(T, abs=1e-9)  # the impact comes after exactly k periods ...
    assert min_gap > 0  # ... and the bead does not touch the plate before
    # Eq. (2) at the impact, independently: the take-off velocity repeats
    vp = plate.dz(orb.theta)
    e = law(gamma * (vp + orb.v))
    assert orb.v == pytest.approx(vp + e * (vp + orb.v), rel=1e-10)
    assert not P.grazes(plate, orb)
    # the linearisation of sim/orbits.py with -cos(theta*) replaced by z''(theta*): trace
    # 1 + eps^2 + (1 + eps)^2 Gamma z''(theta*), determinant eps^2, for any plate
    assert np.trace(orb.jacobian) == pytest.approx(
        1 + 0.85**2 + 1.85**2 * gamma * plate.d2z(orb.theta), abs=1e-9)
    assert np.linalg.det(orb.jacobian) == pytest.approx(0.85**2, abs=1e-9)
    # the fold: where the reduced equation Gamma_k(eps) / max z' gives it (constant eps)
    vmax = max(plate.dz(np.linspace(0, 2 * math.pi, 200001)))
    assert b.existence == pytest.approx(orbits.gamma_k(k, 0.85) / vmax, rel=1e-8)


def test_safe_contact_search_finds_an_early_graze_the_brute_force_sees():
    """A slow take-off from a plate that goes on rising: the plate catches the bead early."""
    plate = PlateMotion(((3, 0.05, 1.0),))
    for theta, v, gamma, early in [(4.9, 1.1, 1.5, True), (4.6, 1.2, 3.0, False),
                                   (5.3, 1.0, 2.0, True), (5.0, 3.0, 1.0, True)]:
        tc = P.first_contact(plate, theta, v, gamma, 20.0)
        bf, _ = _brute_force_first_contact(plate, theta, v, gamma, 20.0)
        assert tc == pytest.approx(bf, abs=1e-8)
        assert (tc < 2 * math.pi) == early  # caught within one period, or not
    # a grazing orbit is reported: same phase, a flight that ends early
    orb = P.find_orbit(SINE, ConstantRestitution(0.88), 1, 0.7, 4.9)
    assert not P.grazes(SINE, orb)
    import dataclasses
    slow = dataclasses.replace(orb, p=0.7 * (SINE.dz(orb.theta) + 0.3))
    assert P.grazes(SINE, slow)
    with pytest.raises(ValueError, match="leave the plate upward"):
        P.first_contact(SINE, 4.9, 0.5, 1.0, 10.0)


def test_viscoelastic_anchor_and_limits():
    law = ViscoelasticRestitution.from_anchor(0.88)
    w1 = 2 * math.pi / 1.88
    assert law(w1) == pytest.approx(0.88, abs=1e-15)
    # the number: anchored at the k = 1 speed, eps at the k = 2 speed is ~0.864
    assert law(2 * math.pi + orbits.gamma_k(2, 0.864)) == pytest.approx(0.864, abs=1e-3)
    # physical units: gamma_1 at nu = 60 Hz, g = 9.81 gives back the same law
    g1 = law.gamma1(60.0, 9.81)
    assert ViscoelasticRestitution.from_gamma1(g1, 60.0, 9.81).b == pytest.approx(law.b)
    u_si = w1 * 9.81 / (2 * math.pi * 60.0)
    assert 1 - g1 * u_si**0.2 + 0.6 * g1**2 * u_si**0.4 == pytest.approx(0.88, abs=1e-12)
    # the period-1 fold on the sinusoid solves Gamma = Gamma_1(eps(pi + Gamma)) (Eq. 2 at the
    # plate's peak velocity), a scalar fixed point solved here by bisection
    b = P.orbit_bounds(SINE, law, 1)
    lo, hi = 0.01, 1.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if mid > orbits.gamma_k(1, law(math.pi + mid)) else (mid, hi)
    assert b.existence == pytest.approx(lo, abs=1e-9)
    # gamma_1 -> 0: the elastic limit eps = 1, Gamma_k -> 0 and the bound -> 2 (1+1)/4 = 1
    tiny = ViscoelasticRestitution(1e-9)
    b = P.orbit_bounds(SINE, tiny, 1, gamma_max=3.0)
    assert b.existence < 1e-6 and b.stability == pytest.approx(1.0, abs=1e-6)


def test_plate_reports_shares_and_true_peak():
    plate = PlateMotion(((3, 0.03, 0.0),))
    assert plate.acceleration_shares() == {3: pytest.approx(0.27)}
    # in phase, the peaks add: |z''| = 1 + 9 a at theta = 0
    assert plate.peak_acceleration_ratio() == pytest.approx(1.27, abs=1e-12)
    th = np.linspace(0, 2 * math.pi, 100001)
    other = PlateMotion(((2, 0.04, 1.3),))
    assert other.peak_acceleration_ratio() == pytest.approx(np.abs(other.d2z(th)).max(),
                                                            abs=1e-8)
    assert SINE.peak_acceleration_ratio() == pytest.approx(1.0)


@pytest.mark.parametrize("harmonics, match", [
    (((1, 0.1, 0.0),), "integer >= 2"),
    (((2.5, 0.1, 0.0),), "integer >= 2"),
    (((2, -0.1, 0.0),), ">= 0"),
    (((2, 0.1, math.nan),), "phase"),
    (((2, 0.1, 0.0), (2, 0.1, 1.0)), "twice"),
    (((3, 0.2, 0.0),), "sum k\\^2 a_k"),
    (((2,),), "expected \\(k, amplitude, phase\\)"),
])
def test_bad_plate_harmonics_are_refused(harmonics, match):
    with pytest.raises(ValueError, match=match):
        PlateMotion(harmonics)


def test_bad_laws_and_k_are_refused():
    with pytest.raises(ValueError, match="'constant' or 'viscoelastic'"):
        restitution_law({"law": "hertz"})
    with pytest.raises(ValueError, match="eps="):
        ConstantRestitution(1.0)
    with pytest.raises(ValueError, match="eps_ref"):
        ViscoelasticRestitution.from_anchor(0.5)
    with pytest.raises(ValueError, match="k=0"):
        P.find_orbit(SINE, ConstantRestitution(0.8), 0, 1.0, 4.9)
    with pytest.raises(ValueError, match="gamma_max"):
        P.orbit_bounds(SINE, ConstantRestitution(0.5), 2, gamma_max=1.0)
    assert isinstance(restitution_law({"law": "viscoelastic", "eps_ref": 0.9}),
                      ViscoelasticRestitution)
    with pytest.raises(P.PeriodicOrbitError, match="Newton did not converge"):
        P.find_orbit(SINE, ConstantRestitution(0.88), 1, 0.1, 4.9)  # below Gamma_1
