"""Detection of the collisions in an impact-sensor recording, as a lab detects them in a real
one: remove the plate's vibration pickup, find the collision pulses with a matched filter, and
time them to a fraction of a sample. The collision times tau_n give the flight times
Delta_tau_n = tau_{n+1} - tau_n of Eqs. (4) and (5) (``energy``).

Nothing here reads a file or the ground truth of a synthetic experiment: ``analyse`` opens the
recordings (``recordings.open_recording``) and calls ``detect_in_chunks``; ``score`` compares
its output with the truth. ``detect_in_chunks`` reads a recording in chunks, in a few passes
(the pickup fit and the noise sigma need the whole recording), so that its memory does not grow
with the length of the recording; ``detect_collisions`` is the same on arrays in memory.

Detection method
----------------
1. The pickup of the plate vibration (harmonics of the known drive frequency nu) is removed by
   linear least squares on [1, cos(h omega t), sin(h omega t)], h = 1..n_harmonics, refitted once
   with the samples near pulses left out.
2. A matched filter: the residual is correlated with the sensor's ringing, a damped sine of the
   calibrated frequency and decay (``template_frequency``, ``template_decay``), normalised so
   that white noise of rms sigma gives an output of rms sigma. sigma is estimated robustly from
   the output (1.4826 x median absolute deviation; of every output of a recording of up to
   ``SIGMA_SAMPLE`` samples, of a regular subsample of a longer one).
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


def template_length(fs, decay, n_decays):
    """Samples of the template: n_decays decay times, rounded up, at least 4. The product is
    rounded up only beyond a relative 1e-9, so that a rate a rounding error off its value
    (60 kHz estimated as 60000.0000000066 Hz) gives the length of its value (54 samples of
    6 x 0.15 ms), not one more."""
    return max(int(math.ceil(n_decays * decay * fs * (1.0 - 1e-9))), 4)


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


# ------------------------------------------------------------------------------------------
# Streaming: the recording in chunks, the quantities of the whole recording in passes
# ------------------------------------------------------------------------------------------
SIGMA_SAMPLE = 1 << 20
"""Most matched-filter outputs kept for the noise sigma (8 MB): every one of a recording of up
to 2^20 samples (17 s at 60 kHz), one every 2^k of a longer one (``StrideSample``)."""


class ArraySource:
    """A recording held in memory, given out in chunks as ``recordings.Recording`` gives out a
    file: attributes n, t0 (s), fs (Hz), and ``chunks()`` -> (start, t, x)."""

    def __init__(self, t, x, fs, chunk_rows=None):
        self.t, self.x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
        self.n, self.t0, self.fs = len(self.x), float(self.t[0]), float(fs)
        self.chunk_rows = max(int(chunk_rows or self.n), 1)

    def chunks(self):
        for s in range(0, self.n, self.chunk_rows):
            yield s, self.t[s:s + self.chunk_rows], self.x[s:s + self.chunk_rows]


class NormalEquations:
    """D^T D and D^T y of a linear least-squares fit, summed chunk by chunk."""

    def __init__(self, n_coef):
        self.dtd, self.dty = np.zeros((n_coef, n_coef)), np.zeros(n_coef)

    def add(self, d, y):
        self.dtd += d.T @ d
        self.dty += d.T @ y

    def solve(self):
        return np.linalg.solve(self.dtd, self.dty)


class StrideSample:
    """A deterministic sample of at most ``capacity`` values of a stream: every value of the
    global index i with i % stride == 0, the stride doubling (every other value dropped)
    whenever the sample would overflow. All values while there are at most ``capacity``."""

    def __init__(self, capacity=SIGMA_SAMPLE):
        self.capacity, self.stride, self.values = max(int(capacity), 2), 1, np.empty(0)

    def add(self, start, values):
        s = self.stride
        new = values[(-start) % s::s]
        while len(self.values) + len(new) > self.capacity:
            # the sample holds the indices 0, s, ..., (m - 1) s and ``new`` m s, (m + 1) s, ...
            # (the chunks are consecutive): keep the multiples of 2 s
            m = len(self.values)
            self.values, new = self.values[::2], new[m % 2::2]
            self.stride = s = 2 * s
        self.values = np.concatenate([self.values, new])

    def mad_sigma(self):
        v = self.values
        return MAD_TO_SIGMA * float(np.median(np.abs(v - np.median(v)))) if len(v) else 0.0


def _windows(chunks, pad):
    """Re-block consecutive chunks (start, t, x) into windows (w0, t, x, lo, hi): the samples
    w0 + [0, len(x)) of which the core [lo, hi) is given out once, with ``pad`` samples of
    context on either side (fewer at the ends of the recording)."""
    tb, xb, b0, done = np.empty(0), np.empty(0), 0, 0
    for start, t, x in chunks:
        if start != b0 + len(xb):
            raise RuntimeError(f"chunk at sample {start}, expected {b0 + len(xb)}")
        tb, xb = np.concatenate([tb, t]), np.concatenate([xb, x])
        core_end = b0 + len(xb) - pad
        if core_end > done:
            yield b0, tb, xb, done - b0, core_end - b0
            done = core_end
            cut = max(done - pad - b0, 0)
            tb, xb, b0 = tb[cut:], xb[cut:], b0 + cut
    if b0 + len(xb) > done:
        yield b0, tb, xb, done - b0, len(xb)


def _template(fs, frequency, decay, n_decays):
    """The sampled ringing, of unit norm (``template_length`` samples)."""
    length = template_length(fs, decay, n_decays)
    tmpl = ring_template(np.arange(length) / fs, frequency, decay)
    return tmpl / np.linalg.norm(tmpl)


def _correlate(r, tmpl):
    """c[i] = sum_m r[i + m] T[m] (r taken as 0 past its end), as ``matched_filter``."""
    n = len(tmpl)
    return fftconvolve(r, tmpl[::-1], mode="full")[n - 1: n - 1 + len(r)]


def _select_by_distance(peaks, heights, distance):
    """scipy.signal.find_peaks' ``distance`` rule: from the highest peak down, drop the peaks
    closer than ``distance`` samples to a kept one."""
    keep = np.ones(len(peaks), dtype=bool)
    for j in np.argsort(heights)[::-1]:
        if not keep[j]:
            continue
        k = j - 1
        while k >= 0 and peaks[j] - peaks[k] < distance:
            keep[k] = False
            k -= 1
        k = j + 1
        while k < len(peaks) and peaks[k] - peaks[j] < distance:
            keep[k] = False
            k += 1
    return keep


def detect_collisions(t, x, nu, fs, params, *, chunk_rows=None, sigma_sample=SIGMA_SAMPLE):
    """Collision times detected in one recording held in memory.

    Parameters
    ----------
    t, x : numpy arrays
        Uniformly sampled time (s) and signal (V), as returned by ``recordings.read_recording``.
    nu, fs : float
        Drive frequency and sampling rate (Hz).
    params : mapping
        n_harmonics, threshold_sigma, dead_time (s), template_frequency (Hz),
        template_decay (s), template_decays (template length in decays).
    chunk_rows, sigma_sample : int
        Processed in chunks of this many samples (default: one chunk); see
        ``detect_in_chunks``.

    Returns
    -------
    (events, info): DataFrame with time_s (onset), amplitude (V), snr; dict with sigma (V),
    threshold (V), the pickup's fundamental coefficients (a1, b1) and the time origin t0 of
    their phase (the first sample).
    """
    return detect_in_chunks(ArraySource(t, x, fs, chunk_rows), nu, params,
                            sigma_sample=sigma_sample)


def detect_in_chunks(source, nu, params, *, sigma_sample=SIGMA_SAMPLE):
    """``detect_collisions`` on a recording read in chunks, in memory that does not grow with
    its length: ``source`` is a ``recordings.Recording`` (a file) or an ``ArraySource``
    (attributes n, t0, fs; ``chunks()`` -> consecutive (start, t, x)), read in four passes:

    1. the normal equations of the pickup fit, all samples;
    2. the matched filter's noise sigma (median absolute deviation of a ``StrideSample`` of
       ``sigma_sample`` outputs: all of them in a recording of up to that many samples);
    3. the normal equations of the refit without the samples near candidate pulses (those
       above the threshold of pass 2), and which they are;
    4. the noise sigma after the refit, and every local maximum of the filter output above
       half the threshold of pass 2 with its sub-sample onset.

    The threshold, the dead time and the side-lobe veto are then applied to those maxima, as
    ``scipy.signal.find_peaks`` applies them to the whole output. Each chunk is processed with
    the context of 2 template lengths + 4 samples on either side, so that no sample near a
    chunk's edge sees a different filter output than it would in one piece.
    """
    fs, t0 = float(source.fs), float(source.t0)
    f_t, tau_t = float(params["template_frequency"]), float(params["template_decay"])
    if f_t >= fs / 2:
        raise ValueError(f"template_frequency {f_t:g} Hz is above the Nyquist frequency "
                         f"{fs / 2:g} Hz")
    n_h = int(params["n_harmonics"])
    thr_sigma = float(params["threshold_sigma"])
    dead = max(int(round(float(params["dead_time"]) * fs)), 1)
    tmpl = _template(fs, f_t, tau_t, float(params["template_decays"]))
    length = len(tmpl)
    pad = 2 * length + 4

    def design(t):
        return pickup_design(t - t0, nu, n_h)

    def filtered(coef):
        for w0, t, x, lo, hi in _windows(source.chunks(), pad):
            d = design(t)
            r = x - d @ coef
            yield w0, x, d, r, _correlate(r, tmpl), lo, hi

    # 1. the pickup fitted to all samples
    ne = NormalEquations(2 * n_h + 1)
    for _, t, x in source.chunks():
        ne.add(design(t), x)
    coef = ne.solve()
    # 2. the noise sigma of the matched filter
    sample = StrideSample(sigma_sample)
    for w0, _, _, _, c, lo, hi in filtered(coef):
        sample.add(w0 + lo, c[lo:hi])
    sigma = sample.mad_sigma()
    # 3. refit the pickup without the samples near candidate pulses (within a template length
    # of an output above the threshold), then filter again
    ne, n_near = NormalEquations(2 * n_h + 1), 0
    for _, x, d, _, c, lo, hi in filtered(coef):
        above = np.concatenate([[0], np.cumsum(c > thr_sigma * sigma)])
        i = np.arange(lo, hi)
        near = above[np.minimum(i + length + 1, len(c))] > above[np.maximum(i - length, 0)]
        n_near += int(near.sum())
        ne.add(d[lo:hi][~near], x[lo:hi][~near])
    refit = n_near < 0.5 * source.n
    if refit:
        coef = ne.solve()
    # 4. the sigma of the refit, and the maxima above half the threshold of pass 2 (all that
    # the threshold of the refit can keep unless the refit more than halves sigma)
    low = 0.5 * thr_sigma * sigma if refit else thr_sigma * max(sigma, 1e-12)
    while True:
        sample, found = StrideSample(sigma_sample), []
        for w0, _, _, r, c, lo, hi in filtered(coef):
            if refit:
                sample.add(w0 + lo, c[lo:hi])
            pk, _ = find_peaks(c, height=low)
            pk = pk[(pk >= lo) & (pk < hi)]
            onset, amp = subsample_onsets(r, pk, fs, f_t, tau_t, length)
            found.append((w0 + pk, c[pk], w0 + onset, amp))
        final = max(sample.mad_sigma() if refit else sigma, 1e-12)
        if thr_sigma * final >= low:
            break
        low = thr_sigma * final  # the refit more than halved sigma: again, at its threshold
    sigma, threshold = final, thr_sigma * final
    peaks, height, onset, amp = (np.concatenate([f[k] for f in found]) for k in range(4))
    sel = height >= threshold
    peaks, height, onset, amp = peaks[sel], height[sel], onset[sel], amp[sel]
    sel = _select_by_distance(peaks, height, dead)
    peaks, height, onset, amp = peaks[sel], height[sel], onset[sel], amp[sel]
    env = _side_lobe_envelope(tmpl)
    keep = np.ones(len(peaks), dtype=bool)
    for i, p in enumerate(peaks):  # drop maxima that a larger neighbour's side lobes explain
        for j in (i - 1, i + 1):
            if 0 <= j < len(peaks):
                lag = abs(int(peaks[j]) - int(p))
                if (lag < len(env) and height[j] > height[i]
                        and 2.0 * height[j] * env[lag] > height[i]):
                    keep[i] = False
    events = pd.DataFrame({
        "time_s": t0 + onset[keep] / fs,
        "amplitude": amp[keep],
        "snr": height[keep] / sigma,
    })
    info = {"sigma": float(sigma), "threshold": float(threshold), "t0": t0,
            "pickup_a1": float(coef[1]), "pickup_b1": float(coef[2])}
    return events, info
