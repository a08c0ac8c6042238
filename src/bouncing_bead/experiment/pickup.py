"""The pickup of the plate vibration: the harmonics of the drive frequency nu searched for
(``resolve_harmonics``), their least-squares design matrix (``pickup_design``,
``pickup_columns``) and fit (``remove_pickup``), and the constants of the choice of the
harmonics with n_harmonics = 'auto' (``detector.Detector.select_harmonics``).
"""

from __future__ import annotations

import math

import numpy as np

MAX_HARMONICS = 20
"""Most harmonics of nu searched for in the pickup with n_harmonics = 'auto' (below 0.45 fs)."""
HARMONIC_STRIDE = 4
"""With n_harmonics = 'auto', the pickup is refitted on every 4th sample away from the pulses
(the 2 x 20 + 1 columns cost 4 x less; the fitted amplitudes' errors, sigma sqrt(8 / n), stay
far below the noise: 8 uV for 2 mV over 8 s at 60 kHz)."""
HARMONIC_SIGNIFICANCE = 5.0
"""With n_harmonics = 'auto', a harmonic is removed if its fitted (cos, sin) pair is this many
standard errors from 0 (Wald statistic > 25; white noise alone: once in 270 000 times)."""


def pickup_design(t, nu, n_harmonics=3, harmonics=None):
    """Design matrix [1, cos(h omega t), sin(h omega t)], h = 1..n_harmonics (or the listed
    ``harmonics``), shape (n, 2H+1). The h-th harmonic is the h-th power of exp(i omega t)
    (a product per harmonic instead of two trigonometric functions)."""
    w = 2.0 * math.pi * nu
    hs = list(range(1, n_harmonics + 1)) if harmonics is None else list(harmonics)
    t = np.asarray(t, dtype=float)
    out = np.empty((len(t), 2 * len(hs) + 1), order="F")  # columns written whole
    out[:, 0] = 1.0
    if not hs:
        return out
    z1 = np.exp(1j * w * t)
    zh, h_now = np.ones_like(z1), 0
    for j, h in enumerate(sorted(hs)):
        while h_now < h:
            zh *= z1
            h_now += 1
            if h_now % 16 == 0:  # renormalise against the drift of the repeated product
                zh /= np.abs(zh)
        out[:, 2 * j + 1], out[:, 2 * j + 2] = zh.real, zh.imag
    return out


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



def resolve_harmonics(value, nu, fs):
    """The harmonics searched: ``n_harmonics`` = an integer >= 1 (exactly 1..n), or 'auto'
    (1..``MAX_HARMONICS``, below 0.45 fs, kept where significant). Returns (h_max, auto)."""
    nyq = max(int(math.floor(0.45 * fs / nu)), 1)
    if isinstance(value, str):
        if value.strip().lower() != "auto":
            raise ValueError(f"n_harmonics must be 'auto' or a whole number >= 1, got {value!r}")
        return min(MAX_HARMONICS, nyq), True
    if isinstance(value, bool) or not float(value).is_integer() or int(value) < 1:
        raise ValueError(f"n_harmonics must be 'auto' or a whole number >= 1, got {value!r}")
    if int(value) * nu >= fs / 2:
        raise ValueError(f"n_harmonics {int(value)} x nu = {int(value) * nu:g} Hz is above the "
                         f"Nyquist frequency {fs / 2:g} Hz")
    return int(value), False


def pickup_columns(harmonics):
    """Columns of ``pickup_design(t, nu, max(harmonics))`` of the ``harmonics`` (and the
    offset)."""
    cols = [0]
    for h in harmonics:
        cols += [2 * h - 1, 2 * h]
    return np.array(cols)
