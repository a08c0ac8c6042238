"""Energies on flight sequences whose answers are known independently: the period-k orbit
(Eq. 6) against Eqs. (4)-(5), and the plate phase from a known pickup."""

import math

import numpy as np
import pytest

import bouncing_bead as bb
from bouncing_bead.experiment import energy as en
from bouncing_bead.experiment import signal

from .common import NU, pulse_train


def test_eq4_is_the_energy_of_a_flight_from_the_plate_and_back():
    # a flight of 10 ms rises g dtau^2 / 8 = 0.1226 mm: E = m g h
    mass, g, dtau = 4e-3, 9.81, 0.01
    assert en.flight_energies([dtau], mass, g)[0] == pytest.approx(mass * g * g * dtau**2 / 8)
    # Eq. (5): the time average weighs each flight by its duration
    assert en.mean_energy([0.01, 0.02], mass, g) == pytest.approx(
        (0.01 * en.flight_energies([0.01], mass, g)[0]
         + 0.02 * en.flight_energies([0.02], mass, g)[0]) / 0.03)


def test_eq5_on_the_period_k_orbit_misses_the_plate_term_of_eq6():
    eps, gamma, mass, g = 0.88, 0.7, 4e-3, 9.81
    omega = 2 * math.pi * NU
    unit = mass * g**2 / omega**2
    amp = gamma * g / omega**2
    for k in (1, 2):
        theta, c, _ = bb.orbit_state(k, eps, gamma)
        times = np.arange(50) * k / NU
        dtau = np.diff(times)
        # Eq. (5) on Delta_tau = k / nu gives the first term of Eq. (6) only
        assert en.mean_energy(dtau, mass, g) / unit == pytest.approx(math.pi**2 * k**2 / 2)
        # with the plate position z = A cos(theta*) at every bounce, the full E_k of Eq. (6)
        z = np.full(len(times), amp * c)
        _, e = en.plate_corrected_energies(times, z, mass, g)
        assert en.time_average(e, dtau) / unit == pytest.approx(bb.energy_k(k, eps, gamma))
        assert en.locked_mode(dtau, NU)[:2] == (k, 1.0)
    assert en.mean_energy([], mass, g) == 0.0
    assert en.locked_mode(np.array([0.0123, 0.0311]), NU)[0] == 0


def test_plate_phase_from_the_pickup():
    t, x = pulse_train([], [], pickup=0.0)
    x += -0.3 * np.cos(2 * math.pi * NU * t + 1.1)  # pickup of acceleration -A w^2 cos(theta)
    _, coef = signal.remove_pickup(x, signal.pickup_design(t, NU, 3))
    z = en.plate_position(t[:100], NU, 1.0, coef[1], coef[2], polarity=1.0)
    np.testing.assert_allclose(z, np.cos(2 * math.pi * NU * t[:100] + 1.1), atol=1e-3)


# ------------------------------------------------------------------------------------------
# Lost collisions: the generator's true collisions with some taken out
# ------------------------------------------------------------------------------------------
def _true_collisions(gamma, duration=8.0, seed=11):
    import math

    from bouncing_bead.experiment import generate as gen
    from bouncing_bead.sim import State
    from bouncing_bead.units import amplitude, bead_mass

    mass = bead_mass(0.01, 7800.0)
    state = State(phase=0.0, h=0.005 / amplitude(gamma, 60.0, 9.81), v=0.0)
    state = gen.run_unrecorded(gamma, 0.88, 180, state, 0.0, 7)
    phase0 = state.phase
    coll, _, _ = gen.simulate_setting(gamma, 0.88, 60.0, duration, state, mass, 9.81, seed=seed)
    coll = coll[coll["event"] == "collision"]
    # the plate of the generator: A cos(omega t + phase0) = A (cos phase0 cos - sin phase0 sin)
    return coll, amplitude(gamma, 60.0, 9.81), math.cos(phase0), -math.sin(phase0)


def test_every_true_flight_passes_the_impact_law():
    from bouncing_bead.experiment.energy import lost_impacts

    coll, amp, pa, pb = _true_collisions(2.0)
    flagged, n_ins, new = lost_impacts(coll["time_s"].to_numpy(), 60.0, amp, pa, pb, 0.88)
    assert len(coll) > 200 and not flagged.any() and n_ins == 0


def _strong_between_long_flights(t, amp, pa, pb):
    """The true collisions between flights of at least 10 ms (not a chattering bounce) that
    hit the plate at least at half its speed amplitude: a weaker impact changes the flight
    by less than the impact law's tolerance, and its loss is rightly not seen; so does a
    short flight after it (the merged flight takes off faster by about g tau / 2 only: one
    of 7 ms after a strong impact can stay within the tolerance)."""
    gap = np.diff(t)
    omega = 2 * math.pi * 60.0
    landing = np.diff(amp * (pa * np.cos(omega * t) + pb * np.sin(omega * t))) / gap \
        - 0.5 * 9.81 * gap
    plate_v = amp * omega * (-pa * np.sin(omega * t) + pb * np.cos(omega * t))
    strong = np.abs(landing[:-1] - plate_v[1:-1]) > 0.5 * amp * omega
    return np.flatnonzero((gap[:-1] > 1e-2) & (gap[1:] > 1e-2) & strong) + 1


def test_missed_collisions_are_found_and_put_back_where_they_were():
    from bouncing_bead.experiment.energy import lost_impacts

    coll, amp, pa, pb = _true_collisions(2.0)
    t = coll["time_s"].to_numpy()
    cand = _strong_between_long_flights(t, amp, pa, pb)
    out = cand[np.linspace(5, len(cand) - 5, 10).astype(int)]
    kept = np.delete(t, out)
    flagged, n_ins, new = lost_impacts(kept, 60.0, amp, pa, pb, 0.88)
    assert n_ins == 10
    # each missed collision is back to 1 us (the impact law is the generator's)
    np.testing.assert_allclose(np.sort(new), t, atol=1e-6)
    assert flagged.sum() == 10
    # in flights where nothing may be put back (they held a spurious detection), the same
    # flights are flagged, and nothing is inserted
    flagged, n_ins, new = lost_impacts(kept, 60.0, amp, pa, pb, 0.88,
                                       allowed=np.zeros(len(kept) - 1, bool))
    assert flagged.sum() == 10 and n_ins == 0 and np.array_equal(new, kept)


def test_a_collision_lost_after_the_last_one_is_found_by_the_recordings_end():
    from bouncing_bead.experiment.energy import lost_impacts

    coll, amp, pa, pb = _true_collisions(2.0)
    t = coll["time_s"].to_numpy()
    cand = _strong_between_long_flights(t, amp, pa, pb)
    for j in cand[np.linspace(5, len(cand) - 5, 10).astype(int)]:
        kept = t[:j]  # the true collisions up to t[j - 1]; the next, t[j], missed
        # the recording ends before the next true landing: nothing is missing
        flagged, n_ins, new = lost_impacts(kept, 60.0, amp, pa, pb, 0.88, end=t[j] - 1e-3)
        assert len(flagged) == len(kept) and not flagged.any() and n_ins == 0
        # it ends between the next two: that one is missing, and put back to 1 us
        end = 0.5 * (t[j] + t[j + 1])
        flagged, n_ins, new = lost_impacts(kept, 60.0, amp, pa, pb, 0.88, end=end)
        assert flagged[-1] and flagged.sum() == 1 and n_ins == 1
        np.testing.assert_allclose(new, t[:j + 1], atol=1e-6)
        # where nothing may be put back, it is flagged only
        flagged, n_ins, new = lost_impacts(kept, 60.0, amp, pa, pb, 0.88, end=end,
                                           end_allowed=False)
        assert flagged[-1] and n_ins == 0 and np.array_equal(new, kept)


def test_a_locked_mode_flight_of_two_periods_is_split():
    from bouncing_bead.experiment.energy import lost_impacts

    t = 0.01 + np.arange(30) / 60.0
    kept = np.delete(t, [10, 20, 21])
    flagged, n_ins, new = lost_impacts(kept, 60.0, 1e-4, 1.0, 0.0, 0.88, locked_k=1)
    assert n_ins == 3 and flagged.sum() == 2
    np.testing.assert_allclose(new, t, atol=1e-12)
