"""The statistics of a run's impacts, accumulated as the run goes (no impact is stored), and
what they become: distributions and correlations at impact.

The kernel adds each bead-plate collision of the window (sticks included) into one float64
array of ``N_SLOTS`` (``add``; a bead-bead renewal marks the next impact, ``renewed``), for
the first ``PARAMS.impact_stats`` collisions of the window (0: none). An exact cycle's
extrapolated collisions (``attractors.measure_cycle``) are copies of those simulated and are
not added. ``statistics`` turns the arrays of many runs into their columns (``COLUMNS``).

What is accumulated, per impact n (phase theta_n = omega t + phi of the plate, plate velocity
U_n = dz/dt in units of A omega, bead velocity before and after v_n^-, v_n^+ in A omega,
relative impact speed u_n = U_n - v_n^- > 0):

* histograms of theta (``N_PHASE_BINS`` on [0, 2 pi)), of U (``N_U_BINS`` on [-1, 1], a
  series plate's faster values in the end bins) and of u (``N_SPEED_BINS`` of half an octave
  from 2**SPEED_LOG2_MIN, values outside in the end bins);
* the sums of cos theta, sin theta (the mean resultant <e^{i theta}>), of U, U^2, u, u^2, v^+
  and (v^+)^2;
* for each lag k = 1..N_LAGS, the sum of v_{n-k}^+ v_n^+ over every pair and over the clean
  pairs: those with neither a renewal nor a stick between them (a stick at impact m breaks the
  pairs that span m -> m + 1: the flight after it is a release's, not the bounce's). The clean
  pairs lie within the unbroken segments of impacts; at the end of each segment its sums less
  its first and last k values give the other sums of lag k's correlation (so that an impact
  costs two products per lag, not twelve sums); ``statistics`` closes the last segment, and
  takes the sums over every pair from the run's sums less its first and last k values;
* the pair sums (n, a, b, a^2, b^2, ab) of (U_{n-1}, U_n) over every successive pair (the
  phase memory).

Velocities enter the sums less the run's first one (a shift, which a correlation does not see,
against the rounding of sums of large squares).
"""

import math

import numpy as np

from .._jit import jit, jit_step

N_PHASE_BINS = 64
N_U_BINS = 64
N_SPEED_BINS = 64
SPEED_LOG2_MIN = -20
"""log2 of the lowest edge of the relative-speed histogram (units of A omega): its 64 bins of
half an octave span 2**-20 ~ 1e-6, below a chattering collapse's last bounces (~1e-5 at the
1e-4 cutoff), to 2**12 ~ 4e3, above the fastest chaotic orbits (|v| <= Gamma / (1 - eps))."""
N_LAGS = 16

# The slots of the array.
PAIR = 6  # a pair block: n, a, b, aa, bb, ab
S_N = 0  # impacts added
S_COS = 1
S_SIN = 2
S_U = 3
S_UU = 4
S_SPEED = 5
S_SPEED2 = 6
S_V = 7  # v^+ (shifted) and its square, over the run
S_VV = 8
S_U_PAIRS = 9  # the pair block of (U_{n-1}, U_n)
S_AB_ALL = S_U_PAIRS + PAIR  # sum of v_{n-k} v_n over every pair, lag k at S_AB_ALL + k - 1
S_AB_CLEAN = S_AB_ALL + N_LAGS  # ... over the clean pairs
S_CLEAN = S_AB_CLEAN + N_LAGS  # (n, a, b, aa, bb) of the clean pairs of the closed segments,
CLEAN_SUMS = 5  # lag k's at S_CLEAN + CLEAN_SUMS * (k - 1)
S_PHASE_HIST = S_CLEAN + CLEAN_SUMS * N_LAGS
S_U_HIST = S_PHASE_HIST + N_PHASE_BINS
S_SPEED_HIST = S_U_HIST + N_U_BINS
S_RING = S_SPEED_HIST + N_SPEED_BINS  # the last N_LAGS values of v^+ (shifted), each written
# twice (at i and i + N_LAGS, i = n mod N_LAGS), so that the last k values lie contiguous
S_RUN_FIRST = S_RING + 2 * N_LAGS  # the run's first N_LAGS values
S_SEG_FIRST = S_RUN_FIRST + N_LAGS  # the open segment's first N_LAGS values
S_SEG_N = S_SEG_FIRST + N_LAGS  # the open segment's impacts, sum and sum of squares
S_SEG_V = S_SEG_N + 1
S_SEG_VV = S_SEG_V + 1
S_BREAK = S_SEG_VV + 1  # 1: a break (renewal, stick) since the last impact
S_U_PREV = S_BREAK + 1
S_V_SHIFT = S_U_PREV + 1
N_SLOTS = S_V_SHIFT + 1

_PHASE_SCALE = N_PHASE_BINS / (2.0 * math.pi)
_HALF_OCTAVE = 1.0 / math.sqrt(2.0)


@jit_step
def _bin(x, n):
    """The bin of x in [0, n) (end bins for values outside)."""
    if not x > 0.0:  # NaN too
        return 0
    return min(int(x), n - 1)


@jit_step
def _speed_bin(u):
    """The half-octave bin of u > 0 (end bins outside), from its binary exponent."""
    if not u > 0.0:
        return 0
    m, e = math.frexp(u)  # u = m 2**e, m in [0.5, 1): log2 u in [e - 1, e)
    j = 2 * (e - 1 - SPEED_LOG2_MIN) + (1 if m >= _HALF_OCTAVE else 0)
    return min(max(j, 0), N_SPEED_BINS - 1)


@jit
def close_segment(imp):
    """Add the clean pairs' other sums of the open segment and start a new one: for each lag k
    it is longer than, its sums less its last k values (a) and less its first k (b)."""
    n = int(imp[S_SEG_N])
    head_a = imp[S_SEG_V]
    head_aa = imp[S_SEG_VV]
    tail_b = imp[S_SEG_V]
    tail_bb = imp[S_SEG_VV]
    last = S_RING + N_LAGS + (int(imp[S_N]) - 1) % N_LAGS  # the segment's last value
    for k in range(1, min(n - 1, N_LAGS) + 1):
        x = imp[last - k + 1]
        head_a -= x
        head_aa -= x * x
        y = imp[S_SEG_FIRST + k - 1]
        tail_b -= y
        tail_bb -= y * y
        at = S_CLEAN + CLEAN_SUMS * (k - 1)
        imp[at] += n - k
        imp[at + 1] += head_a
        imp[at + 2] += tail_b
        imp[at + 3] += head_aa
        imp[at + 4] += tail_bb
    imp[S_SEG_N] = 0.0
    imp[S_SEG_V] = 0.0
    imp[S_SEG_VV] = 0.0


@jit
def add(imp, theta, u_plate, v_before, v_after, stuck):
    """One impact at plate phase theta, the plate's velocity u_plate, the bead's v_before and
    v_after (v_after = u_plate for a stick, ``stuck``)."""
    n = int(imp[S_N])
    if n == 0:
        imp[S_V_SHIFT] = v_after
    v = v_after - imp[S_V_SHIFT]
    speed = u_plate - v_before
    imp[S_COS] += math.cos(theta)
    imp[S_SIN] += math.sin(theta)
    imp[S_U] += u_plate
    imp[S_UU] += u_plate * u_plate
    imp[S_SPEED] += speed
    imp[S_SPEED2] += speed * speed
    imp[S_V] += v
    imp[S_VV] += v * v
    imp[S_PHASE_HIST + _bin(theta * _PHASE_SCALE, N_PHASE_BINS)] += 1.0
    imp[S_U_HIST + _bin((u_plate + 1.0) * (0.5 * N_U_BINS), N_U_BINS)] += 1.0
    imp[S_SPEED_HIST + _speed_bin(speed)] += 1.0
    if n > 0:
        u0 = imp[S_U_PREV]
        imp[S_U_PAIRS] += 1.0
        imp[S_U_PAIRS + 1] += u0
        imp[S_U_PAIRS + 2] += u_plate
        imp[S_U_PAIRS + 3] += u0 * u0
        imp[S_U_PAIRS + 4] += u_plate * u_plate
        imp[S_U_PAIRS + 5] += u0 * u_plate
    if imp[S_BREAK] != 0.0 and imp[S_SEG_N] > 0.0:
        close_segment(imp)
    clean = int(imp[S_SEG_N])  # this impact's clean partners: the open segment's values
    here = n % N_LAGS
    back = S_RING + N_LAGS + here  # imp[back - k]: the value k impacts back
    lags = min(n, N_LAGS)
    for k in range(1, min(clean, lags) + 1):
        x = imp[back - k] * v
        imp[S_AB_ALL + k - 1] += x
        imp[S_AB_CLEAN + k - 1] += x
    for k in range(min(clean, lags) + 1, lags + 1):
        imp[S_AB_ALL + k - 1] += imp[back - k] * v
    if n < N_LAGS:
        imp[S_RUN_FIRST + n] = v
    if clean < N_LAGS:
        imp[S_SEG_FIRST + clean] = v
    imp[S_RING + here] = v
    imp[S_RING + N_LAGS + here] = v
    imp[S_SEG_N] = clean + 1.0
    imp[S_SEG_V] += v
    imp[S_SEG_VV] += v * v
    imp[S_BREAK] = 1.0 if stuck else 0.0
    imp[S_U_PREV] = u_plate
    imp[S_N] = n + 1.0


@jit_step
def renewed(imp):
    """A bead-bead renewal: the pairs across it are not clean."""
    imp[S_BREAK] = 1.0


# --------------------------------------------------------------------------------------------
# What the sums become
# --------------------------------------------------------------------------------------------
LAG_COLUMNS = ("impact_rho_all", "impact_rho_clean", "impact_pairs_clean")
HIST_COLUMNS = ("impact_phase_hist", "impact_velocity_hist", "impact_speed_hist")
COLUMNS = ("impact_n", "impact_mean_cos", "impact_mean_sin", "impact_resultant",
           "impact_mean_velocity", "impact_sd_velocity", "impact_mean_speed",
           "impact_rms_speed", "impact_velocity_corr1") + LAG_COLUMNS + HIST_COLUMNS
"""The columns of ``statistics``: per run, the impacts added; <cos theta>, <sin theta> and
|<e^{i theta}>|; <U> and its standard deviation; <u> and sqrt(<u^2>); the correlation of U at
successive impacts; for k = 1..N_LAGS the correlation of v^+ at lag k over every pair and over
the clean pairs, and the number of clean pairs (arrays of N_LAGS); the three histograms
(counts). NaN where there are too few impacts or pairs, or no spread (a periodic orbit's U)."""

# A sum of squares below this fraction of its square sum holds no spread, only rounding.
_SPREAD_TOL = 1e-12


def _pearson(s, shift=0.0):
    """Pearson correlations from pair blocks ``s`` (..., 6) of values less ``shift``; NaN
    without two pairs, or without spread beyond the rounding of the values themselves."""
    n, a, b, aa, bb, ab = (s[..., i] for i in range(PAIR))
    with np.errstate(invalid="ignore", divide="ignore"):
        va = aa - a * a / n
        vb = bb - b * b / n
        r = (ab - a * b / n) / np.sqrt(va * vb)
        size = n * np.square(shift)
        flat = (va <= _SPREAD_TOL * (aa + size)) | (vb <= _SPREAD_TOL * (bb + size)) | (n < 2)
    return np.where(flat, np.nan, r)


def _lag_sums(imp):
    """(n, a, b, aa, bb, ab) of lag k = 1..N_LAGS over every pair and over the clean pairs
    (arrays runs x N_LAGS x 6), the runs' open segments closed (on a copy)."""
    imp = imp.copy()
    for row in imp:  # what ``add`` does at a break, for the segment still open
        if row[S_SEG_N] > 0:
            close_segment(row)
    n = imp[:, S_N]
    k = np.arange(1, N_LAGS + 1)
    runs = len(imp)
    ring = imp[:, S_RING:S_RING + N_LAGS]  # (its first copy)
    # the run's last k values, at ring positions n - 1, n - 2, ... (mod N_LAGS)
    pos = (n[:, None].astype(np.int64) - k[None, :]) % N_LAGS
    valid = k[None, :] <= n[:, None]  # a run of fewer impacts has fewer values
    last = np.where(valid, np.take_along_axis(ring, pos, axis=1), 0.0)
    first = np.where(valid, imp[:, S_RUN_FIRST:S_RUN_FIRST + N_LAGS], 0.0)
    every = np.empty((runs, N_LAGS, PAIR))
    every[..., 0] = np.maximum(n[:, None] - k[None, :], 0)
    every[..., 1] = imp[:, S_V, None] - np.cumsum(last, axis=1)
    every[..., 2] = imp[:, S_V, None] - np.cumsum(first, axis=1)
    every[..., 3] = imp[:, S_VV, None] - np.cumsum(last ** 2, axis=1)
    every[..., 4] = imp[:, S_VV, None] - np.cumsum(first ** 2, axis=1)
    every[..., 5] = imp[:, S_AB_ALL:S_AB_ALL + N_LAGS]
    clean = np.empty((runs, N_LAGS, PAIR))
    clean[..., :CLEAN_SUMS] = imp[:, S_CLEAN:S_PHASE_HIST].reshape(runs, N_LAGS, CLEAN_SUMS)
    clean[..., 5] = imp[:, S_AB_CLEAN:S_AB_CLEAN + N_LAGS]
    return every, clean


def statistics(imp):
    """The columns ``COLUMNS`` (a dict of numpy arrays, one row per run; lags and histograms
    as 2-d arrays) of the accumulated arrays ``imp`` (runs x N_SLOTS)."""
    imp = np.atleast_2d(np.asarray(imp, dtype=float))
    if imp.shape[1] != N_SLOTS:
        raise ValueError(f"impact statistics: arrays of {N_SLOTS} slots expected, got "
                         f"{imp.shape[1]}")
    n = imp[:, S_N]
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = {s: imp[:, s] / n for s in (S_COS, S_SIN, S_U, S_UU, S_SPEED, S_SPEED2)}
        var_u = np.maximum(mean[S_UU] - mean[S_U] ** 2, 0.0)
        out = {
            "impact_n": n.astype(np.int64),
            "impact_mean_cos": mean[S_COS],
            "impact_mean_sin": mean[S_SIN],
            "impact_resultant": np.hypot(mean[S_COS], mean[S_SIN]),
            "impact_mean_velocity": mean[S_U],
            "impact_sd_velocity": np.sqrt(var_u * n / (n - 1)),
            "impact_mean_speed": mean[S_SPEED],
            "impact_rms_speed": np.sqrt(mean[S_SPEED2]),
        }
    out["impact_velocity_corr1"] = _pearson(imp[:, S_U_PAIRS:S_U_PAIRS + PAIR])
    every, clean = _lag_sums(imp)
    shift = imp[:, S_V_SHIFT, None]
    out["impact_rho_all"] = _pearson(every, shift)
    out["impact_rho_clean"] = _pearson(clean, shift)
    out["impact_pairs_clean"] = clean[..., 0].astype(np.int64)
    out["impact_phase_hist"] = imp[:, S_PHASE_HIST:S_U_HIST].astype(np.int64)
    out["impact_velocity_hist"] = imp[:, S_U_HIST:S_SPEED_HIST].astype(np.int64)
    out["impact_speed_hist"] = imp[:, S_SPEED_HIST:S_RING].astype(np.int64)
    return out


def phase_edges():
    """Edges of the phase histogram (radians)."""
    return np.linspace(0.0, 2.0 * np.pi, N_PHASE_BINS + 1)


def velocity_edges():
    """Edges of the plate-velocity histogram (units of A omega)."""
    return np.linspace(-1.0, 1.0, N_U_BINS + 1)


def speed_edges():
    """Edges of the relative-speed histogram (units of A omega; the end bins also hold the
    values beyond)."""
    return 2.0 ** (SPEED_LOG2_MIN + 0.5 * np.arange(N_SPEED_BINS + 1))
