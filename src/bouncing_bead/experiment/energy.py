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


def plate_phase(times, nu, pickup_a1, pickup_b1, polarity=1.0):
    """The plate phase theta in [0, 2 pi) at ``times``, with z = A cos(theta) as in the
    simulator (theta = 0 at the top of the stroke), from the pickup's fundamental as in
    ``plate_position``: with a1 = r cos(alpha), b1 = r sin(alpha),
    z = -polarity A cos(omega t - alpha), so theta = omega t - alpha (+ pi for polarity > 0)."""
    times = np.asarray(times, dtype=float)
    if math.hypot(pickup_a1, pickup_b1) == 0.0:
        return np.full(np.shape(times), np.nan)
    alpha = math.atan2(pickup_b1, pickup_a1)
    turn = math.pi if polarity > 0 else 0.0
    return np.mod(2.0 * math.pi * nu * times - alpha + turn, 2.0 * math.pi)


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


# ------------------------------------------------------------------------------------------
# Lost impacts: flights that hide a missed collision
# ------------------------------------------------------------------------------------------
MAX_INSERTED = 8
"""Most missed collisions reconstructed inside one flight."""


def _plate(nu, amplitude_m, phase_a, phase_b):
    """z(t), z'(t) of the plate z = amplitude (phase_a cos(omega t) + phase_b sin(omega t))."""
    w = 2.0 * math.pi * nu

    def z(t):
        return amplitude_m * (phase_a * np.cos(w * t) + phase_b * np.sin(w * t))

    def u(t):
        return amplitude_m * w * (-phase_a * np.sin(w * t) + phase_b * np.cos(w * t))

    return z, u


def lost_impacts(times, nu, amplitude_m, phase_a, phase_b, eps, g=G, *, locked_k=0,
                 lock_tolerance=0.02, rel_tol=0.1, abs_tol=0.02, allowed=None, end=None,
                 end_allowed=True):
    """Flights that hide missed collisions, and the flights with those collisions put back.

    ``times`` (s, the detected collisions, on the clock of the plate z(t) = A (phase_a
    cos(omega t) + phase_b sin(omega t)), phase_a^2 + phase_b^2 = 1, ``energy.plate_position``)
    give flights that leave and land on the plate. Two tests:

    * locked on k (``locked_k`` > 0): a flight of m k / nu (|Delta_tau nu - m k| <
      ``lock_tolerance``, m >= 2) is m flights of the mode, m - 1 collisions lost; it is split
      into m equal flights;
    * the impact law (restitution ``eps``): the take-off velocity of flight n, from its
      duration and the plate positions, must be v_n = (1 + eps) u_n - eps w_{n-1}, w_{n-1} the
      landing velocity of flight n - 1 and u_n the plate's velocity. A flight that takes off
      faster than that by more than ``rel_tol`` x (1 + eps) |w_{n-1} - u_n| + ``abs_tol`` x
      A omega flew through a collision that was not detected: from tau_n with the predicted
      velocity the bead meets the plate at tau*, where the collision is put back (and again
      with the impact law, at most ``MAX_INSERTED`` times, while the reconstructed bead
      meets the plate before tau_{n+1}).

    ``allowed`` (bool per flight, default all): the flights in which a collision may be put
    back (``analyse`` forbids those that held a spurious detection, issue 17). A flight that
    is not allowed is still tested, and flagged if it hides a collision: nothing is put back
    in it, but it counts (at least one collision lost in it).

    ``end`` (s, the recording's last instant at which a collision would still be detected):
    the bead leaves the last collision too, with the velocity the impact law gives it. If
    even the fastest take-off the law's tolerance allows lands again before ``end``, a
    collision after the last one was lost (a bead does not stop in mid-air): the landings the
    law predicts up to ``end`` are put back, as in a flight (if ``end_allowed``; else it counts
    as one). A bead that chatters to a stop after its last detected collision is one.

    Returns (flagged, inserted, new_times): the flights (bool per flight) found to hide a
    collision, the number of collisions put back, and the collision times with them; with
    ``end``, the tail (the times after the last collision) is flagged too, as an extra
    last entry of ``flagged``.
    """
    times = np.asarray(times, dtype=float)
    nf = max(len(times) - 1, 0)
    flagged = np.zeros(nf + (end is not None), bool)
    if nf == 0:
        return flagged, 0, times
    z, u = _plate(nu, amplitude_m, phase_a, phase_b)
    dtau = np.diff(times)
    zt, ut = z(times), u(times)
    v = np.diff(zt) / dtau + 0.5 * g * dtau  # take-off velocity of each flight
    w = v - g * dtau  # landing velocity
    extra = {}
    ok = np.ones(nf, bool) if allowed is None else np.asarray(allowed, bool)
    if locked_k:
        m = np.rint(dtau * nu / locked_k).astype(int)
        lock = (m >= 2) & (np.abs(dtau * nu - m * locked_k) < lock_tolerance)
        for i in np.flatnonzero(lock & ok):
            flagged[i] = True
            extra[i] = list(times[i] + dtau[i] * np.arange(1, m[i]) / m[i])
    aw = amplitude_m * 2.0 * math.pi * nu
    for i in range(1, nf):
        if flagged[i]:
            continue
        v_pred = (1.0 + eps) * ut[i] - eps * w[i - 1]
        scale = (1.0 + eps) * abs(w[i - 1] - ut[i])
        if v[i] - v_pred <= rel_tol * scale + abs_tol * aw or v_pred <= ut[i]:
            continue
        flagged[i] = True
        if ok[i]:
            ins = _landings(times[i], v_pred, times[i + 1], z, u, eps, g, nu)
            if ins:
                extra[i] = ins
    if end is not None and times[-1] < end:
        # the tail: the fastest take-off the law allows must still land before the end
        v_pred = (1.0 + eps) * ut[-1] - eps * w[-1]
        v_high = v_pred + rel_tol * (1.0 + eps) * abs(w[-1] - ut[-1]) + abs_tol * aw
        if v_pred > ut[-1] and _lands_by(times[-1], z(times[-1]), v_high, end, z, g,
                                         amplitude_m):
            flagged[nf] = True
            if end_allowed:
                extra[nf] = _landings(times[-1], v_pred, end, z, u, eps, g, nu, amplitude_m)
    new = np.sort(np.concatenate([times] + [np.asarray(e, float) for e in extra.values()]))
    return flagged, len(new) - len(times), new


def _landings(t_now, v_now, t_end, z, u, eps, g, nu, amplitude_m=None):
    """The collisions of a bead leaving the plate at ``t_now`` with ``v_now``, by the impact
    law (restitution ``eps``), before ``t_end``: at most ``MAX_INSERTED``, none after a
    take-off no faster than the plate (the bead sticks). With ``amplitude_m``, each landing is
    looked for up to the time the bead falls below the plate's lowest point (``_fall_time``),
    not to ``t_end``: the tail after the last collision, where that is much sooner."""
    ins = []
    for _ in range(MAX_INSERTED):
        stop = t_end if amplitude_m is None else \
            min(t_end, t_now + 1.05 * _fall_time(z(t_now), v_now, g, amplitude_m))
        t_hit = _first_landing(t_now, z(t_now), v_now, stop, z, g, nu)
        if t_hit is None:
            break
        ins.append(t_hit)
        w_hit = v_now - g * (t_hit - t_now)
        v_now = (1.0 + eps) * u(t_hit) - eps * w_hit
        t_now = t_hit
        if v_now <= u(t_hit):
            break
    return ins


def _fall_time(z0, v0, g, amplitude_m):
    """The time a bead thrown from z0 with v0 takes to fall below the plate's lowest point,
    -amplitude_m: it has met the plate by then."""
    return (v0 + math.sqrt(max(v0 * v0 + 2.0 * g * (z0 + amplitude_m), 0.0))) / g


def _lands_by(t0, z0, v0, t_end, z, g, amplitude_m):
    """Whether a bead thrown from z0 at t0 with v0 meets the plate z(t) before t_end."""
    if t0 + _fall_time(z0, v0, g, amplitude_m) < t_end:
        return True
    s = np.linspace(0.0, t_end - t0, 2001)[1:]
    return bool(np.any(z0 + v0 * s - 0.5 * g * s**2 < z(t0 + s)))


def _first_landing(t0, z0, v0, t_end, z, g, nu, step_fraction=0.005):
    """The first time in (t0, t_end - 2 % of the flight) when the bead thrown from z0 at t0
    with v0 meets the plate z(t) from above, to 1e-9 s; None if it does not."""
    span = t_end - t0
    n = int(min(max(span * nu / step_fraction, 16), 20000))
    s = np.linspace(0.0, span, n + 1)[1:]
    gap = z0 + v0 * s - 0.5 * g * s**2 - z(t0 + s)
    below = np.flatnonzero((gap < 0) & (s < 0.98 * span) & (s > 1e-3 * span))
    if not len(below):
        return None
    j = int(below[0])
    lo, hi = (s[j - 1] if j > 0 else 0.0), s[j]
    for _ in range(60):  # bisection to 1e-9 s at most 60 halvings
        if hi - lo < 1e-9:
            break
        mid = 0.5 * (lo + hi)
        if z0 + v0 * mid - 0.5 * g * mid**2 - z(t0 + mid) < 0:
            hi = mid
        else:
            lo = mid
    return t0 + hi
