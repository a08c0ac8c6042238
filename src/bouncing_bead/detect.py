"""Analysis of impact-sensor recordings, as a lab analyses real ones: read and check a recording,
remove the plate's vibration pickup, detect the collision pulses, time them to a fraction of a
sample, and compute the bead energy from the flight times, Eqs. (4) and (5).

Nothing here reads the ground truth of a synthetic experiment: the comparison with it is
``experiment.score_detection``, which takes this module's tables and the truth.

Detection method
----------------
1. The pickup of the plate vibration (harmonics of the known drive frequency nu) is removed by
   linear least squares on [1, cos(h omega t), sin(h omega t)], h = 1..n_harmonics, refitted once
   with the samples near pulses left out.
2. A matched filter: the residual is correlated with the sensor's ringing, a damped sine of the
   calibrated frequency and decay (``template_frequency``, ``template_decay``), normalised so
   that white noise of rms sigma gives an output of rms sigma. sigma is estimated robustly from
   the output (1.4826 x median absolute deviation).
3. Pulses are the local maxima above ``threshold_sigma`` x sigma, at least ``dead_time`` apart
   (the larger wins); a maximum that the autocorrelation side lobes of a larger neighbour could
   explain is dropped.
4. Sub-sample timing: the correlation with the continuous template is evaluated on a grid of
   sub-sample shifts about each maximum and refined by a parabola; the onset estimate is the
   best shift. A mismatch between template and true ringing shifts every onset by the same
   amount, which cancels in the flight times.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.signal import fftconvolve, find_peaks

REQUIRED_COLUMNS = ("time_s", "signal")
MAD_TO_SIGMA = 1.4826


# ------------------------------------------------------------------------------------------
# Reading and checking a recording
# ------------------------------------------------------------------------------------------
def read_recording(path, nu, *, min_samples_per_period=100, uniform_rtol=1e-3):
    """Read a recording (CSV or Parquet with columns ``time_s`` and ``signal``) and check it.

    Parameters
    ----------
    path : str or Path
        ``.csv`` or ``.parquet``/``.pq`` file.
    nu : float
        Drive frequency (Hz) of the setting: a flight lasts ~1/nu or more.
    min_samples_per_period : float
        The sampling rate must be at least this many samples per plate period 1/nu, so that a
        flight of one period is timed to better than 1/min_samples_per_period of itself.
    uniform_rtol : float
        Largest relative deviation of a sampling interval from the median one.

    Returns
    -------
    (time_s, signal, sampling_rate) : numpy arrays and float (Hz).

    Raises
    ------
    ValueError
        Naming the file and the problem: missing file, unknown format, unreadable or empty
        file, missing column, non-numeric value or NaN, time not increasing, non-uniform
        sampling, sampling rate too low.
    """
    path = Path(path)
    where = f"recording {str(path)!r}"
    if not path.is_file():
        raise ValueError(f"{where}: no such file")
    suffix = path.suffix.lower()
    try:
        if suffix == ".csv":
            df = pd.read_csv(path)
        elif suffix in (".parquet", ".pq"):
            df = pd.read_parquet(path)
        else:
            raise ValueError(f"{where}: unknown format {suffix!r} (use .csv or .parquet)")
    except pd.errors.EmptyDataError:
        raise ValueError(f"{where}: the file is empty") from None
    except ValueError:
        raise
    except Exception as err:  # pyarrow and the CSV parser raise many kinds
        raise ValueError(f"{where}: cannot be read ({type(err).__name__}: {err})") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"{where}: missing column(s) {missing}; found {list(df.columns)} "
                         f"(required: {list(REQUIRED_COLUMNS)})")
    if len(df) == 0:
        raise ValueError(f"{where}: the file is empty (no samples)")
    if len(df) < 3:
        raise ValueError(f"{where}: only {len(df)} samples")
    cols = {}
    for c in REQUIRED_COLUMNS:
        x = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(x))
        if len(bad):
            raise ValueError(f"{where}: column {c!r} has {len(bad)} NaN, infinite or "
                             f"non-numeric value(s), the first at row {bad[0]}")
        cols[c] = x
    t, x = cols["time_s"], cols["signal"]
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise ValueError(f"{where}: time_s is not increasing: row {i + 1} ({t[i + 1]!r}) "
                         f"follows row {i} ({t[i]!r})")
    step = float(np.median(dt))
    dev = np.abs(dt - step) / step
    if dev.max() > uniform_rtol:
        i = int(np.argmax(dev))
        raise ValueError(f"{where}: time_s is not uniformly sampled: interval {dt[i]!r} s at row "
                         f"{i + 1} vs median {step!r} s (tolerance {uniform_rtol:g} relative)")
    fs = 1.0 / step
    if fs < min_samples_per_period * nu:
        raise ValueError(f"{where}: sampling rate {fs:.6g} Hz is too low to resolve the "
                         f"flights: need >= {min_samples_per_period:g} samples per plate period "
                         f"1/nu = {1e3 / nu:.4g} ms, i.e. >= {min_samples_per_period * nu:.6g} Hz")
    return t, x, fs


# ------------------------------------------------------------------------------------------
# Pickup removal, matched filter, timing
# ------------------------------------------------------------------------------------------
def pickup_design(t, nu, n_harmonics=3):
    """Design matrix [1, cos(h omega t), sin(h omega t)], h = 1..n_harmonics, shape (n, 2H+1)."""
    w = 2.0 * math.pi * nu
    cols = [np.ones_like(t)]
    for h in range(1, n_harmonics + 1):
        cols += [np.cos(h * w * t), np.sin(h * w * t)]
    return np.stack(cols, axis=1)


def remove_pickup(x, design, mask=None):
    """Least-squares fit of the drive's harmonics; returns (residual, coefficients).

    ``coefficients`` = [offset, a_1, b_1, a_2, b_2, ...] of offset + sum_h a_h cos(h omega t)
    + b_h sin(h omega t) (``design`` from ``pickup_design``); ``mask`` (bool) selects the
    samples used in the fit. Solved through the normal equations, well conditioned here since
    the columns are nearly orthogonal over a recording of many periods.
    """
    d, y = (design, x) if mask is None else (design[mask], x[mask])
    coef = np.linalg.solve(d.T @ d, d.T @ y)
    return x - design @ coef, coef


def ring_template(u, frequency, decay):
    """The sensor's ringing exp(-u/decay) sin(2 pi frequency u) for u >= 0, 0 before."""
    u = np.asarray(u, dtype=float)
    return np.where(u >= 0.0, np.exp(-np.abs(u) / decay) * np.sin(2.0 * math.pi * frequency * u),
                    0.0)


def matched_filter(r, fs, frequency, decay, n_decays=6.0):
    """Correlation c[i] = sum_m r[i + m] T[m] / |T| of the residual with the sampled template;
    returns (c, template)."""
    length = max(int(math.ceil(n_decays * decay * fs)), 4)
    tmpl = ring_template(np.arange(length) / fs, frequency, decay)
    tmpl /= np.linalg.norm(tmpl)
    c = fftconvolve(r, tmpl[::-1], mode="full")[length - 1: length - 1 + len(r)]
    return c, tmpl


def _side_lobe_envelope(tmpl):
    """env[l] = max_{|m| >= l} |R(m)| / R(0), R the template's autocorrelation."""
    acf = np.correlate(tmpl, tmpl, mode="full")[len(tmpl) - 1:]
    acf = np.abs(acf / acf[0])
    return np.maximum.accumulate(acf[::-1])[::-1]


def subsample_onsets(r, peaks, fs, frequency, decay, length, n_grid=41):
    """Onset (in samples, fractional) and amplitude of the pulses near the integer ``peaks``:
    the correlation with the continuous template over shifts in [-1, +1] sample, maximised on
    a grid and refined by a parabola through the best three grid points."""
    if len(peaks) == 0:
        return np.empty(0), np.empty(0)
    d = np.linspace(-1.0, 1.0, n_grid)
    m = np.arange(-2, length + 1)
    pad = np.concatenate([r, np.zeros(length + 3)])
    win = pad[np.clip(peaks[:, None] + m[None, :], 0, None)]  # (P, M)
    win[(peaks[:, None] + m[None, :]) < 0] = 0.0
    tm = ring_template((m[None, :] - d[:, None]) / fs, frequency, decay)  # (G, M)
    norm2 = np.sum(tm**2, axis=1)
    corr = win @ tm.T  # (P, G)
    j = np.clip(np.argmax(corr, axis=1), 1, n_grid - 2)
    rows = np.arange(len(peaks))
    y0, y1, y2 = corr[rows, j - 1], corr[rows, j], corr[rows, j + 1]
    den = y0 - 2.0 * y1 + y2
    frac = np.where(den < 0, 0.5 * (y0 - y2) / np.where(den < 0, den, 1.0), 0.0)
    shift = d[j] + np.clip(frac, -1.0, 1.0) * (d[1] - d[0])
    amp = y1 / norm2[j]
    return peaks + shift, amp


def detect_collisions(t, x, nu, fs, params):
    """Collision times detected in one recording.

    Parameters
    ----------
    t, x : numpy arrays
        Uniformly sampled time (s) and signal (V), as returned by ``read_recording``.
    nu, fs : float
        Drive frequency and sampling rate (Hz).
    params : mapping
        n_harmonics, threshold_sigma, dead_time (s), template_frequency (Hz),
        template_decay (s), template_decays (template length in decays).

    Returns
    -------
    (events, info): DataFrame with time_s (onset), amplitude (V), snr; dict with sigma (V),
    threshold (V), the pickup's fundamental coefficients (a1, b1) and the time origin t0 of
    their phase (the first sample).
    """
    f_t, tau_t = float(params["template_frequency"]), float(params["template_decay"])
    if f_t >= fs / 2:
        raise ValueError(f"template_frequency {f_t} Hz is above the Nyquist frequency {fs / 2} Hz")
    n_h = int(params["n_harmonics"])
    thr_sigma = float(params["threshold_sigma"])
    dead = max(int(round(float(params["dead_time"]) * fs)), 1)
    design = pickup_design(t - t[0], nu, n_h)
    r, coef = remove_pickup(x, design)
    c, tmpl = matched_filter(r, fs, f_t, tau_t, params["template_decays"])
    sigma = MAD_TO_SIGMA * np.median(np.abs(c - np.median(c)))
    # refit the pickup without the samples near candidate pulses, then filter again
    near = np.convolve((c > thr_sigma * sigma).astype(float), np.ones(2 * len(tmpl) + 1),
                       mode="same") > 0
    if near.mean() < 0.5:
        r, coef = remove_pickup(x, design, mask=~near)
        c, tmpl = matched_filter(r, fs, f_t, tau_t, params["template_decays"])
        sigma = MAD_TO_SIGMA * np.median(np.abs(c - np.median(c)))
    sigma = max(sigma, 1e-12)
    threshold = thr_sigma * sigma
    peaks, _ = find_peaks(c, height=threshold, distance=dead)
    env = _side_lobe_envelope(tmpl)
    keep = np.ones(len(peaks), dtype=bool)
    for i, p in enumerate(peaks):  # drop maxima that a larger neighbour's side lobes explain
        for j in (i - 1, i + 1):
            if 0 <= j < len(peaks):
                lag = abs(int(peaks[j]) - int(p))
                if lag < len(env) and c[peaks[j]] > c[p] and 2.0 * c[peaks[j]] * env[lag] > c[p]:
                    keep[i] = False
    peaks = peaks[keep]
    onset, amp = subsample_onsets(r, peaks, fs, f_t, tau_t, len(tmpl))
    events = pd.DataFrame({
        "time_s": t[0] + onset / fs,
        "amplitude": amp,
        "snr": c[peaks] / sigma,
    })
    info = {"sigma": float(sigma), "threshold": float(threshold), "t0": float(t[0]),
            "pickup_a1": float(coef[1]), "pickup_b1": float(coef[2])}
    return events, info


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
def flight_energies(delta_tau, mass, g=9.81):
    """Eq. (4): E_n = m g^2 Delta_tau_n^2 / 8 (J) of the flights ``delta_tau`` (s)."""
    return mass * g**2 * np.asarray(delta_tau, dtype=float) ** 2 / 8.0


def mean_energy(delta_tau, mass, g=9.81):
    """Eq. (5): <E> = (m g^2 / 8) sum Delta_tau^3 / sum Delta_tau (J); 0 without any flight
    (a bead at rest on the plate)."""
    dtau = np.asarray(delta_tau, dtype=float)
    if dtau.size == 0:
        return 0.0
    return float(mass * g**2 / 8.0 * np.sum(dtau**3) / np.sum(dtau))


def plate_corrected_energies(times, z, mass, g=9.81):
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
# A whole set of recordings
# ------------------------------------------------------------------------------------------
def setting_mass(row, where):
    """Bead mass (kg) of a manifest row: ``mass``, or ``diameter`` (m) and ``density``."""
    mass = row.get("mass")
    if mass is not None and not (isinstance(mass, float) and math.isnan(mass)):
        return float(mass)
    d, rho = row.get("diameter"), row.get("density")
    if d is None or rho is None or (isinstance(d, float) and math.isnan(d)):
        raise ValueError(f"{where}: give the bead's mass, or its diameter and density")
    return float(rho) * math.pi * float(d) ** 3 / 6.0


def analyse_recordings(manifest, params, eps, g=9.81):
    """Detect the collisions of every recording of ``manifest`` and compute the energies.

    Parameters
    ----------
    manifest : DataFrame
        One row per recording: file, nu (Hz), gamma, the bead's mass (kg) or diameter (m) and
        density (kg/m^3), optionally direction ('down'/'up') and step (ramp order).
    params : mapping
        The config's ``detect`` section (see ``detect_collisions`` and ``read_recording``;
        also pickup_polarity, lock_tolerance, lock_fraction).
    eps : float
        Restitution coefficient, for E_k and Gamma_k of Eq. (6) only.

    Returns
    -------
    (events, settings) : DataFrames. ``events``: one row per detected collision with the flight
    that follows it (delta_tau_s, E_eq4 by Eq. (4), E_plate with the plate position).
    ``settings``: one row per recording with <E> by Eq. (5) (mean_E_eq5), with the plate
    position (mean_E_plate), both also in units of m g^2 / omega^2 (suffix _u), the locked
    mode and E_k of Eq. (6).
    """
    from .sim.orbits import energy_k, gamma_k

    all_events, rows = [], []
    for i, row in enumerate(manifest.to_dict("records")):
        where = f"recording {str(row['file'])!r}"
        nu, gamma = float(row["nu"]), float(row["gamma"])
        mass = setting_mass(row, where)
        t, x, fs = read_recording(row["file"], nu,
                                  min_samples_per_period=params["min_samples_per_period"])
        ev, info = detect_collisions(t, x, nu, fs, params)
        step = int(row.get("step", i))
        unit = mass * g**2 / (2.0 * math.pi * nu) ** 2
        amp_m = gamma * g / (2.0 * math.pi * nu) ** 2
        times = ev["time_s"].to_numpy()
        z = plate_position(times - info["t0"], nu, amp_m, info["pickup_a1"], info["pickup_b1"],
                           params["pickup_polarity"])
        dtau = np.diff(times)
        e4 = flight_energies(dtau, mass, g)
        _, ep = plate_corrected_energies(times, z, mass, g) if len(times) > 1 else (dtau, dtau)
        k, frac, locked = locked_mode(dtau, nu, params["lock_tolerance"], params["lock_fraction"])
        pad = np.full(1, np.nan) if len(times) else np.empty(0)
        all_events.append(ev.assign(step=step, plate_z=z,
                                    delta_tau_s=np.concatenate([dtau, pad]),
                                    E_eq4=np.concatenate([e4, pad]),
                                    E_plate=np.concatenate([ep, pad]),
                                    locked=np.concatenate([locked, np.zeros(len(pad), bool)])))
        e5, e5p = mean_energy(dtau, mass, g), time_average(ep, dtau)
        duration = t[-1] - t[0] + 1.0 / fs
        rows.append({
            "step": step, "file": str(row["file"]), "direction": row.get("direction", "none"),
            "nu": nu, "gamma": gamma, "mass": mass, "energy_unit": unit,
            "sampling_rate": fs, "duration_s": duration, "noise_sigma": info["sigma"],
            "threshold": info["threshold"], "n_detected": len(times), "n_flights": len(dtau),
            "covered_fraction": float(dtau.sum() / duration),
            "mean_E_eq5": e5, "mean_E_plate": e5p, "mean_E_eq5_u": e5 / unit,
            "mean_E_plate_u": e5p / unit,
            "locked_k": k, "locked_fraction": frac,
            "E_locked_eq5_u": (mean_energy(dtau[locked], mass, g) / unit if k else np.nan),
            "E_locked_plate_u": (time_average(ep[locked], dtau[locked]) / unit if k
                                 else np.nan),
            "E_k_u": energy_k(k, eps, gamma) if k else np.nan,
            "gamma_k": gamma_k(k, eps) if k else np.nan,
        })
    events = pd.concat(all_events, ignore_index=True) if all_events else pd.DataFrame()
    cols = ["step"] + [c for c in events.columns if c != "step"]
    return events[cols], pd.DataFrame(rows)


MANIFEST_COLUMNS = ("file", "nu", "gamma")


def write_manifest(entries, path):
    """Write the manifest of a user's own recordings (the config's ``recordings`` list: file,
    nu, gamma, direction, and mass or diameter and density), checking each entry."""
    from .experiment import write_table

    rows = []
    for i, e in enumerate(entries):
        where = f"recordings[{i}] ({e.get('file', '?')!r})"
        missing = [c for c in MANIFEST_COLUMNS if c not in e]
        if missing:
            raise ValueError(f"{where}: missing key(s) {missing}")
        setting_mass(e, where)
        rows.append({"step": i, "direction": e.get("direction", "none"), **e})
    if not rows:
        raise ValueError("experiment.recordings is empty: list the recordings to analyse")
    write_table(pd.DataFrame(rows), path)


def run_analysis(manifest_path, params, eps, g, events_path, settings_path):
    """Analyse the recordings of a manifest CSV; write the events and per-setting tables
    (Parquet). Reads no ground truth."""
    from .experiment import write_table

    events, settings = analyse_recordings(pd.read_csv(manifest_path), params, eps, g)
    write_table(events, events_path)
    write_table(settings, settings_path)
