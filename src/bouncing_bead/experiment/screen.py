"""Screening of a recording's detections before their flights are used (issue 17): the
converter's rails and the clipped pulses (``find_rails``, ``clipped``), the shape test of every
detection (``shape_fit``), both below, and the impact law's consistency test with its repairs
(``consistency``).

``screen_detections`` returns, per detection of ``detect.detect_in_chunks``, whether it is
clipped, its shape fit and verdict, the timing of a clipped pulse on its unclipped part, and
whether the impact law calls it spurious; and per recording the fitted restitution. The
accepted detections (``accepted``) are those that pass both tests: the flights, the energies
and the lost-impact correction use only them (``analyse``).
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.stats import chi2 as chi2_law

from ..units import G
from . import consistency
from .signal import ring_template


# --------------------------------------------------------------------------------------------
# Saturation: the converter's rails found from the data (issue 17).
#
# A converter that clips gives every sample beyond its range the same extreme code: the
# recording's largest (smallest) value is then shared by many samples, a spike of the histogram
# at its end, where an unclipped recording reaches its extreme once (noise makes every pulse's
# peak different). ``find_rails`` reads the recording in chunks (``source.chunks()``, as the
# detector does) and calls the largest value a rail if at least ``rail_min_samples`` samples
# equal it (and likewise the smallest); ``rail_samples`` gives the indices of the samples on a
# rail. A pulse is clipped if one of its samples, from its onset over the template's span, is on
# a rail (``clipped``): its amplitude is biased low, so it is left out of the calibration and of
# every amplitude-based estimate (``analyse``), and its timing is checked against its unclipped
# part (``refit_onset``).
# --------------------------------------------------------------------------------------------
def rail_params(params):
    """rail_min_samples a whole number >= 2, or a ValueError naming the key."""
    k = params.get("rail_min_samples", 4)
    if isinstance(k, bool) or not float(k).is_integer() or int(k) < 2:
        raise ValueError(f"rail_min_samples must be a whole number >= 2, got {k!r}")
    return int(k)


def find_rails(source, min_samples):
    """(low, high, indices): the rails (None where the extreme is not one) and the sorted
    indices of the samples on them, in two passes over ``source``'s chunks."""
    lo, hi, n_lo, n_hi = np.inf, -np.inf, 0, 0
    for _, _, x in source.chunks():
        if not len(x):
            continue
        a, b = float(np.min(x)), float(np.max(x))
        if a < lo:
            lo, n_lo = a, 0
        if a == lo:
            n_lo += int(np.count_nonzero(x == a))
        if b > hi:
            hi, n_hi = b, 0
        if b == hi:
            n_hi += int(np.count_nonzero(x == b))
    low = lo if n_lo >= min_samples and lo < hi else None
    high = hi if n_hi >= min_samples and hi > lo else None
    idx = []
    if low is not None or high is not None:
        for start, _, x in source.chunks():
            on = np.zeros(len(x), bool)
            if low is not None:
                on |= x == low
            if high is not None:
                on |= x == high
            idx.append(start + np.flatnonzero(on))
    indices = np.concatenate(idx) if idx else np.empty(0, np.int64)
    return low, high, indices.astype(np.int64)


def clipped(onsets, length, indices):
    """True for each onset (fractional samples) whose span [floor(onset) - 1, floor(onset) +
    length + 1] holds a sample on a rail (sorted ``indices``)."""
    onsets = np.asarray(onsets, dtype=float)
    if not len(indices) or not len(onsets):
        return np.zeros(len(onsets), bool)
    first = np.floor(onsets).astype(np.int64) - 1
    a = np.searchsorted(indices, first)
    b = np.searchsorted(indices, first + int(length) + 3)
    return b > a


def exclusion_rows(starts, width, indices):
    """A bool array (len(starts), width): the samples start + [0, width) on a rail."""
    starts = np.asarray(starts, dtype=np.int64)
    out = np.zeros((len(starts), int(width)), bool)
    if not len(indices):
        return out
    for j, s in enumerate(starts):
        a, b = np.searchsorted(indices, [s, s + int(width)])
        out[j, indices[a:b] - s] = True
    return out


# --------------------------------------------------------------------------------------------
# The shape test of a detection: is it a pulse that an impact can produce? (issue 17)
#
# A collision rings the sensor: the residual (baseline and pickup removed) after the onset is the
# calibrated damped sine times an amplitude, plus noise. An electrical glitch (one sample), a
# burst of a few samples, or anything else that the matched filter answers but whose energy lies
# outside the ringing's duration or band does not fit it.
#
# Test (``shape_fit``): over the template's span after the onset (``signal.template_length``
# samples + 1), the residual is fitted by least squares with the ringing at the detector's
# sub-sample onset, a constant and a slope (a slow baseline, hum or drift residue that the
# matched filter is blind to). With white noise of rms sigma (the detector's sigma: the matched
# filter is normalised so that white noise gives sigma at its output), chi^2 = sum of squared
# residuals / sigma^2 follows a chi^2 law of dof = n_samples - 4 degrees of freedom (3 fitted
# columns and the onset). A true pulse also leaves the template's mismatch with the real ringing
# (a second mode, Hertz contact shaping, the calibration's error): a fraction of its energy that
# grows with its amplitude. The detection passes if
#
#     chi^2 <= chi2.isf(shape_pvalue, dof) + shape_mismatch x (fitted pulse energy) / sigma^2:
#
# noise alone fails a true pulse with probability ``shape_pvalue``; the template may leave up to
# ``shape_mismatch`` of the pulse's energy unexplained. A single-sample glitch leaves most of its
# energy unexplained (the ringing spreads over many samples), whatever its height.
#
# A chattering bead hits the plate again within the ringing of its last impact: a detection
# that fails is fitted again with up to ``MAX_EXTRA`` more ringings of the same template and
# polarity starting later in the window, at least ``EXTRA_PERIODS`` ring periods after it (a
# later impact is a new onset, not a ringing that cancels the first one's: each at the onset
# that lowers chi^2 most, 2 degrees of freedom each, onset and amplitude), and passes if that
# fit does, with the limit of its own dof and energy and every amplitude of the pulses'
# polarity (``shape_fit_chatter``): later impacts inside the dead time are not spurious. A
# glitch is no such sum of ringings and still fails.
#
# Samples on the converter's rails (``find_rails``) are left out of the fit (and of dof): a
# clipped pulse is tested, and timed (``refit_onset``), on its unclipped part.
# --------------------------------------------------------------------------------------------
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
    """The largest chi^2 that passes (module docstring). The chi^2 quantile of each distinct
    dof once (``_chi2_isf``): a recording's fits share a few, and its injections are tested
    one at a time."""
    dof = np.asarray(fit["dof"], dtype=float)
    levels, where = np.unique(dof, return_inverse=True)
    isf = np.array([_chi2_isf(float(pvalue), float(v)) for v in levels], dtype=float)
    return isf[where].reshape(dof.shape) + float(mismatch) * fit["energy"]


@functools.lru_cache(maxsize=4096)
def _chi2_isf(pvalue, dof):
    """chi2.isf(pvalue, dof): the value it gives elementwise in an array of dof."""
    return float(chi2_law.isf(pvalue, dof))


def shape_passes(fit, pvalue, mismatch):
    """True where the fit's chi^2 is within ``shape_limit``."""
    return fit["chi2"] <= shape_limit(fit, pvalue, mismatch)


def shape_params(params):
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
    detector's chunked pass (``signal.Detector.windows``). Returns (rows, start index of each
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


# --------------------------------------------------------------------------------------------
# The screening of a recording's detections: the tests above and the impact law together
# --------------------------------------------------------------------------------------------
SPURIOUS_NONE, SPURIOUS_SHAPE, SPURIOUS_LAW = "", "shape", "impact_law"


def check_params(params):
    """Every screening key, checked (a ValueError naming the key)."""
    shape_params(params)
    rail_params(params)
    consistency.check_params(params)
    for key in ("clipped_limit", "spurious_limit"):
        v = params.get(key, 0.01)
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and 0 <= float(v) <= 1):
            raise ValueError(f"{key} must be a number in [0, 1], got {v!r}")


def rails_of(source, params):
    """(low, high, indices) of the converter's rails of ``source`` (``find_rails``)."""
    return find_rails(source, rail_params(params))


def screen_detections(det, info, rails, params):
    """The rails' and the shape test's verdicts on the detections of ``info`` (see the module
    docstring). Returns a dict of arrays (one entry per detection): clipped, shape_chi2,
    shape_dof, shape_limit (of the one-ringing fit), shape_ok, shape_chatter (passed as an
    impact followed by others within its ringing), onset_unclipped (fractional samples; NaN if not
    clipped)."""
    p_val, mismatch = shape_params(params)
    onsets = np.asarray(info["onset_samples"], dtype=float)
    idx = rails[2]
    clip = clipped(onsets, det.length, idx)
    rows, start = collect_rows(det, onsets)
    exclude = exclusion_rows(start, rows.shape[1], idx)
    local = onsets - start
    pol = info["polarity"]
    fit = shape_fit(pol * rows, local, det.fs, det.f_t, det.tau_t, det.length,
                          info["sigma"], exclude)
    limit = shape_limit(fit, p_val, mismatch)
    ok = fit["chi2"] <= limit
    chatter = np.zeros(len(onsets), bool)
    if (~ok).any():  # a chattering bead: later impacts within the ringing
        f = np.flatnonzero(~ok)
        fit2 = shape_fit_chatter(pol * rows[f], local[f], det.fs, det.f_t, det.tau_t,
                                       det.length, info["sigma"], exclude[f])
        chatter[f] = shape_passes(fit2, p_val, mismatch)
        ok = ok | chatter
    unclipped = np.full(len(onsets), np.nan)
    if clip.any():
        c = np.flatnonzero(clip)
        unclipped[c] = start[c] + refit_onset(
            pol * rows[c], local[c], det.fs, det.f_t, det.tau_t, det.length, info["sigma"],
            exclude[c])
    return {"clipped": clip, "shape_chi2": fit["chi2"], "shape_dof": fit["dof"],
            "shape_limit": limit, "shape_ok": ok, "shape_chatter": chatter,
            "onset_unclipped": unclipped}


def law_screen(times, shape_ok, nu, amplitude_m, phase_a, phase_b, eps, params, g=G):
    """The impact law on the detections' ``times`` (s, plate clock): fitted on those that
    passed the shape test (``shape_ok``), repaired (``consistency.repair``); then a detection
    that failed the shape test is reinstated where the law says a collision is missing there
    (the neighbouring impacts are consistent with it and not without it: a true pulse that a
    burst or a glitch on top of it spoilt). Returns (law, spurious_law, reinstated, outliers)
    over all ``times``; ``law`` None (and no verdict) when too few impacts condition its fit
    (``consistency.fit_law``)."""
    times = np.asarray(times, dtype=float)
    shape_ok = np.asarray(shape_ok, bool)
    none = np.zeros(len(times), bool)
    ok_idx = np.flatnonzero(shape_ok)
    law = consistency.fit_law(times[ok_idx], nu, amplitude_m, phase_a, phase_b, eps, params,
                              g)
    if law is None:
        return None, none, none, none
    z_cut = consistency.check_params(params)[0]
    bad, _, missed = consistency.repair(times[ok_idx], law, params)
    spurious = none.copy()
    spurious[ok_idx[bad]] = True
    missed_all = none.copy()
    missed_all[ok_idx[missed]] = True
    kept = shape_ok & ~spurious
    reinstated = none.copy()
    for j in np.flatnonzero(~shape_ok):
        cur = times[kept]
        k = int(np.searchsorted(cur, times[j]))
        if not 1 <= k <= len(cur) - 1:
            continue
        without = law.score(cur, k)
        with_it = law.score(np.insert(cur, k, times[j]), k)
        if with_it <= z_cut < without:
            kept[j] = reinstated[j] = True
    idx = np.flatnonzero(kept)
    outliers = none.copy()
    if len(idx) >= 3:
        outliers[idx[1:-1]] = consistency.false_like(law.zscores(times[idx]), z_cut,
                                                     missed_all[idx])
    return law, spurious, reinstated, outliers


def flights_holding(accepted_times, rejected_times):
    """True for each flight between consecutive ``accepted_times`` that holds a rejected
    detection (no collision may be put back there)."""
    a = np.asarray(accepted_times, dtype=float)
    out = np.zeros(max(len(a) - 1, 0), bool)
    if len(a) < 2 or not len(rejected_times):
        return out
    j = np.searchsorted(a, np.asarray(rejected_times, dtype=float)) - 1
    j = j[(j >= 0) & (j < len(out))]
    out[j] = True
    return out
