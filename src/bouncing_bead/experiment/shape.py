"""The shape test of a detection: is it a pulse that an impact can produce? (issue 17)

A collision rings the sensor: the residual (baseline and pickup removed) after the onset is the
calibrated damped sine times an amplitude, plus noise. An electrical glitch (one sample), a
burst of a few samples, or anything else that the matched filter answers but whose energy lies
outside the ringing's duration or band does not fit it.

Test (``shape_fit``): over the template's span after the onset (``matched.template_length``
samples + 1), the residual is fitted by least squares with the ringing at the detector's
sub-sample onset, a constant and a slope (a slow baseline, hum or drift residue that the
matched filter is blind to). With white noise of rms sigma (the detector's sigma: the matched
filter is normalised so that white noise gives sigma at its output), chi^2 = sum of squared
residuals / sigma^2 follows a chi^2 law of dof = n_samples - 4 degrees of freedom (3 fitted
columns and the onset). A true pulse also leaves the template's mismatch with the real ringing
(a second mode, Hertz contact shaping, the calibration's error): a fraction of its energy that
grows with its amplitude. The detection passes if

    chi^2 <= chi2.isf(shape_pvalue, dof) + shape_mismatch x (fitted pulse energy) / sigma^2:

noise alone fails a true pulse with probability ``shape_pvalue``; the template may leave up to
``shape_mismatch`` of the pulse's energy unexplained. A single-sample glitch leaves most of its
energy unexplained (the ringing spreads over many samples), whatever its height.

A chattering bead hits the plate again within the ringing of its last impact: a detection
that fails is fitted again with up to ``MAX_EXTRA`` more ringings of the same template and
polarity starting later in the window, at least ``EXTRA_PERIODS`` ring periods after it (a
later impact is a new onset, not a ringing that cancels the first one's: each at the onset
that lowers chi^2 most, 2 degrees of freedom each, onset and amplitude), and passes if that
fit does, with the limit of its own dof and energy and every amplitude of the pulses'
polarity (``shape_fit_chatter``): later impacts inside the dead time are not spurious. A
glitch is no such sum of ringings and still fails.

Samples on the converter's rails (``saturation``) are left out of the fit (and of dof): a
clipped pulse is tested, and timed (``refit_onset``), on its unclipped part.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import chi2 as chi2_law

from .matched import ring_template

N_FITTED = 4
"""Degrees of freedom used by the fit: amplitude, constant, slope, and the onset."""


def _windows(rows, onsets, m):
    """Per row, the ``m`` samples from floor(onset) (index array, valid mask, local onset)."""
    rows = np.asarray(rows, dtype=float)
    onsets = np.asarray(onsets, dtype=float)
    first = np.floor(onsets).astype(np.int64)
    idx = first[:, None] + np.arange(m)[None, :]
    valid = (idx >= 0) & (idx < rows.shape[1])
    vals = np.take_along_axis(rows, np.clip(idx, 0, rows.shape[1] - 1), axis=1)
    return vals, valid, onsets - first


MAX_EXTRA = 2
"""Most extra ringings (later impacts inside the window) of the chattering fit."""
EXTRA_PERIODS = 2.0
"""Least delay of an extra ringing after the first, in ring periods."""


def _solve(cols, w, vals, s2):
    a = np.einsum("pmi,pm,pmj->pij", cols, w, cols)
    b = np.einsum("pmi,pm,pm->pi", cols, w, vals)
    k = cols.shape[2]
    a += 1e-12 * np.eye(k)[None] * (np.trace(a, axis1=1, axis2=2)[:, None, None] + 1e-300)
    beta = np.linalg.solve(a, b[..., None])[..., 0]
    fit = np.einsum("pmi,pi->pm", cols, beta)
    return beta, np.sum(w * (vals - fit) ** 2, axis=1) / s2


def _window_design(rows, onsets, fs, frequency, decay, length, exclude):
    """What both fits start from: the windows of ``length`` + 1 samples from each fractional
    onset, their weights (0 on excluded samples), the sample index, the onsets' fractions,
    the ringing template and the slope's abscissa."""
    m = int(length) + 1
    vals, valid, frac = _windows(rows, onsets, m)
    if exclude is not None:
        ex, _, _ = _windows(np.asarray(exclude, dtype=float), onsets, m)
        valid &= ex < 0.5
    i = np.arange(m, dtype=float)
    tm = ring_template((i[None, :] - frac[:, None]) / fs, frequency, decay)
    return vals, valid.astype(float), i, frac, tm, (i - 0.5 * m) / m


def shape_fit_chatter(rows, onsets, fs, frequency, decay, length, sigma, exclude=None):
    """``shape_fit`` with up to ``MAX_EXTRA`` more ringings later in the window (module
    docstring), added one at a time at the integer onset that lowers chi^2 most. Returns the
    same dict (dof less 2 per extra ringing; energy of all the ringings)."""
    vals, w, i, frac, tm, u = _window_design(rows, onsets, fs, frequency, decay, length,
                                             exclude)
    m = len(i)
    s2 = max(float(sigma), 1e-300) ** 2
    cols = [tm, np.ones_like(tm), np.broadcast_to(u, tm.shape)]
    extra = []
    shifts = range(int(np.ceil(EXTRA_PERIODS * fs / frequency)), m - 4)
    for _ in range(MAX_EXTRA if len(shifts) else 0):
        best, best_c = None, None
        for sft in shifts:
            c = ring_template((i[None, :] - frac[:, None] - sft) / fs, frequency, decay)
            _, chi2 = _solve(np.stack(cols + extra + [c], axis=2), w, vals, s2)
            if best is None:
                best, best_c = chi2, c.copy()
            else:
                better = chi2 < best
                best = np.where(better, chi2, best)
                best_c[better] = c[better]
        extra.append(best_c)
    beta, chi2 = _solve(np.stack(cols + extra, axis=2), w, vals, s2)
    pulses = [0] + list(range(3, 3 + len(extra)))
    allc = np.stack(cols + extra, axis=2)
    energy = sum(beta[:, j] ** 2 * np.sum(w * allc[:, :, j] ** 2, axis=1) for j in pulses) / s2
    dof = np.maximum(w.sum(axis=1) - N_FITTED - 2 * len(extra), 1.0)
    # the later impacts ring with the first's polarity
    wrong = (beta[:, 0] <= 0) | np.any(beta[:, 3:] < 0, axis=1) if extra else beta[:, 0] <= 0
    chi2 = np.where(wrong, np.inf, chi2)
    return {"chi2": chi2, "dof": dof, "energy": energy, "amplitude": beta[:, 0]}


def shape_fit(rows, onsets, fs, frequency, decay, length, sigma, exclude=None):
    """The shape test's fit of each row of ``rows`` (residual samples) from its fractional
    ``onsets`` (samples, in the row's coordinates), over ``length`` + 1 samples; ``exclude``:
    a bool array like ``rows`` of samples to leave out (rails). Returns a dict of arrays:
    chi2, dof, energy (the fitted pulse's sum of squares / sigma^2), amplitude."""
    vals, w, i, frac, tm, u = _window_design(rows, onsets, fs, frequency, decay, length,
                                             exclude)
    cols = np.stack([tm, np.ones_like(tm), np.broadcast_to(u, tm.shape)], axis=2)  # (P, M, 3)
    a = np.einsum("pmi,pm,pmj->pij", cols, w, cols)
    b = np.einsum("pmi,pm,pm->pi", cols, w, vals)
    a += 1e-12 * np.eye(3)[None] * (np.trace(a, axis1=1, axis2=2)[:, None, None] + 1e-300)
    beta = np.linalg.solve(a, b[..., None])[..., 0]
    fit = np.einsum("pmi,pi->pm", cols, beta)
    s2 = max(float(sigma), 1e-300) ** 2
    chi2 = np.sum(w * (vals - fit) ** 2, axis=1) / s2
    energy = beta[:, 0] ** 2 * np.sum(w * tm**2, axis=1) / s2
    dof = np.maximum(w.sum(axis=1) - N_FITTED, 1.0)
    return {"chi2": chi2, "dof": dof, "energy": energy, "amplitude": beta[:, 0]}


def shape_limit(fit, pvalue, mismatch):
    """The largest chi^2 that passes (module docstring)."""
    return chi2_law.isf(float(pvalue), fit["dof"]) + float(mismatch) * fit["energy"]


def shape_passes(fit, pvalue, mismatch):
    """True where the fit's chi^2 is within ``shape_limit``."""
    return fit["chi2"] <= shape_limit(fit, pvalue, mismatch)


def check_params(params):
    """shape_pvalue in (0, 1) and shape_mismatch >= 0, or a ValueError naming the key."""
    p, mu = params.get("shape_pvalue", 1e-6), params.get("shape_mismatch", 0.5)
    if not (isinstance(p, (int, float)) and 0.0 < float(p) < 1.0):
        raise ValueError(f"shape_pvalue must be a number in (0, 1), got {p!r}")
    if not (isinstance(mu, (int, float)) and float(mu) >= 0.0):
        raise ValueError(f"shape_mismatch must be a number >= 0, got {mu!r}")
    return float(p), float(mu)


def refit_onset(rows, onsets, fs, frequency, decay, length, sigma, exclude, n_grid=41):
    """The onset (same coordinates as ``onsets``) that minimises the shape fit's chi^2 over
    shifts in [-1, +1] sample, with the ``exclude``d samples left out: a clipped pulse timed on
    its unclipped part."""
    onsets = np.asarray(onsets, dtype=float)
    if not len(onsets):
        return onsets
    shifts = np.linspace(-1.0, 1.0, n_grid)
    best = np.full(len(onsets), np.inf)
    out = onsets.copy()
    for d in shifts:
        f = shape_fit(rows, onsets + d, fs, frequency, decay, length, sigma, exclude)
        better = f["chi2"] < best
        best[better] = f["chi2"][better]
        out[better] = onsets[better] + d
    return out


def collect_rows(det, onsets, before=2, after=None):
    """The residual about each onset (samples from the recording's first one; sorted): rows
    from floor(onset) - ``before`` over ``before`` + length + 3 samples, read from the
    detector's chunked pass (``detector.Detector.windows``). Returns (rows, start index of each
    row); samples past the recording's ends are 0."""
    onsets = np.asarray(onsets, dtype=float)
    width = before + det.length + 3 if after is None else before + after
    start = np.floor(onsets).astype(np.int64) - before
    rows = np.zeros((len(onsets), width))
    if not len(onsets):
        return rows, start
    for w0, _, _, r, _, lo, hi in det.windows(with_filter=False):
        take = (start + width // 2 >= w0 + lo) & (start + width // 2 < w0 + hi)
        for j in np.flatnonzero(take):
            a, b = start[j] - w0, start[j] - w0 + width
            lo_c, hi_c = max(a, 0), min(b, len(r))
            if hi_c > lo_c:
                rows[j, lo_c - a: hi_c - a] = r[lo_c:hi_c]
    return rows, start
