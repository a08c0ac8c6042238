"""The detector of one recording (``Detector``): its template, its baseline and pickup model,
and the chunked pass that gives out, window by window, the signal less its baseline, the
residual less the pickup and its matched-filter output (``Detector.windows``). Its passes
are ``detect.detect_in_chunks``'s; ``calibrate`` and ``efficiency`` reuse it.
"""

from __future__ import annotations

import numpy as np

from .matched import _correlate, _template
from .pickup import HARMONIC_SIGNIFICANCE, pickup_columns, pickup_design, resolve_harmonics
from .stream import NormalEquations, _running_baseline, _windows

WINDOW_CACHE_BYTES = 64 << 20
"""Most bytes (64 MiB) of windows a ``Detector`` keeps from its first pass for the passes after
it (4 to 6 per recording): the sample times, the signal less its baseline and the pickup design
of the harmonics in use, read-only, so that a later pass neither reads the recording nor
filters it again (the same arrays, so the same numbers). A recording whose windows do not fit
is read again at every pass, in memory that does not grow with its length (8 s at 60 kHz with
three harmonics: ~30 MiB)."""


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
        or from the windows kept after the first whole pass (``WINDOW_CACHE_BYTES``)."""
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
                else:
                    kept = []  # let go of what was kept so far
            yield w0, t, y, lo, hi
        if keep:  # a whole pass that fits: the later passes read it
            self._kept, self._kept_bytes = kept, size
        else:  # too big: every pass reads the recording, none tries to keep it again
            self._kept_too_big = True

    def _window_design(self, w0, t):
        """``design(t)`` of the window of the samples w0 + [0, len(t)) (two windows may start
        at one sample), kept while the windows and their designs fit in WINDOW_CACHE_BYTES."""
        key = (w0, len(t), tuple(self.harmonics))
        d = self._designs.get(key)
        if d is not None:
            return d
        d = self.design(t)
        if self._kept is not None:
            if any(k[2] != key[2] for k in self._designs):
                self._designs = {}  # the harmonics changed (select_harmonics)
            held = sum(a.nbytes for a in self._designs.values())
            if self._kept_bytes + held + d.nbytes <= WINDOW_CACHE_BYTES:
                self._designs[key] = _read_only(d)
        return d

    def windows(self, with_filter=True, times=False):
        """(w0, y, d, r, c, lo, hi) per window: y the signal less its baseline, d the pickup
        design of the harmonics in use (``times``: the sample times instead), r the residual
        y - pickup, c its matched-filter output (None without ``with_filter``), the core
        [lo, hi). y and d may be kept between passes: read-only."""
        for w0, t, y, lo, hi in self._signal():
            d = self._window_design(w0, t)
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


def _read_only(a):
    a.flags.writeable = False
    return a


def _template_values(params):
    f_t, tau_t = params.get("template_frequency"), params.get("template_decay")
    if f_t is None or tau_t is None:
        raise ValueError("template_frequency and template_decay are not known: calibrate them "
                         "from the recording (calibrate.calibrate_in_chunks) or set them")
    return float(f_t), float(tau_t)
