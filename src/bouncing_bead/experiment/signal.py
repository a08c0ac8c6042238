"""The detector's signal chain of one recording, read in chunks: the chunks re-blocked into
windows with context and their running baseline, what a pass sums or samples over the whole
recording (``ArraySource``, ``NormalEquations``, ``StrideSample``); the plate's pickup (the
drive's harmonics searched for, their least-squares fit, ``remove_pickup``); the matched filter
(the sensor's ringing ``ring_template``, the correlation, its side lobes, the sub-sample timing
``subsample_onsets``); and the ``Detector`` of one recording, which gives out, window by window,
the signal less its baseline, the residual less the pickup and its matched-filter output. Its
passes are ``detect.detect_in_chunks``'s; ``calibrate`` and ``efficiency`` reuse it.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy.signal import fftconvolve

# --------------------------------------------------------------------------------------------
# The recording in chunks, the quantities of the whole recording in passes: a recording held
# in memory given out in chunks (``ArraySource``, as ``recordings.Recording`` gives out a file),
# the chunks re-blocked into windows with context on either side (``_windows``), the running
# baseline of a window (``_running_baseline``), and what a pass sums or samples over the whole
# recording (``NormalEquations``, ``StrideSample``). Used by ``Detector`` (below) and its
# passes (``detect``, ``calibrate``, ``efficiency``).
# --------------------------------------------------------------------------------------------
MAD_TO_SIGMA = 1.4826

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


# --------------------------------------------------------------------------------------------
# The pickup of the plate vibration: the harmonics of the drive frequency nu searched for
# (``resolve_harmonics``), their least-squares design matrix (``pickup_design``,
# ``pickup_columns``) and fit (``remove_pickup``), and the constants of the choice of the
# harmonics with n_harmonics = 'auto' (``detector.Detector.select_harmonics``).
# --------------------------------------------------------------------------------------------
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


def design_columns(design, harmonics, subset):
    """``pickup_design(t, nu, harmonics=subset)`` from ``design = pickup_design(t, nu,
    harmonics=harmonics)``, ``subset`` some of ``harmonics``: its columns of them, in the
    same (Fortran) order. The same numbers: each harmonic's column is the same power of
    exp(i omega t), whichever harmonics are asked for."""
    have = sorted(harmonics)
    cols = [0]
    for h in sorted(subset):
        j = have.index(h)
        cols += [2 * j + 1, 2 * j + 2]
    return np.asfortranarray(design[:, cols])


# --------------------------------------------------------------------------------------------
# The matched filter: the sensor's ringing (a damped sine, ``ring_template``), the sampled
# template of unit norm and zero mean (``_template``), the correlation of a residual with it
# (``_correlate``, ``matched_filter``), the envelope of its autocorrelation side lobes
# (``_side_lobe_envelope``), and the sub-sample timing of the pulses (``subsample_onsets``).
# --------------------------------------------------------------------------------------------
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


@functools.lru_cache(maxsize=8)
def _onset_grid(fs, frequency, decay, length, n_grid):
    """What ``subsample_onsets`` correlates with, the same at every call of a detector (one
    per detected pulse and per injection): the shifts d (samples), the offsets m from the
    peak, the continuous templates at m - d (G, M) and their squared norms; read-only."""
    d = np.linspace(-1.0, 1.0, n_grid)
    m = np.arange(-2, length + 1)
    tm = ring_template((m[None, :] - d[:, None]) / fs, frequency, decay)
    norm2 = np.sum(tm**2, axis=1)
    return tuple(_read_only(a) for a in (d, m, tm, norm2))


def subsample_onsets(r, peaks, fs, frequency, decay, length, n_grid=41):
    """Onset (in samples, fractional) and amplitude of the pulses near the integer ``peaks``:
    the correlation with the continuous template over shifts in [-1, +1] sample, maximised on
    a grid and refined by a parabola through the best three grid points."""
    if len(peaks) == 0:
        return np.empty(0), np.empty(0)
    d, m, tm, norm2 = _onset_grid(fs, frequency, decay, length, n_grid)
    pad = np.concatenate([r, np.zeros(length + 3)])
    at = peaks[:, None] + m[None, :]
    win = pad[np.maximum(at, 0)]  # (P, M)
    win[at < 0] = 0.0
    corr = win @ tm.T  # (P, G)
    j = np.minimum(np.maximum(np.argmax(corr, axis=1), 1), n_grid - 2)
    rows = np.arange(len(peaks))
    y0, y1, y2 = corr[rows, j - 1], corr[rows, j], corr[rows, j + 1]
    den = y0 - 2.0 * y1 + y2
    frac = np.where(den < 0, 0.5 * (y0 - y2) / np.where(den < 0, den, 1.0), 0.0)
    shift = d[j] + np.minimum(np.maximum(frac, -1.0), 1.0) * (d[1] - d[0])
    amp = y1 / norm2[j]
    return peaks + shift, amp


# --------------------------------------------------------------------------------------------
# The detector of one recording (``Detector``): its template, its baseline and pickup model,
# and the chunked pass that gives out, window by window, the signal less its baseline, the
# residual less the pickup and its matched-filter output (``Detector.windows``). Its passes
# are ``detect.detect_in_chunks``'s; ``calibrate`` and ``efficiency`` reuse it.
# --------------------------------------------------------------------------------------------
WINDOW_CACHE_BYTES = 64 << 20
"""Most bytes (64 MiB) of windows a ``Detector`` keeps from its first pass for the passes after
it (4 to 6 per recording): the sample times, the signal less its baseline and the pickup design
of the harmonics in use, read-only, so that a later pass neither reads the recording nor
filters it again (the same arrays, so the same numbers); in what is left, the residual and the
matched-filter output of the last pass, which the next passes of the same pickup coefficients
read instead of computing them again. A recording whose windows do not fit is read again at
every pass, in memory that does not grow with its length (8 s at 60 kHz with three harmonics:
~30 MiB; ~38 MiB with the residual and the filter output)."""


class Detector:
    """The detector of one recording: its template, its baseline and pickup model, and the
    chunked pass that gives out the residual and the matched-filter output window by window
    (``windows``). Built by ``detect.detect_in_chunks``; ``efficiency`` reuses it for the
    injections.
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
        self._kept = None  # [(w0, t, y, lo, hi)] of a whole pass, once it fits (``_signal``)
        self._kept_bytes = 0  # their size
        self._kept_too_big = False  # a whole pass did not fit: never kept
        self._designs = {}  # (w0, length, harmonics) -> a window's design, while they fit
        self._filtered = []  # [(r, c)] per window of the last pass with ``_filtered_coef``
        self._filtered_coef = None  # the pickup coefficients of those residuals

    def design(self, t, full=False):
        """The pickup design of the harmonics in use (``full``: of all 1..h_max)."""
        return pickup_design(t - self.t0, self.nu,
                             harmonics=range(1, self.h_max + 1) if full else self.harmonics)

    def baseline_removed(self, w0, x):
        if self.width <= 1:
            return x
        b = _running_baseline(x, w0, self.n, self.width)
        return x - _running_baseline(b, w0, self.n, self.width)

    def _signal(self):
        """(w0, t, y, lo, hi) per window, y the signal less its baseline: from the recording,
        or from the windows kept after the first whole pass (``WINDOW_CACHE_BYTES``). While
        the first pass keeps its windows, ``_kept_bytes`` is their size so far."""
        if self._kept is not None:
            yield from self._kept
            return
        keep = not self._kept_too_big
        kept, size = [], 0
        for w0, t, x, lo, hi in _windows(self.source.chunks(), self.pad):
            y = self.baseline_removed(w0, x)
            if keep:
                size += t.nbytes + y.nbytes
                keep = size <= WINDOW_CACHE_BYTES
                if keep:
                    kept.append((w0, _read_only(t), _read_only(y), lo, hi))
                    self._kept_bytes = size
                    while self._designs and self._held_bytes() > WINDOW_CACHE_BYTES:
                        self._designs.pop(next(iter(self._designs)))
                else:  # too big: let go of what was kept so far, and of the designs; every
                    # pass reads the recording, none tries to keep it again
                    kept, self._kept_bytes, self._designs = [], 0, {}
                    self._kept_too_big = True
            yield w0, t, y, lo, hi
        if keep:  # a whole pass that fits: the later passes read it
            self._kept = kept

    def _held_bytes(self):
        """Bytes kept: the windows, their designs and the last pass's residuals."""
        return (self._kept_bytes + sum(a.nbytes for a in self._designs.values())
                + sum(r.nbytes + (0 if c is None else c.nbytes) for r, c in self._filtered))

    def _window_design(self, w0, t):
        """``design(t)`` of the window of the samples w0 + [0, len(t)) (two windows may start
        at one sample), kept while the windows and their designs fit in WINDOW_CACHE_BYTES
        (from the first pass on). When the harmonics change (``select_harmonics``) to some of
        those of the window's kept design, the new design is that design's columns of them
        (``design_columns``: the numbers ``design`` gives), and replaces it."""
        key = (w0, len(t), tuple(self.harmonics))
        d = self._designs.get(key)
        if d is not None:
            return d
        old = [k for k in self._designs if k[:2] == key[:2]]
        if old and set(key[2]) <= set(old[0][2]):
            d = design_columns(self._designs[old[0]], old[0][2], key[2])
        else:
            d = self.design(t)
        for k in old:
            del self._designs[k]
        if not self._kept_too_big:
            if self._held_bytes() + d.nbytes <= WINDOW_CACHE_BYTES:
                self._designs[key] = _read_only(d)
        return d

    def _residual(self, k, y, d, with_filter):
        """(r, c) of the ``k``-th window of a pass (c None without ``with_filter``): what the
        passes since the pickup coefficients were set kept of them (the same arrays from the
        same numbers), the rest computed and, while the windows are kept and there is room in
        WINDOW_CACHE_BYTES, kept for the next passes."""
        kept = self._filtered[k] if k < len(self._filtered) else None
        r, c = kept or (None, None)
        size = 0
        if r is None:
            r = y - d @ self.coef
            size += r.nbytes
        if c is None and with_filter:
            c = _correlate(r, self.tmpl)
            size += c.nbytes
        if size and self._kept is not None and k <= len(self._filtered) and \
                self._held_bytes() + size <= WINDOW_CACHE_BYTES:
            entry = (_read_only(r), None if c is None else _read_only(c))
            if kept is None:
                self._filtered.append(entry)
            else:
                self._filtered[k] = entry
        return r, (c if with_filter else None)

    def windows(self, with_filter=True, times=False):
        """(w0, y, d, r, c, lo, hi) per window: y the signal less its baseline, d the pickup
        design of the harmonics in use (``times``: the sample times instead), r the residual
        y - pickup, c its matched-filter output (None without ``with_filter``), the core
        [lo, hi). y, d, r and c may be kept between passes: read-only."""
        if self._filtered_coef is not self.coef:  # new coefficients: new residuals
            self._filtered, self._filtered_coef = [], self.coef
        for k, (w0, t, y, lo, hi) in enumerate(self._signal()):
            d = self._window_design(w0, t)
            if self.coef is None:
                yield w0, y, (t if times else d), None, None, lo, hi
                continue
            r, c = self._residual(k, y, d, with_filter)
            yield w0, y, (t if times else d), r, c, lo, hi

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


def _read_only(a):
    a.flags.writeable = False
    return a


def _template_values(params):
    f_t, tau_t = params.get("template_frequency"), params.get("template_decay")
    if f_t is None or tau_t is None:
        raise ValueError("template_frequency and template_decay are not known: calibrate them "
                         "from the recording (calibrate.calibrate_in_chunks) or set them")
    return float(f_t), float(tau_t)
