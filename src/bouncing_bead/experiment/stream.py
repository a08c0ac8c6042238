"""The recording in chunks, the quantities of the whole recording in passes: a recording held
in memory given out in chunks (``ArraySource``, as ``recordings.Recording`` gives out a file),
the chunks re-blocked into windows with context on either side (``_windows``), the running
baseline of a window (``_running_baseline``), and what a pass sums or samples over the whole
recording (``NormalEquations``, ``StrideSample``). Used by ``detector.Detector`` and its
passes (``detect``, ``calibrate``, ``efficiency``).
"""

from __future__ import annotations

import numpy as np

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
