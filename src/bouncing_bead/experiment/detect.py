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
1. Baseline: the signal less its running mean over ``baseline_periods`` plate periods, taken
   twice (a triangular window of twice that width; ``Detector.baseline_removed``). A window of
   whole periods has a zero response at every harmonic of nu, so the baseline holds no pickup;
   its corner, ~0.3 nu / baseline_periods (19 Hz at 60 Hz), is far below the sensor's ring
   frequency (kHz), whose pulses it leaves untouched, and far above a drift of charge
   amplifiers or temperature (<~1 Hz), which it removes (to 1e-4 at 0.3 Hz). A pulse's area
   spreads over the window as a shallow triangle that the matched filter does not see.
2. The pickup of the plate vibration (harmonics of the known drive frequency nu) is removed by
   linear least squares on [1, cos(h omega t), sin(h omega t)]: h = 1..n_harmonics, or with
   n_harmonics = 'auto' the harmonics of 1..``MAX_HARMONICS`` that the data need, chosen on
   the samples away from the pulses by a Wald test with the fit's covariance (a harmonic
   that the pulses' masks leave undetermined, as a pulse train locked on the drive would, is
   not kept). Refitted once with the samples near pulses left out.
3. A matched filter: the residual is correlated with the sensor's ringing, a damped sine of the
   calibrated frequency and decay (``template_frequency``, ``template_decay``; None:
   calibrated from the recording, ``calibrate``), less its mean (blind to an offset and a slow
   baseline), normalised so that white noise of rms sigma gives an output of rms sigma. sigma
   is estimated robustly from the output, where the decision is taken (1.4826 x median
   absolute deviation; of every output of a recording of up to ``SIGMA_SAMPLE`` samples, of a
   regular subsample of a longer one): a drift or a harmonic that the filter rejects does not
   raise it.
4. Pulses are the local maxima of +c and of -c above ``threshold_sigma`` x sigma, at least
   ``dead_time`` apart (the larger wins); a maximum that the autocorrelation side lobes of a
   larger neighbour could explain is dropped. The pulses' sign (``pulse_polarity``, or 'auto')
   is one; the maxima of the other sign away from every pulse are noise, and their number
   estimates the false detections (the noise has both signs, the sensor's pulses one).
5. Sub-sample timing: the correlation with the continuous template is evaluated on a grid of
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
MAX_HARMONICS = 20
"""Most harmonics of nu searched for in the pickup with n_harmonics = 'auto' (below 0.45 fs)."""
HARMONIC_STRIDE = 4
"""With n_harmonics = 'auto', the pickup is refitted on every 4th sample away from the pulses
(the 2 x 20 + 1 columns cost 4 x less; the fitted amplitudes' errors, sigma sqrt(8 / n), stay
far below the noise: 8 uV for 2 mV over 8 s at 60 kHz)."""
HARMONIC_SIGNIFICANCE = 5.0
"""With n_harmonics = 'auto', a harmonic is removed if its fitted (cos, sin) pair is this many
standard errors from 0 (Wald statistic > 25; white noise alone: once in 270 000 times)."""


# ------------------------------------------------------------------------------------------
# Pickup removal, matched filter, timing
# ------------------------------------------------------------------------------------------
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
    """The sampled ringing less its mean, of unit norm (``template_length`` samples)."""
    length = template_length(fs, decay, n_decays)
    tmpl = ring_template(np.arange(length) / fs, frequency, decay)
    tmpl = tmpl - tmpl.mean()  # zero mean: blind to an offset, a slow baseline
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


def _running_baseline(x, w0, n, width):
    """The running mean of ``width`` consecutive samples centred on each sample of the buffer
    ``x`` (global samples w0 + [0, len(x)) of a recording of ``n``), the window slid inwards at
    the ends of the recording (and of the buffer), so that it always spans ``width`` samples."""
    width = min(int(width), n, len(x))
    if width <= 1:
        return np.zeros_like(x)
    cs = np.concatenate([[0.0], np.cumsum(x - x[0])])
    g = w0 + np.arange(len(x))
    start = np.clip(np.clip(g - width // 2, 0, n - width) - w0, 0, len(x) - width)
    return x[0] + (cs[start + width] - cs[start]) / width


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


class Detector:
    """The detector of one recording: its template, its baseline and pickup model, and the
    chunked pass that gives out the residual and the matched-filter output window by window
    (``windows``). Built by ``detect_in_chunks``; ``efficiency`` reuses it for the injections.
    """

    def __init__(self, source, nu, params):
        self.source, self.nu = source, float(nu)
        self.fs, self.t0, self.n = float(source.fs), float(source.t0), int(source.n)
        fs = self.fs
        self.f_t, self.tau_t = _template_values(params)
        if self.f_t >= fs / 2:
            raise ValueError(f"template_frequency {self.f_t:g} Hz is above the Nyquist "
                             f"frequency {fs / 2:g} Hz")
        self.h_max, self.auto_harmonics = resolve_harmonics(params["n_harmonics"], nu, fs)
        self.harmonics = list(range(1, self.h_max + 1))
        self.thr_sigma = float(params["threshold_sigma"])
        self.dead = max(int(round(float(params["dead_time"]) * fs)), 1)
        self.tmpl = _template(fs, self.f_t, self.tau_t, float(params["template_decays"]))
        self.length = len(self.tmpl)
        periods = float(params.get("baseline_periods", 1.0))
        if periods < 0:
            raise ValueError(f"baseline_periods must be >= 0, got {periods:g}")
        self.width = int(round(periods * fs / nu)) if periods > 0 else 0
        self.context = self.dead + 2 * self.length + 8  # one side of an injection's window
        self.pad = max(2 * self.length + 4, self.context) + 2 * self.width
        self.coef = None

    def design(self, t, full=False):
        """The pickup design of the harmonics in use (``full``: of all 1..h_max)."""
        return pickup_design(t - self.t0, self.nu,
                             harmonics=range(1, self.h_max + 1) if full else self.harmonics)

    def baseline_removed(self, w0, x):
        if self.width <= 1:
            return x
        b = _running_baseline(x, w0, self.n, self.width)
        return x - _running_baseline(b, w0, self.n, self.width)

    def windows(self, with_filter=True, times=False):
        """(w0, y, d, r, c, lo, hi) per window: y the signal less its baseline, d the pickup
        design of the harmonics in use (``times``: the sample times instead), r the residual
        y - pickup, c its matched-filter output (None without ``with_filter``), the core
        [lo, hi)."""
        for w0, t, x, lo, hi in _windows(self.source.chunks(), self.pad):
            y = self.baseline_removed(w0, x)
            d = self.design(t)
            if self.coef is None:
                yield w0, y, (t if times else d), None, None, lo, hi
                continue
            r = y - d @ self.coef
            yield (w0, y, (t if times else d), r,
                   (_correlate(r, self.tmpl) if with_filter else None), lo, hi)

    def fit_pickup(self):
        """Pass 1: the least-squares pickup of the baseline-removed signal, all samples, with
        the first (at most 3) harmonics when n_harmonics = 'auto' (``select_harmonics`` then
        chooses them without the pulses)."""
        if self.auto_harmonics:
            self.harmonics = list(range(1, min(3, self.h_max) + 1))
        ne = NormalEquations(2 * len(self.harmonics) + 1)
        for _, y, d, _, _, lo, hi in self.windows():
            ne.add(d[lo:hi], y[lo:hi])
        self.coef = ne.solve()
        return self.coef

    def select_harmonics(self, ne, yy, n_used):
        """n_harmonics = 'auto': from the normal equations ``ne`` of all the searched
        harmonics on the samples away from the pulses (``yy``: their sum of squares,
        ``n_used``: their number), keep the harmonics whose (cos, sin) pair differs from 0 by
        more than ``HARMONIC_SIGNIFICANCE`` standard errors (Wald test with the fit's own
        covariance: a harmonic that the pulse masks leave undetermined is not significant),
        the fundamental always; set the coefficients of the kept ones. Without 'auto', the
        fit of the configured ones."""
        coef = ne.solve()
        if self.auto_harmonics:
            var = max(yy - float(coef @ ne.dty), 0.0) / max(n_used - len(coef), 1)
            cov = var * np.linalg.inv(ne.dtd)
            keep = []
            for h in range(1, self.h_max + 1):
                j = [2 * h - 1, 2 * h]
                b = coef[j]
                wald = float(b @ np.linalg.solve(cov[np.ix_(j, j)], b)) if var > 0 else np.inf
                if h == 1 or wald > HARMONIC_SIGNIFICANCE**2:
                    keep.append(h)
            cols = pickup_columns(keep)
            coef = np.linalg.solve(ne.dtd[np.ix_(cols, cols)], ne.dty[cols])
            self.harmonics = keep
        self.coef = coef
        return coef


def _template_values(params):
    f_t, tau_t = params.get("template_frequency"), params.get("template_decay")
    if f_t is None or tau_t is None:
        raise ValueError("template_frequency and template_decay are not known: calibrate them "
                         "from the recording (calibrate.calibrate_in_chunks) or set them")
    return float(f_t), float(tau_t)


def _decide(peaks, height, onset, amp, threshold, dead, env):
    """The detector's rules on candidate maxima (sorted by sample): the threshold, the dead
    time (the larger wins) and the side-lobe veto. Returns the mask of the kept ones."""
    keep = height >= threshold
    idx = np.flatnonzero(keep)
    sel = _select_by_distance(peaks[idx], height[idx], dead)
    idx = idx[sel]
    p, h = peaks[idx], height[idx]
    ok = np.ones(len(idx), dtype=bool)
    for i in range(len(idx)):  # drop maxima that a larger neighbour's side lobes explain
        for j in (i - 1, i + 1):
            if 0 <= j < len(idx):
                lag = abs(int(p[j]) - int(p[i]))
                if lag < len(env) and h[j] > h[i] and 2.0 * h[j] * env[lag] > h[i]:
                    ok[i] = False
    out = np.zeros(len(peaks), dtype=bool)
    out[idx[ok]] = True
    return out


def detect_collisions(t, x, nu, fs, params, *, chunk_rows=None, sigma_sample=SIGMA_SAMPLE):
    """Collision times detected in one recording held in memory.

    Parameters
    ----------
    t, x : numpy arrays
        Uniformly sampled time (s) and signal (V), as returned by ``recordings.read_recording``.
    nu, fs : float
        Drive frequency and sampling rate (Hz).
    params : mapping
        n_harmonics ('auto' or an integer), threshold_sigma, dead_time (s),
        template_frequency (Hz), template_decay (s) (None: calibrated from the recording,
        ``calibrate``), template_decays (template length in decays), baseline_periods,
        pulse_polarity ('auto', +1 or -1).
    chunk_rows, sigma_sample : int
        Processed in chunks of this many samples (default: one chunk); see
        ``detect_in_chunks``.

    Returns
    -------
    (events, info): DataFrame with time_s (onset), amplitude (V, > 0 in the pulses'
    polarity), snr; dict with sigma (V), threshold (V), the pickup's fundamental coefficients
    (a1, b1), the time origin t0 of their phase (the first sample), the pulse polarity, the
    harmonics removed, the template used and the false-detection estimate (see
    ``detect_in_chunks``).
    """
    return detect_in_chunks(ArraySource(t, x, fs, chunk_rows), nu, params,
                            sigma_sample=sigma_sample)


def detect_in_chunks(source, nu, params, *, sigma_sample=SIGMA_SAMPLE):
    """``detect_collisions`` on a recording read in chunks, in memory that does not grow with
    its length: ``source`` is a ``recordings.Recording`` (a file) or an ``ArraySource``
    (attributes n, t0, fs; ``chunks()`` -> consecutive (start, t, x)), read in four passes:

    1. the normal equations of the pickup fit, all samples (``Detector.fit_pickup``);
    2. the matched filter's noise sigma (median absolute deviation of a ``StrideSample`` of
       ``sigma_sample`` outputs: all of them in a recording of up to that many samples);
    3. the normal equations of the refit without the samples near candidate pulses (those
       whose output exceeds the threshold of pass 2 in either sign), and which they are;
    4. the noise sigma after the refit, and every local maximum of +c and of -c above half the
       threshold of pass 2 with its sub-sample onset.

    The threshold, the dead time and the side-lobe veto are then applied to the maxima of each
    sign, as ``scipy.signal.find_peaks`` applies them to the whole output. The pulses'
    polarity is ``pulse_polarity`` or, with 'auto', the sign whose detections have the larger
    summed height (a pulse's first lobe is its largest, so a pulse of one sign also gives a
    smaller maximum of the other half a ring period later). The detections of the other sign
    farther than a dead time + a template length from every kept pulse are noise (the
    sensor's pulses have one sign, the noise both): their number is the false-detection
    estimate (``n_wrong_sign``; ``false_rate`` = n_wrong_sign / max(n detected, 1)).

    Each chunk is processed with enough context on either side (the baseline's width and 2
    template lengths) that no sample near a chunk's edge sees a different filter output than
    it would in one piece. ``info['detector']`` is the ``Detector`` (for the injections).
    """
    if params.get("template_frequency") is None or params.get("template_decay") is None:
        from .calibrate import calibrate_in_chunks  # calibrate imports this module

        cal = calibrate_in_chunks(source, nu, params)
        if cal is None:
            raise ValueError("the sensor's ringing cannot be calibrated from this recording "
                             "(too few strong isolated pulses): set template_frequency and "
                             "template_decay")
        params = {**params, "template_frequency": cal["ring_frequency"],
                  "template_decay": cal["ring_decay"]}
    det = Detector(source, nu, params)
    fs, t0 = det.fs, det.t0
    thr_sigma, length, tmpl = det.thr_sigma, det.length, det.tmpl
    pol_param = params.get("pulse_polarity", "auto")
    if pol_param not in ("auto", 1, -1, 1.0, -1.0):
        raise ValueError(f"pulse_polarity must be 'auto', 1 or -1, got {pol_param!r}")
    # 1. the pickup fitted to all samples
    det.fit_pickup()
    n_coef = len(det.coef)
    # 2. the noise sigma of the matched filter
    sample = StrideSample(sigma_sample)
    for w0, _, _, _, c, lo, hi in det.windows():
        sample.add(w0 + lo, c[lo:hi])
    sigma = sample.mad_sigma()
    # 3. refit the pickup without the samples near candidate pulses (from a template length
    # before an output above the threshold to a dead time + a template length after it: the
    # ringing), choosing the harmonics (n_harmonics = 'auto'), then filter again
    full = det.auto_harmonics
    ne = NormalEquations(2 * det.h_max + 1 if full else n_coef)
    n_near, n_used, yy = 0, 0, 0.0
    for w0, y, d, _, c, lo, hi in det.windows(times=full):
        above = np.concatenate([[0], np.cumsum(np.abs(c) > thr_sigma * sigma)])
        i = np.arange(lo, hi)
        near = above[np.minimum(i + length + 1, len(c))] > \
            above[np.maximum(i - length - det.dead, 0)]
        n_near += int(near.sum())
        use = ~near
        if full:  # all the searched harmonics, on every HARMONIC_STRIDE-th sample
            use &= (w0 + i) % HARMONIC_STRIDE == 0
            dd = det.design(d[lo:hi][use], full=True)
        else:
            dd = d[lo:hi][use]
        ne.add(dd, y[lo:hi][use])
        yy += float(y[lo:hi][use] @ y[lo:hi][use])
        n_used += int(use.sum())
    refit = n_near < 0.5 * source.n
    if refit:
        det.select_harmonics(ne, yy, n_used)
    # 4. the sigma of the refit, and the maxima above half the threshold of pass 2 (all that
    # the threshold of the refit can keep unless the refit more than halves sigma)
    low = 0.5 * thr_sigma * sigma if refit else thr_sigma * max(sigma, 1e-12)
    for _ in range(8):
        sample, found = StrideSample(sigma_sample), {1: [], -1: []}
        for w0, _, _, r, c, lo, hi in det.windows():
            if refit:
                sample.add(w0 + lo, c[lo:hi])
            for sign in (1, -1):
                pk, _ = find_peaks(sign * c, height=low)
                pk = pk[(pk >= lo) & (pk < hi)]
                onset, amp = subsample_onsets(sign * r, pk, fs, det.f_t, det.tau_t, length)
                found[sign].append((w0 + pk, sign * c[pk], w0 + onset, amp))
        final = max(sample.mad_sigma() if refit else sigma, 1e-12)
        if thr_sigma * final >= low:
            break
        low = thr_sigma * final  # the refit more than halved sigma: again, at its threshold
    sigma, threshold = final, thr_sigma * final
    env = _side_lobe_envelope(tmpl)
    kept = {}
    for sign in (1, -1):
        peaks, height, onset, amp = (np.concatenate([f[k] for f in found[sign]])
                                     for k in range(4))
        sel = _decide(peaks, height, onset, amp, threshold, det.dead, env)
        kept[sign] = (peaks[sel], height[sel], onset[sel], amp[sel])
    if pol_param == "auto":
        polarity = 1 if kept[1][1].sum() >= kept[-1][1].sum() else -1
    else:
        polarity = int(pol_param)
    peaks, height, onset, amp = kept[polarity]
    other = kept[-polarity][0]
    mask = det.dead + length
    if len(peaks) and len(other):
        j = np.clip(np.searchsorted(peaks, other), 1, len(peaks)) if len(peaks) > 1 else \
            np.ones(len(other), int)
        near = np.minimum(np.abs(other - peaks[j - 1]),
                          np.abs(other - peaks[np.minimum(j, len(peaks) - 1)]))
        n_wrong = int(np.sum(near > mask))
    else:
        n_wrong = len(other)
    events = pd.DataFrame({
        "time_s": t0 + onset / fs,
        "amplitude": amp,
        "snr": height / sigma,
    })
    coef = det.coef
    info = {"sigma": float(sigma), "threshold": float(threshold), "t0": t0,
            "pickup_a1": float(coef[1]), "pickup_b1": float(coef[2]),
            "polarity": polarity, "harmonics": list(det.harmonics),
            "n_harmonics": int(max(det.harmonics)),
            "template_frequency": det.f_t, "template_decay": det.tau_t,
            "n_wrong_sign": n_wrong, "false_rate": n_wrong / max(len(peaks), 1),
            "onset_samples": onset, "detector": det}
    return events, info
