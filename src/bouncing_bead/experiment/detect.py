"""Detection of the collisions in an impact-sensor recording, as a lab detects them in a real
one: remove the plate's vibration pickup, find the collision pulses with a matched filter, and
time them to a fraction of a sample. The collision times tau_n give the flight times
Delta_tau_n = tau_{n+1} - tau_n of Eqs. (4) and (5) (``energy``).

Nothing here reads a file or the ground truth of a synthetic experiment: ``analyse`` reads the
recordings and calls ``detect_collisions``; ``score`` compares its output with the truth.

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

import numpy as np
import pandas as pd
from scipy.signal import fftconvolve, find_peaks

MAD_TO_SIGMA = 1.4826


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
        Uniformly sampled time (s) and signal (V), as returned by ``recordings.read_recording``.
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
