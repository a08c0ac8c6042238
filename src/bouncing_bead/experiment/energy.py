"""The bead's energy from its flight times, as the paper computes it, and the mode a setting
is locked on.

A flight between collisions at tau_n and tau_{n+1} lasts Delta_tau_n = tau_{n+1} - tau_n.

* Eq. (4): E_n = m g^2 Delta_tau_n^2 / 8, the energy of a flight that leaves and lands at the
  same height, i.e. neglecting the plate's position (``flight_energies``);
* Eq. (5): <E> = (m g^2 / 8) sum Delta_tau_n^3 / sum Delta_tau_n, the time average of E_n over
  the recording (``mean_energy``);
* the same with the plate position kept: the take-off velocity from the plate positions
  z_n, z_{n+1} (``plate_position``, from the phase of the vibration pickup), time-averaged like
  Eq. (5) (``plate_corrected_energies``, ``time_average``); on the period-k orbit this gives
  E_k of Eq. (6), which Eq. (5) misses by its plate term;
* ``locked_mode``: the k of the period-k orbit (Delta_tau = k / nu) that a setting follows.

Energies in J, heights from the plate's mean position (as H_b); see ``units`` for m g^2/omega^2.
"""

from __future__ import annotations

import math

import numpy as np

from ..units import G


# ------------------------------------------------------------------------------------------
# The plate's position at the collisions
# ------------------------------------------------------------------------------------------
def plate_position(times, nu, amplitude_m, pickup_a1, pickup_b1, polarity=1.0):
    """Plate position z (m) at ``times`` from the phase of the pickup's fundamental.

    The pickup is proportional to the plate acceleration z'' = -omega^2 z with the sign
    ``polarity`` (+1: the signal rises with the upward acceleration), so
    z(t) = -polarity A (a1 cos(omega t) + b1 sin(omega t)) / sqrt(a1^2 + b1^2).
    """
    w = 2.0 * math.pi * nu
    r = math.hypot(pickup_a1, pickup_b1)
    if r == 0.0:
        return np.full(np.shape(times), np.nan)
    times = np.asarray(times, dtype=float)
    return -polarity * amplitude_m * (pickup_a1 * np.cos(w * times)
                                      + pickup_b1 * np.sin(w * times)) / r


# ------------------------------------------------------------------------------------------
# Energies: Eqs. (4), (5) and the plate-corrected variant
# ------------------------------------------------------------------------------------------
def flight_energies(delta_tau, mass, g=G):
    """Eq. (4): E_n = m g^2 Delta_tau_n^2 / 8 (J) of the flights ``delta_tau`` (s)."""
    return mass * g**2 * np.asarray(delta_tau, dtype=float) ** 2 / 8.0


def mean_energy(delta_tau, mass, g=G):
    """Eq. (5): <E> = (m g^2 / 8) sum Delta_tau^3 / sum Delta_tau (J); 0 without any flight
    (a bead at rest on the plate)."""
    dtau = np.asarray(delta_tau, dtype=float)
    if dtau.size == 0:
        return 0.0
    return float(mass * g**2 / 8.0 * np.sum(dtau**3) / np.sum(dtau))


def plate_corrected_energies(times, z, mass, g=G):
    """Energy of each flight with the plate position kept (what Eq. (4) neglects).

    A flight leaves the plate at z_n at tau_n and lands at z_{n+1} at tau_{n+1}; its take-off
    velocity is v_n = (z_{n+1} - z_n) / Delta_tau_n + g Delta_tau_n / 2, its energy
    E_n = m g z_n + m v_n^2 / 2 (J, heights from the plate's mean position, as H_b).
    Returns (delta_tau, E_n).
    """
    times, z = np.asarray(times, dtype=float), np.asarray(z, dtype=float)
    dtau = np.diff(times)
    v = np.diff(z) / dtau + 0.5 * g * dtau
    return dtau, mass * g * z[:-1] + 0.5 * mass * v**2


def time_average(energies, delta_tau):
    """sum E_n Delta_tau_n / sum Delta_tau_n, the time average of Eq. (5); 0 if empty."""
    dtau = np.asarray(delta_tau, dtype=float)
    return 0.0 if dtau.size == 0 else float(np.sum(energies * dtau) / np.sum(dtau))


def locked_mode(delta_tau, nu, tol=0.02, min_fraction=0.9):
    """The mode k a setting is locked on: flights with |Delta_tau nu - k| < tol, k >= 1, that
    cover at least ``min_fraction`` of the flight time. Returns (k, fraction, mask), k = 0
    when none is."""
    dtau = np.asarray(delta_tau, dtype=float)
    if dtau.size == 0:
        return 0, 0.0, np.zeros(0, dtype=bool)
    k_n = np.rint(dtau * nu).astype(int)
    on = (k_n >= 1) & (np.abs(dtau * nu - k_n) < tol)
    if not on.any():
        return 0, 0.0, on
    ks, counts = np.unique(k_n[on], return_counts=True)
    k = int(ks[np.argmax(counts)])
    mask = on & (k_n == k)
    fraction = float(dtau[mask].sum() / dtau.sum())
    return (k if fraction >= min_fraction else 0), fraction, mask
