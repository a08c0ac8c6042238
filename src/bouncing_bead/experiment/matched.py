"""The matched filter: the sensor's ringing (a damped sine, ``ring_template``), the sampled
template of unit norm and zero mean (``_template``), the correlation of a residual with it
(``_correlate``, ``matched_filter``), the envelope of its autocorrelation side lobes
(``_side_lobe_envelope``), and the sub-sample timing of the pulses (``subsample_onsets``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import fftconvolve


def ring_template(u, frequency, decay):
    """The sensor's ringing exp(-u/decay) sin(2 pi frequency u) for u >= 0, 0 before."""
    u = np.asarray(u, dtype=float)
    return np.where(u >= 0.0, np.exp(-np.abs(u) / decay) * np.sin(2.0 * math.pi * frequency * u),
                    0.0)


def template_length(fs, decay, n_decays):
    """Samples of the template: n_decays decay times, rounded up, at least 4. The product is
    rounded up only beyond a relative 1e-9, so that a rate a rounding error off its value
    (60 kHz estimated as 60000.0000000066 Hz) gives the length of its value (54 samples of
    6 x 0.15 ms), not one more."""
    return max(int(math.ceil(n_decays * decay * fs * (1.0 - 1e-9))), 4)


def _template(fs, frequency, decay, n_decays):
    """The sampled ringing less its mean, of unit norm (``template_length`` samples)."""
    length = template_length(fs, decay, n_decays)
    tmpl = ring_template(np.arange(length) / fs, frequency, decay)
    tmpl = tmpl - tmpl.mean()  # zero mean: blind to an offset, a slow baseline
    return tmpl / np.linalg.norm(tmpl)


def _correlate(r, tmpl):
    """c[i] = sum_m r[i + m] T[m] (r taken as 0 past its end), as ``matched_filter``."""
    n = len(tmpl)
    return fftconvolve(r, tmpl[::-1], mode="full")[n - 1: n - 1 + len(r)]


def matched_filter(r, fs, frequency, decay, n_decays=6.0):
    """Correlation c[i] = sum_m r[i + m] T[m] / |T| of the residual with the sampled template;
    returns (c, template)."""
    tmpl = _template(fs, frequency, decay, n_decays)
    return _correlate(r, tmpl), tmpl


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
