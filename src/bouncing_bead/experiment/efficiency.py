"""The detector's efficiency measured on the user's own recording: synthetic pulses injected
into it and recovered by the same detector (inject and recover, as search pipelines calibrate
their efficiency).

``inject_and_recover`` places ``inject_pulses`` pulses (the calibrated template's damped sine,
of known onset and amplitude) at random times, each at least a dead time + 2 template lengths
from every detected pulse and from the ends of the recording, and runs the detector's
decision (the same baseline and pickup model, matched filter, noise sigma, threshold, dead
time, side-lobe veto and sub-sample timing, ``signal.Detector``) on the recording with each
injected pulse added, one at a time: every injection sees the real recording about it (its
noise, drift residue, harmonics) and no other injection. Since the injections are far from the
real pulses and change neither the pickup fit nor the noise sigma of a whole recording by more
than a fraction of a percent, the decision is taken on a window about each one; the recording
is read once more, in chunks.

Amplitudes: a quarter at the median detected amplitude (the efficiency at the median, which
the quality verdict uses), a quarter drawn from the detected amplitudes (the efficiency over
the observed distribution), half log-uniform from a quarter to four times the threshold's
amplitude (the turn-on of the efficiency curve). An injection is recovered if a kept maximum
lies within ``match_tolerance`` of its onset and passes the shape test that every detection
must pass (``screen.shape_fit``), so that the efficiency includes it.

Deterministic: the random numbers come from ``numpy.random.SeedSequence([seed, crc32(file
name), n])``, the config seed and the recording's name and length, never from the time or the
order of the jobs.
"""

from __future__ import annotations

import math
import zlib
from pathlib import Path

import numpy as np
from scipy.signal import fftconvolve, find_peaks

from .detect import _decide
from .screen import shape_fit, shape_params, shape_passes
from .signal import _side_lobe_envelope, ring_template, subsample_onsets

EFFICIENCY_BINS = np.geomspace(0.25, 64.0, 17)
"""Injected amplitude / threshold amplitude: the bin edges of the efficiency curve."""


def injection_seed(seed, name, n):
    """The injections' SeedSequence of a recording: the config seed, crc32 of the file's name
    (not its directory: the same file gives the same injections wherever it lies), its
    length in samples."""
    return np.random.SeedSequence([int(seed), zlib.crc32(Path(str(name)).name.encode()),
                                   int(n)])


def threshold_amplitude(det, threshold):
    """The pulse amplitude whose matched-filter output equals ``threshold``: threshold over
    the filter's gain for the template's own ringing."""
    ring = ring_template(np.arange(det.length) / det.fs, det.f_t, det.tau_t)
    return threshold / float(ring @ det.tmpl)


def _sites(rng, n, detected, k, exclusion, margin):
    """Up to ``k`` injection onsets (fractional samples), uniform in [margin, n - margin), at
    least ``exclusion`` samples from every ``detected`` onset and from each other; drawn in a
    bounded number of rounds."""
    detected = np.sort(np.asarray(detected, dtype=float))
    chosen = np.empty(0)
    if n - 2 * margin <= 0:
        return chosen
    for _ in range(8):
        cand = rng.uniform(margin, n - margin, 4 * k)
        ok = np.ones(len(cand), bool)
        for ref in (detected, np.sort(chosen)):
            if len(ref):
                j = np.clip(np.searchsorted(ref, cand), 1, len(ref) - 1) if len(ref) > 1 \
                    else np.zeros(len(cand), int)
                d = np.abs(cand - ref[j])
                if len(ref) > 1:
                    d = np.minimum(d, np.abs(cand - ref[j - 1]))
                ok &= d >= exclusion
        for c in cand[ok]:
            if len(chosen) >= k:
                break
            if not len(chosen) or np.min(np.abs(chosen - c)) >= exclusion:
                chosen = np.append(chosen, c)
        if len(chosen) >= k:
            break
    return np.sort(chosen)


def _amplitudes(rng, k, detected_amps, a_thr):
    """The injected amplitudes: a quarter at the median of ``detected_amps``, a quarter drawn
    from them, half log-uniform over [a_thr / 4, 4 a_thr]; without detections, all
    log-uniform over [a_thr / 4, 16 a_thr]. Returns (amplitudes, group) with group 'median',
    'observed' or 'scan'."""
    amps = np.asarray(detected_amps, dtype=float)
    if len(amps) == 0:
        a = a_thr * np.exp(rng.uniform(math.log(0.25), math.log(16.0), k))
        return a, np.array(["scan"] * k)
    q = k // 4
    a = np.concatenate([np.full(q, np.median(amps)), rng.choice(amps, q),
                        a_thr * np.exp(rng.uniform(math.log(0.25), math.log(4.0), k - 2 * q))])
    group = np.array(["median"] * q + ["observed"] * q + ["scan"] * (k - 2 * q))
    return a, group


def inject_and_recover(det, info, detected_amps, params, seed_sequence):
    """Inject pulses into the recording of the detector ``det`` (``info``: the detector's
    info: sigma, threshold, polarity, onset_samples) and recover them.

    Returns a dict of arrays, one entry per injection: onset (s from the first sample),
    amplitude (V), group, recovered (bool), timing_error (s; NaN if not recovered)."""
    k = params.get("inject_pulses", 0)
    if isinstance(k, bool) or not float(k).is_integer() or k < 0:
        raise ValueError(f"inject_pulses must be a whole number >= 0, got {k!r}")
    k = int(k)
    empty = {"onset_s": np.empty(0), "amplitude": np.empty(0), "group": np.empty(0, str),
             "recovered": np.empty(0, bool), "timing_error_s": np.empty(0)}
    if k <= 0:
        return empty
    rng = np.random.default_rng(seed_sequence)
    fs, length, dead = det.fs, det.length, det.dead
    half = det.context
    pulse_len = min(int(math.ceil(12.0 * det.tau_t * fs)), half)
    sites = _sites(rng, det.n, info["onset_samples"], k, exclusion=dead + 2 * length + 2,
                   margin=half + 2)
    amps, group = _amplitudes(rng, len(sites), detected_amps,
                              threshold_amplitude(det, info["threshold"]))
    if not len(sites):
        return empty
    pol, threshold, tol = info["polarity"], info["threshold"], float(params["match_tolerance"])
    p_shape, mismatch = shape_params(params)
    base = np.floor(sites).astype(np.int64)
    segs = np.zeros((len(sites), 2 * half + 1))
    filled = np.zeros(len(sites), bool)
    for w0, _, _, r, _, lo, hi in det.windows(with_filter=False):
        take = (base >= w0 + lo) & (base < w0 + hi) & (base - half >= w0) & \
               (base + half + 1 <= w0 + len(r))
        for j in np.flatnonzero(take):
            segs[j] = r[base[j] - half - w0: base[j] + half + 1 - w0]
            filled[j] = True
    m = np.arange(-half, half + 1)
    frac = sites - base
    u = (m[None, :] - frac[:, None]) / fs
    u = np.where(m[None, :] - frac[:, None] <= pulse_len, u, -1.0)
    segs = segs + pol * amps[:, None] * ring_template(u, det.f_t, det.tau_t)
    c = fftconvolve(segs, det.tmpl[::-1][None, :], mode="full", axes=1)
    c = c[:, length - 1: length - 1 + segs.shape[1]]
    env = _side_lobe_envelope(det.tmpl)
    recovered = np.zeros(len(sites), bool)
    err = np.full(len(sites), np.nan)
    core_lo, core_hi = half - dead - length, half + dead + 1
    for j in np.flatnonzero(filled):
        pk, _ = find_peaks(pol * c[j], height=0.5 * threshold)
        pk = pk[(pk >= core_lo) & (pk < core_hi)]
        if not len(pk):
            continue
        onset, amp = subsample_onsets(pol * segs[j], pk, fs, det.f_t, det.tau_t, length)
        sel = _decide(pk, pol * c[j][pk], onset, amp, threshold, dead, env)
        if not sel.any():
            continue
        d = (onset[sel] - half - frac[j]) / fs
        best = int(np.argmin(np.abs(d)))
        if abs(d[best]) > tol:
            continue
        fit = shape_fit(pol * segs[j][None, :], onset[sel][best:best + 1], fs, det.f_t,
                        det.tau_t, length, info["sigma"])
        if shape_passes(fit, p_shape, mismatch)[0]:
            recovered[j] = True
            err[j] = d[best]
    return {"onset_s": sites[filled] / fs, "amplitude": amps[filled], "group": group[filled],
            "recovered": recovered[filled], "timing_error_s": err[filled]}


def efficiency_curve(amplitude, recovered, a_thr, bins=EFFICIENCY_BINS):
    """Binned efficiency vs amplitude / a_thr: (bin centres, n injected, n recovered)."""
    x = np.asarray(amplitude, dtype=float) / a_thr
    idx = np.digitize(x, bins) - 1
    ok = (idx >= 0) & (idx < len(bins) - 1)
    n = np.bincount(idx[ok], minlength=len(bins) - 1)
    k = np.bincount(idx[ok], weights=np.asarray(recovered)[ok].astype(float),
                    minlength=len(bins) - 1)
    return np.sqrt(bins[:-1] * bins[1:]), n, k


def efficiency_at(x, amplitude, recovered, a_thr):
    """The efficiency at amplitudes ``x`` (V), interpolated in log amplitude on the binned
    curve (bins without injections left out); below the lowest bin 0, above the highest 1
    when no injection there was lost, else the highest bin's."""
    centres, n, k = efficiency_curve(amplitude, recovered, a_thr)
    use = n > 0
    if not use.any():
        return np.full(np.shape(x), np.nan)
    eff = k[use] / n[use]
    xr = np.log(np.asarray(x, dtype=float) / a_thr)
    return np.interp(xr, np.log(centres[use]), eff, left=0.0, right=eff[-1])
