"""The kernel with a plate series and the viscoelastic law, against what is known without it:
the closed forms of the sinusoid (a harmonic of vanishing amplitude), the period-1 orbits that
Newton's method on the return map finds (``analysis.periodic``, which shares no code with the
event loop), the time average of a bead carried by the plate (a closed form), the release
condition -Gamma z'' = 1, and Eq. (2) with the law's own eps(u)."""

import json
import math

import numpy as np
import pytest

import bouncing_bead as bb
from bouncing_bead.analysis import periodic
from bouncing_bead.sim.plate_motion import PlateMotion
from bouncing_bead.sim.restitution import ConstantRestitution, ViscoelasticRestitution

DET = dict(release_noise=0.0)
THIRD = ((3, 0.03, 0.5),)


def test_a_vanishing_harmonic_follows_the_sinusoid_through_the_series_code():
    """Amplitude 1e-13 takes the series' searches (contact, take-off, release, stuck integral).
    The first collisions agree with the closed forms' (chaos then grows the 1e-13 by ~e per
    collision); which bounce of a chattering sequence falls under the cutoff is a knife edge,
    but every release is at the closed form's phase, 2 pi - acos(1/Gamma), in both."""
    gamma, eps = 1.8, 0.6
    kw = dict(h0=5.0, v0=0.0, phase0=0.3, n_collisions=3000, **DET)
    plain = bb.trajectory(gamma, eps, **kw)
    series = bb.trajectory(gamma, eps, plate_harmonics=[(2, 1e-13, 0.0)], **kw)
    first = 12
    assert list(series["event"][:first]) == list(plain["event"][:first])
    for col in ("time", "phase", "v_after"):
        np.testing.assert_allclose(series[col][:first], plain[col][:first], atol=1e-8)
    released = 2 * math.pi - math.acos(1 / gamma)
    for t in (plain, series):
        phases = t.loc[t["event"] == "release", "phase"].to_numpy()
        assert len(phases) >= 20
        np.testing.assert_allclose(phases, released, atol=1e-9)


def test_a_bead_carried_by_the_plate_averages_the_plates_energy():
    """Gamma max|z''| < 1: the bead never leaves, and the time average of H_b = Gamma z'^2/2 + z
    over whole periods is Gamma (1 + sum k^2 a_k^2) / 4 (the cross terms and z average to 0)."""
    plate = PlateMotion(THIRD)
    gamma = 0.9 / plate.peak_acceleration_ratio()
    state = bb.State(phase=0.3, h=float(plate.z(0.3)), v=float(plate.dz(0.3)), stuck=True)
    r = bb.simulate(gamma, 0.8, state=state, n_transient=3, n_periods=50, plate_harmonics=THIRD,
                    **DET)
    assert r.attractor == "stuck" and r.stuck_fraction == 1.0
    assert r.mean_H == pytest.approx(gamma * (1 + 9 * 0.03**2) / 4, rel=1e-12)
    assert r.gamma_peak == pytest.approx(0.9, rel=1e-12)


def test_a_released_bead_leaves_where_the_plate_pulls_away_at_g():
    """With harmonics a stuck bead leaves where -Gamma z''(theta) falls through 1."""
    plate = PlateMotion(THIRD)
    gamma = 1.8
    traj = bb.trajectory(gamma, 0.6, h0=5.0, v0=0.0, phase0=0.3, n_collisions=3000,
                         plate_harmonics=THIRD, **DET)
    release = traj[traj["event"] == "release"]
    assert len(release) >= 20
    theta = release["phase"].to_numpy()
    np.testing.assert_allclose(-gamma * plate.d2z(theta), 1.0, atol=1e-9)
    # falling through: just before, the bead was held; just after, the pull exceeds g
    assert np.all(-gamma * plate.d2z(theta - 1e-6) < 1.0)
    assert np.all(-gamma * plate.d2z(theta + 1e-6) > 1.0)


def _last_impacts(gamma, eps, theta, v, n, **model):
    traj = bb.trajectory(gamma, eps, h0=float(model.pop("z")), v0=v, phase0=theta,
                         n_collisions=n, **DET, **model)
    return traj[traj["event"] == "collision"]


@pytest.mark.parametrize("plate_harmonics, law_spec", [
    (THIRD, None),
    ((), {"law": "viscoelastic"}),
    (((2, 0.02, 4.0), (3, 0.02, 1.0)), {"law": "viscoelastic"}),
])
def test_a_long_run_ends_on_the_stable_orbit_newton_finds(plate_harmonics, law_spec):
    """Started off the period-1 orbit of the return map (Newton in analysis.periodic), the
    event loop settles onto it: the same impact phase and take-off velocity."""
    eps = 0.88
    plate = PlateMotion(plate_harmonics)
    if law_spec is None:
        law = ConstantRestitution(eps)
    else:
        law = ViscoelasticRestitution.from_anchor(eps)
    bounds = periodic.orbit_bounds(plate, law, 1, gamma_max=6.0)
    gamma = 0.5 * (bounds.existence + bounds.stability)
    orbit = periodic.find_orbit(plate, law, 1, gamma,
                                periodic.orbit_guess(plate, law, 1, gamma, side="stable"))
    assert orbit.stable
    model = dict(plate_harmonics=plate_harmonics, z=plate.z(orbit.theta + 0.01))
    if law_spec is not None:
        model.update(restitution=law_spec, nu=60.0)
    hits = _last_impacts(gamma, eps, orbit.theta + 0.01, orbit.p / gamma, 3000, **model)
    last = hits.iloc[-1]
    d = (last["phase"] - orbit.theta + math.pi) % (2 * math.pi) - math.pi
    assert abs(d) < 1e-8
    assert last["v_after"] == pytest.approx(orbit.p / gamma, abs=1e-8)


def test_each_impact_follows_eq2_with_the_laws_eps_at_its_speed():
    """v_after = v_p + eps(u) u with u = v_p - v_before, eps(u) the law of analysis-side code
    (ViscoelasticRestitution at w = Gamma u), on a chaotic run with a plate series."""
    gamma, eps = 3.1, 0.9
    plate = PlateMotion(THIRD)
    law = ViscoelasticRestitution.from_anchor(eps)
    traj = bb.trajectory(gamma, eps, h0=4.0, v0=0.0, phase0=1.0, n_collisions=300,
                         plate_harmonics=THIRD, restitution={"law": "viscoelastic"}, nu=50.0,
                         **DET)
    hits = traj[traj["event"] == "collision"]
    vp = plate.dz(hits["phase"].to_numpy())
    u = vp - hits["v_before"].to_numpy()
    e = np.array([law(gamma * x) for x in u])
    np.testing.assert_allclose(hits["v_after"], vp + e * u, rtol=1e-12, atol=1e-12)
    assert e.min() < eps < e.max()  # the speeds differ, and so does eps


def test_the_runs_record_their_model():
    r = bb.simulate(2.0, 0.88, n_periods=50, plate_harmonics=[{"k": 3, "amplitude": 0.03,
                                                              "phase": 0.5}],
                    restitution={"law": "viscoelastic", "u_ref": 0.3}, nu=60.0)
    assert json.loads(r.plate_harmonics) == [[3, 0.03, 0.5]]
    assert json.loads(r.restitution) == {"law": "viscoelastic", "u_ref": 0.3}
    w_ref = 0.3 * 2 * math.pi * 60.0 / 9.81  # eps(u_ref) = eps: the law is anchored there
    assert ViscoelasticRestitution(r.restitution_b)(w_ref) == pytest.approx(0.88, abs=1e-14)
    plain = bb.simulate(2.0, 0.88, n_periods=50)
    assert (plain.plate_harmonics, json.loads(plain.restitution)) == ("[]", {"law": "constant"})
    assert plain.gamma_peak == 2.0 and plain.restitution_b == 0.0


@pytest.mark.parametrize("kwargs, match", [
    (dict(plate_harmonics=[(1, 0.1, 0.0)]), "integer >= 2"),
    (dict(plate_harmonics=[(3, 0.2, 0.0)]), "sum k\\^2 a_k"),
    (dict(plate_harmonics=[{"k": 3, "amp": 0.1, "phase": 0}]), "expected keys k, amplitude"),
    (dict(plate_harmonics=[(k, 0.001, 0.0) for k in range(2, 12)]), "at most 8"),
    (dict(restitution={"law": "viscoelastic"}), "needs the drive frequency nu"),
    (dict(restitution={"law": "hertz"}), "must be one of"),
    (dict(restitution={"law": "viscoelastic"}, nu=60.0, eps=0.5), "eps=0.5 with restitution"),
])
def test_a_bad_model_is_refused_by_name(kwargs, match):
    eps = kwargs.pop("eps", 0.88)
    with pytest.raises(ValueError, match=match):
        bb.simulate(2.0, eps, n_periods=10, **kwargs)
